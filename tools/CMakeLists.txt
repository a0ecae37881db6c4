# The travex command: a launcher (`travex`) and the two executables it runs (tools/launcher/
# Launcher.cpp says why): `travex-all` with every subcommand (one file per subcommand in src/,
# benchmarks in src/bench/) and `travex-lite` with the subcommands that need only core and
# planning. All three are built and installed side by side.
file(GLOB_RECURSE tool_srcs CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
add_executable(travex-all ${tool_srcs})
# tests/ for the one header the benchmarks share with the tests: the E57 writer that makes
# synthetic scans (perception/E57TestWriter.hpp, standard C++17, header-only).
target_include_directories(travex-all PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src
                                              ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(travex-all PRIVATE travex::robot CLI11::CLI11 benchmark::benchmark
                                         Threads::Threads)
target_compile_options(travex-all PRIVATE -Wall -Wextra -Wpedantic)
# The built-in worlds (src/Datasets.hpp): $TRAVEX_DATASETS, else the installed copy beside the
# executable (datasets/CMakeLists.txt installs it), else the source tree's.
file(RELATIVE_PATH datasets_from_bin "${CMAKE_INSTALL_FULL_BINDIR}"
     "${CMAKE_INSTALL_FULL_DATADIR}/travex/datasets")
target_compile_definitions(travex-all PRIVATE TRAVEX_SHARED_DATA="${TRAVEX_SHARED_DATA}"
                           TRAVEX_SOURCE_DATASETS="${PROJECT_SOURCE_DIR}/datasets"
                           TRAVEX_INSTALLED_DATASETS_FROM_BIN="${datasets_from_bin}")

set(lite_srcs src/main.cpp src/Common.cpp src/GtspCommand.cpp src/ParamsCommand.cpp)
add_executable(travex-lite ${lite_srcs})
target_include_directories(travex-lite PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(travex-lite PRIVATE travex::planning CLI11::CLI11)
target_compile_options(travex-lite PRIVATE -Wall -Wextra -Wpedantic)

add_executable(travex launcher/Launcher.cpp)
target_compile_options(travex PRIVATE -Wall -Wextra -Wpedantic)
add_dependencies(travex travex-all travex-lite)

if(TRAVEX_INSTALL)
  install(TARGETS travex travex-all travex-lite RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
