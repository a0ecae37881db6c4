# The installed package: `cmake --install build --prefix P` puts the module libraries, their
# headers and these files under P; another project then uses
#   find_package(travex REQUIRED)   # with P in CMAKE_PREFIX_PATH
#   target_link_libraries(my_driver PRIVATE travex::robot)
# travexTargets.cmake holds every travex_module target (and the OctoMap, PCL and rosbag
# wrappers of Dependencies.cmake) under its EXPORT_NAME in the travex:: namespace, the names of
# the in-tree aliases. travexConfig.cmake finds the packages those targets link first.
include(CMakePackageConfigHelpers)

set(TRAVEX_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/travex)

install(EXPORT travexTargets NAMESPACE travex:: DESTINATION ${TRAVEX_INSTALL_CMAKEDIR})

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/travexConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/travexConfig.cmake
                              INSTALL_DESTINATION ${TRAVEX_INSTALL_CMAKEDIR})
# 0.x: a consumer asking for 0.1 accepts any 0.y ≥ 0.1, none of 1.x.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/travexConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/travexConfig.cmake
              ${PROJECT_BINARY_DIR}/travexConfigVersion.cmake
        DESTINATION ${TRAVEX_INSTALL_CMAKEDIR})
