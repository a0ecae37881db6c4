# Header-only vocabulary: types with units, errors, parameters, seeded RNG, atomic files, the
# parallel loop (Threads).
add_library(travex_core INTERFACE)
add_library(travex::core ALIAS travex_core)
target_include_directories(travex_core INTERFACE
                           $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(travex_core INTERFACE Eigen3::Eigen ${TRAVEX_YAML} nlohmann_json::nlohmann_json
                      Threads::Threads)
travex_install_module(travex_core core)
