# The travex executable: one file per subcommand in src/, benchmarks in src/bench/.
file(GLOB_RECURSE tool_srcs CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
add_executable(travex ${tool_srcs})
target_include_directories(travex PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(travex PRIVATE travex::robot CLI11::CLI11 benchmark::benchmark Threads::Threads)
target_compile_options(travex PRIVATE -Wall -Wextra -Wpedantic)
target_compile_definitions(travex PRIVATE TRAVEX_SHARED_DATA="${TRAVEX_SHARED_DATA}"
                           TRAVEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
