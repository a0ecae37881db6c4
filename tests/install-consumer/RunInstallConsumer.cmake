# The InstallConsumer test (cmake -P): installs a built travex into a fresh prefix, configures and
# builds tests/install-consumer against it with find_package(travex), and runs its programs.
# Fails (FATAL_ERROR, non-zero exit) at the first step that does not do what it should.
#
# -D variables: TRAVEX_BUILD_DIR, TRAVEX_SOURCE_DIR, CONSUMER_SOURCE_DIR, WORK_DIR (emptied
# first), PACKAGE_SUBDIR (lib/cmake/travex), WORLD_DIR, GENERATOR, MAKE_PROGRAM, C_COMPILER, CXX_COMPILER, LAUNCHER
# (ccache or empty), CONFIG.
cmake_minimum_required(VERSION 3.22)

foreach(v TRAVEX_BUILD_DIR TRAVEX_SOURCE_DIR CONSUMER_SOURCE_DIR WORK_DIR PACKAGE_SUBDIR WORLD_DIR
          GENERATOR C_COMPILER CXX_COMPILER)
  if(NOT DEFINED ${v} OR "${${v}}" STREQUAL "")
    message(FATAL_ERROR "RunInstallConsumer.cmake: -D${v}=... is required")
  endif()
endforeach()
if(NOT CONFIG)
  set(CONFIG Release)
endif()

set(prefix "${WORK_DIR}/prefix")
set(consumer_build "${WORK_DIR}/build")
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")

# run(NAME COMMAND...): runs a step, keeps its output in WORK_DIR/NAME.log, fails with it.
function(run name)
  string(TIMESTAMP t0 "%s")
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  string(TIMESTAMP t1 "%s")
  math(EXPR dt "${t1} - ${t0}")
  file(WRITE "${WORK_DIR}/${name}.log" "${out}${err}")
  if(NOT rc EQUAL 0)
    list(JOIN ARGN " " command)
    message(FATAL_ERROR "${name} failed (${rc}): ${command}\n${out}${err}")
  endif()
  message(STATUS "${name}: ok (${dt} s)")
  set(run_output "${out}" PARENT_SCOPE)
endfunction()

# value(OUT KEY TEXT): the word after `KEY ` at the start of a line of TEXT.
function(value out key text)
  if(NOT text MATCHES "(^|\n)${key} ([^ \n]+)")
    message(FATAL_ERROR "no '${key}' in the output:\n${text}")
  endif()
  set(${out} "${CMAKE_MATCH_2}" PARENT_SCOPE)
endfunction()

# 1. Install, as README says.
run(install "${CMAKE_COMMAND}" --install "${TRAVEX_BUILD_DIR}" --prefix "${prefix}"
    --config "${CONFIG}")
set(package_dir "${prefix}/${PACKAGE_SUBDIR}")
foreach(f travexConfig.cmake travexConfigVersion.cmake travexTargets.cmake)
  if(NOT EXISTS "${package_dir}/${f}")
    message(FATAL_ERROR "the install has no ${PACKAGE_SUBDIR}/${f}")
  endif()
endforeach()
# The installed package must stand on its own: no path into the source tree or the build tree.
file(GLOB package_files "${package_dir}/*.cmake")
foreach(f ${package_files})
  file(READ "${f}" text)
  foreach(tree "${TRAVEX_SOURCE_DIR}" "${TRAVEX_BUILD_DIR}")
    string(FIND "${text}" "${tree}" at)
    if(NOT at EQUAL -1)
      message(FATAL_ERROR "${f} names ${tree}, which an installed travex cannot rely on")
    endif()
  endforeach()
endforeach()

# 2. Configure and build the consumer against the prefix only (no package registry).
set(configure_args -S "${CONSUMER_SOURCE_DIR}" -B "${consumer_build}" -G "${GENERATOR}"
                   -DCMAKE_BUILD_TYPE=${CONFIG} "-DCMAKE_PREFIX_PATH=${prefix}"
                   -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF "-DCMAKE_C_COMPILER=${C_COMPILER}"
                   "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}")
if(MAKE_PROGRAM)
  list(APPEND configure_args "-DCMAKE_MAKE_PROGRAM=${MAKE_PROGRAM}")
endif()
if(LAUNCHER)
  list(APPEND configure_args "-DCMAKE_CXX_COMPILER_LAUNCHER=${LAUNCHER}")
endif()
run(configure "${CMAKE_COMMAND}" ${configure_args})
file(STRINGS "${consumer_build}/CMakeCache.txt" found REGEX "^travex_DIR:")
if(NOT found STREQUAL "travex_DIR:PATH=${package_dir}")
  message(FATAL_ERROR "the consumer found another travex: ${found} (expected ${package_dir})")
endif()
run(build "${CMAKE_COMMAND}" --build "${consumer_build}" --config "${CONFIG}" -j 2)

# 3. Run them. The GTSP optimum is known (SolveGtsp.cpp): 14, exact and by the heuristic.
run(solve_gtsp "${consumer_build}/solve_gtsp")
value(exact exact_cost "${run_output}")
value(alns alns_cost "${run_output}")
if(NOT exact EQUAL 14 OR NOT alns EQUAL 14)
  message(FATAL_ERROR "GTSP on the line instance: exact ${exact}, alns ${alns}; expected 14")
endif()

# The whole exploration of tiny (about a second): as tests/robot/ExplorerTest's
# TinyExplorationEndsWithNoGoalsAndLearnsTurfIsCostly, it ends with no goals left, has mapped at
# least 95 % of the 2.0 m × 1.5 m bounds, and the fast gait's learned cost on turf (terrain 1) is
# at least five times its cost on pavement (terrain 0).
run(explore_tiny "${consumer_build}/explore_tiny" "${WORLD_DIR}")
message(STATUS "explore_tiny:\n${run_output}")
if(NOT run_output MATCHES "(^|\n)finished 1\nreason no goals left\n")
  message(FATAL_ERROR "the exploration of tiny did not end with no goals left")
endif()
value(frames frames "${run_output}")
value(path path_length_m "${run_output}")
value(area explored_area_m2 "${run_output}")
value(ratio fast_cost_turf_over_pavement "${run_output}")
if(NOT frames GREATER 0 OR NOT path GREATER 0 OR area LESS 2.85 OR area GREATER 3.000001)
  message(FATAL_ERROR "explore_tiny: ${frames} frames, ${path} m walked, ${area} m² mapped of "
                      "the 3.0 m² bounds (expected at least 2.85)")
endif()
if(NOT ratio GREATER_EQUAL 5)
  message(FATAL_ERROR "explore_tiny: the learned fast-gait cost on turf is ${ratio} times that on "
                      "pavement (expected at least 5)")
endif()
