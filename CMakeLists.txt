cmake_minimum_required(VERSION 3.22)
# C is needed: PCL's CMake config runs VTK's MPI check, which fails without the C language.
project(travex VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(TRAVEX_BUILD_TESTS "Build the GoogleTest suite" ON)
# A project that add_subdirectory()s travex links its static libraries into its own programs and
# does not want travex's libraries, headers, package files, executables and worlds in its install.
option(TRAVEX_INSTALL "Generate travex's install rules" ${PROJECT_IS_TOP_LEVEL})
# GCC's target_clones resolves the AVX2 or baseline kernel (mapping/src/SpatialGoals.cpp) in an
# ifunc resolver, which the dynamic loader runs before ThreadSanitizer's runtime is set up: a TSan
# build crashes there before main.
option(TRAVEX_TARGET_CLONES "Compile the viewshed kernel for AVX2 and baseline x86-64" ON)
string(TOUPPER "${CMAKE_BUILD_TYPE}" _travex_build_type)
if(TRAVEX_TARGET_CLONES AND "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_travex_build_type}}"
                            MATCHES "-fsanitize=([a-z,]*,)?thread")
  message(WARNING "TRAVEX_TARGET_CLONES is ON but CMAKE_CXX_FLAGS has -fsanitize=thread, whose "
                  "programs crash in target_clones' ifunc resolver: building without the clones. "
                  "Pass -DTRAVEX_TARGET_CLONES=OFF to silence this.")
  set(TRAVEX_TARGET_CLONES OFF)
endif()
unset(_travex_build_type)
set(TRAVEX_SHARED_DATA "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Folder of the shared test data (../shared/data beside the checkout)")

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
  set(CMAKE_C_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

# Link only the shared libraries whose symbols are used: PCL's and GDAL's CMake configurations
# put ~200 libraries (VTK, Qt, HDF, codecs…) on every link line, and the dynamic loader maps all
# of them at start-up (0.3 s for `travex gtsp` on an idle core, docs/bench/gtsp.md).
add_link_options("LINKER:--as-needed")

include(GNUInstallDirs)
include(cmake/Dependencies.cmake)
include(cmake/TravexModule.cmake)

add_subdirectory(core)
add_subdirectory(perception)
add_subdirectory(mapping)
add_subdirectory(learning)
add_subdirectory(planning)
add_subdirectory(robot)
add_subdirectory(tools)
add_subdirectory(datasets)
if(TRAVEX_INSTALL)
  include(cmake/TravexInstall.cmake)
endif()

if(TRAVEX_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
