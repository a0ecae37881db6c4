# One test executable per module (tests/<module>/*Test.cpp), discovered by ctest.
find_package(GTest REQUIRED)
include(GoogleTest)
foreach(mod core perception mapping learning planning robot tools)
  file(GLOB srcs CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${mod}/*.cpp")
  if(NOT srcs)
    continue()
  endif()
  add_executable(test_${mod} ${srcs})
  if(mod STREQUAL "core")
    target_link_libraries(test_${mod} PRIVATE travex::core GTest::gtest_main)
  elseif(mod STREQUAL "tools")
    target_link_libraries(test_${mod} PRIVATE travex::robot GTest::gtest_main)
    add_dependencies(test_${mod} travex)
  else()
    target_link_libraries(test_${mod} PRIVATE travex::${mod} GTest::gtest_main)
  endif()
  target_include_directories(test_${mod} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(test_${mod} PRIVATE -Wall -Wextra -Wpedantic)
  target_compile_definitions(test_${mod} PRIVATE
    TRAVEX_SHARED_DATA="${TRAVEX_SHARED_DATA}"
    TRAVEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    TRAVEX_EXE="$<TARGET_FILE:travex>")
  gtest_discover_tests(test_${mod} DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 600)
endforeach()

# travex as another project's subdirectory (TRAVEX_INSTALL off there): configured, not built,
# then installed; about 20 s, mostly the two configures' package searches.
add_test(NAME SubdirectoryConsumer.InstallsNothingOfTravexUnlessAsked
         COMMAND ${CMAKE_COMMAND}
                 -DTRAVEX_SOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/subdirectory-consumer
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/subdirectory-consumer
                 "-DGENERATOR=${CMAKE_GENERATOR}"
                 -DMAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}
                 -DC_COMPILER=${CMAKE_C_COMPILER}
                 -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/subdirectory-consumer/RunSubdirectoryConsumer.cmake)
set_tests_properties(SubdirectoryConsumer.InstallsNothingOfTravexUnlessAsked PROPERTIES
                     LABELS install TIMEOUT 600)

if(NOT TRAVEX_INSTALL)
  return()
endif()

# The installed package (cmake/TravexInstall.cmake): `cmake --install` into a fresh prefix under
# the build folder, then tests/install-consumer configured with find_package(travex), built
# (-j2, ccache when this build uses it) and run. Needs the whole build (the install copies the
# executables too); about a minute on two cores.
add_test(NAME InstallConsumer.FindPackageBuildsAndRuns
         COMMAND ${CMAKE_COMMAND}
                 -DTRAVEX_BUILD_DIR=${PROJECT_BINARY_DIR}
                 -DTRAVEX_SOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/install-consumer
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install-consumer
                 -DPACKAGE_SUBDIR=${TRAVEX_INSTALL_CMAKEDIR}
                 -DWORLD_DIR=${PROJECT_SOURCE_DIR}/datasets/worlds/tiny
                 "-DGENERATOR=${CMAKE_GENERATOR}"
                 -DMAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}
                 -DC_COMPILER=${CMAKE_C_COMPILER}
                 -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
                 -DLAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}
                 -DCONFIG=$<CONFIG>
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/install-consumer/RunInstallConsumer.cmake)
# RESOURCE_LOCK: both install tests run `cmake --install` of this build, which writes its
# install_manifest.txt.
set_tests_properties(InstallConsumer.FindPackageBuildsAndRuns PROPERTIES LABELS install
                     TIMEOUT 600 RESOURCE_LOCK travex_install)

# The installed executables and the built-in worlds (tools/src/Datasets.hpp): the install, moved,
# runs `travex bench sim --quick` with the source and build trees hidden in a private mount
# namespace; skipped where unshare --mount is not allowed. Needs the whole build; about 15 s.
add_test(NAME InstalledTravex.FindsItsWorldsWithoutTheSourceTree
         COMMAND ${CMAKE_COMMAND}
                 -DTRAVEX_BUILD_DIR=${PROJECT_BINARY_DIR}
                 -DTRAVEX_SOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DBINDIR=${CMAKE_INSTALL_BINDIR}
                 -DDATADIR=${CMAKE_INSTALL_DATADIR}
                 -DCONFIG=$<CONFIG>
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/install-consumer/RunInstalledWorlds.cmake)
set_tests_properties(InstalledTravex.FindsItsWorldsWithoutTheSourceTree PROPERTIES LABELS install
                     TIMEOUT 600 SKIP_REGULAR_EXPRESSION "SKIP: " RESOURCE_LOCK travex_install)
