# A project that builds travex as a subdirectory, as README's "On a real robot" shows:
#   cmake -S tests/subdirectory-consumer -B B -DTRAVEX_SOURCE_DIR=<travex checkout>
# Configured (not built) by the SubdirectoryConsumer test (RunSubdirectoryConsumer.cmake), which
# then installs it: only this project's own file may land in the prefix unless TRAVEX_INSTALL=ON.
cmake_minimum_required(VERSION 3.22)
# C as well: PCL's CMake configuration, which travex's runs, needs it.
project(travex_subdirectory_consumer C CXX)

set(TRAVEX_BUILD_TESTS OFF CACHE BOOL "" FORCE)
add_subdirectory(${TRAVEX_SOURCE_DIR} travex)
foreach(module core perception mapping learning planning robot)
  if(NOT TARGET travex::${module})
    message(FATAL_ERROR "add_subdirectory(travex) did not define travex::${module}")
  endif()
endforeach()
message(STATUS "TRAVEX_INSTALL=${TRAVEX_INSTALL}")

# The project's own install rule: a file, so that `cmake --install` needs no build.
install(FILES CMakeLists.txt DESTINATION share/travex_subdirectory_consumer)
