# The SubdirectoryConsumer test (cmake -P): configures tests/subdirectory-consumer, which
# add_subdirectory()s travex, and installs it without building anything. By default travex is
# not the top-level project, so TRAVEX_INSTALL is OFF and the install holds the consumer's one
# file: no travex library, header, CMake package, executable or world. With -DTRAVEX_INSTALL=ON
# the generated install script has travex's rules again.
#
# -D variables: TRAVEX_SOURCE_DIR, CONSUMER_SOURCE_DIR, WORK_DIR (emptied first), GENERATOR,
# MAKE_PROGRAM, C_COMPILER, CXX_COMPILER.
cmake_minimum_required(VERSION 3.22)

foreach(v TRAVEX_SOURCE_DIR CONSUMER_SOURCE_DIR WORK_DIR GENERATOR C_COMPILER CXX_COMPILER)
  if(NOT DEFINED ${v} OR "${${v}}" STREQUAL "")
    message(FATAL_ERROR "RunSubdirectoryConsumer.cmake: -D${v}=... is required")
  endif()
endforeach()

set(build "${WORK_DIR}/build")
set(prefix "${WORK_DIR}/prefix")
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")

# run(NAME COMMAND...): runs a step, keeps its output in WORK_DIR/NAME.log, fails with it.
function(run name)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  file(WRITE "${WORK_DIR}/${name}.log" "${out}${err}")
  if(NOT rc EQUAL 0)
    list(JOIN ARGN " " command)
    message(FATAL_ERROR "${name} failed (${rc}): ${command}\n${out}${err}")
  endif()
  message(STATUS "${name}: ok")
  set(run_output "${out}" PARENT_SCOPE)
endfunction()

set(configure_args -S "${CONSUMER_SOURCE_DIR}" -B "${build}" -G "${GENERATOR}"
                   -DCMAKE_BUILD_TYPE=Release "-DTRAVEX_SOURCE_DIR=${TRAVEX_SOURCE_DIR}"
                   "-DCMAKE_C_COMPILER=${C_COMPILER}" "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}")
if(MAKE_PROGRAM)
  list(APPEND configure_args "-DCMAKE_MAKE_PROGRAM=${MAKE_PROGRAM}")
endif()

# 1. The default: travex is a subproject, so its install rules are left out.
run(configure "${CMAKE_COMMAND}" ${configure_args})
if(NOT run_output MATCHES "TRAVEX_INSTALL=OFF")
  message(FATAL_ERROR "TRAVEX_INSTALL is not OFF by default under add_subdirectory:\n${run_output}")
endif()
# Nothing is built: an install rule of travex would fail here on its missing libraries.
run(install "${CMAKE_COMMAND}" --install "${build}" --prefix "${prefix}")
file(GLOB_RECURSE installed RELATIVE "${prefix}" "${prefix}/*")
if(NOT installed STREQUAL "share/travex_subdirectory_consumer/CMakeLists.txt")
  message(FATAL_ERROR "installing the consumer installed more than its own file:\n${installed}")
endif()

# 2. Asked for, the rules are there: the package files, the libraries and the executables.
run(configure_install_on "${CMAKE_COMMAND}" ${configure_args} -DTRAVEX_INSTALL=ON)
file(GLOB_RECURSE scripts "${build}/travex/*cmake_install.cmake")
set(rules "")
foreach(s ${scripts})
  file(READ "${s}" text)
  string(APPEND rules "${text}")
endforeach()
foreach(rule "travexTargets.cmake" "travexConfig.cmake" "libtravex_robot.a" "travex-all"
             "share/travex/datasets/worlds")
  string(FIND "${rules}" "${rule}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "with -DTRAVEX_INSTALL=ON, travex's install scripts do not name ${rule}")
  endif()
endforeach()
