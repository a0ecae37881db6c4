# A project outside travex that uses an installed travex the way a robot's driver would:
#   cmake -S tests/install-consumer -B B -DCMAKE_PREFIX_PATH=<install prefix>
# Built and run by the InstallConsumer test (tests/install-consumer/RunInstallConsumer.cmake).
cmake_minimum_required(VERSION 3.22)
# C as well: PCL's CMake configuration, which travex's config runs, needs it.
project(travex_install_consumer C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

find_package(travex 0.1 REQUIRED)
message(STATUS "travex ${travex_VERSION} from ${travex_DIR}")
foreach(module core perception mapping learning planning robot)
  if(NOT TARGET travex::${module})
    message(FATAL_ERROR "find_package(travex) did not define travex::${module}")
  endif()
endforeach()

# As travex's own build: link only the shared libraries whose symbols are used (PCL's and GDAL's
# configurations put ~200 on the link line).
add_link_options("LINKER:--as-needed")

# The explorer on a world (travex::robot and everything below it).
add_executable(explore_tiny ExploreTiny.cpp)
target_link_libraries(explore_tiny PRIVATE travex::robot)
target_compile_options(explore_tiny PRIVATE -Wall -Wextra -Wpedantic)

# A lower module on its own: the GTSP solver (travex::planning, no PCL, Embree or FCL code).
add_executable(solve_gtsp SolveGtsp.cpp)
target_link_libraries(solve_gtsp PRIVATE travex::planning)
target_compile_options(solve_gtsp PRIVATE -Wall -Wextra -Wpedantic)
