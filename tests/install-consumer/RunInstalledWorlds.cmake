# The InstalledWorlds test (cmake -P): the installed `travex` finds the built-in worlds without the
# source tree. It installs the build into a fresh folder outside the source and build trees, moves
# the prefix elsewhere (so neither the configured prefix nor the install folder is where it runs
# from), and in a private mount namespace hides the source tree (and the build tree) under an
# empty tmpfs. There `travex bench sim --quick`, which loads courtyard-small and courtyard-large,
# must run: from the install beside the executable (bin/../share/travex/datasets), then from
# $TRAVEX_DATASETS alone; $TRAVEX_DATASETS must win over the install when both hold the world;
# with neither, it must exit 2 with one line naming every path tried.
# Without a mount namespace (unshare --mount, as root or in a user namespace) it prints "SKIP:".
#
# -D variables: TRAVEX_BUILD_DIR, TRAVEX_SOURCE_DIR, BINDIR and DATADIR (GNUInstallDirs'), CONFIG.
cmake_minimum_required(VERSION 3.22)

foreach(v TRAVEX_BUILD_DIR TRAVEX_SOURCE_DIR BINDIR DATADIR)
  if(NOT DEFINED ${v} OR "${${v}}" STREQUAL "")
    message(FATAL_ERROR "RunInstalledWorlds.cmake: -D${v}=... is required")
  endif()
endforeach()
if(NOT CONFIG)
  set(CONFIG Release)
endif()

# A mount namespace in which the hiding tmpfs mounts stay private.
set(ns "")
foreach(candidate "unshare;--mount" "unshare;--mount;--map-root-user")
  execute_process(COMMAND ${candidate} sh -c "mount -t tmpfs travex-probe /mnt || exit 1"
                  RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET)
  if(rc EQUAL 0)
    set(ns ${candidate})
    break()
  endif()
endforeach()
if(NOT ns)
  message(STATUS "SKIP: no private mount namespace here (unshare --mount), so the source tree "
                 "cannot be hidden from the installed travex")
  return()
endif()

execute_process(COMMAND mktemp -d /tmp/travex-installed-worlds.XXXXXX OUTPUT_VARIABLE tmp
                OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE rc)
if(NOT rc EQUAL 0 OR NOT IS_DIRECTORY "${tmp}")
  message(FATAL_ERROR "mktemp -d failed")
endif()

# The folders to hide: the source tree, and the build tree unless it lies inside the source tree.
set(hidden "${TRAVEX_SOURCE_DIR}")
file(RELATIVE_PATH build_in_source "${TRAVEX_SOURCE_DIR}" "${TRAVEX_BUILD_DIR}")
if(build_in_source MATCHES "^\\.\\.(/|$)" OR IS_ABSOLUTE "${build_in_source}")
  list(APPEND hidden "${TRAVEX_BUILD_DIR}")
endif()

# run(NAME EXPECTED_RC COMMAND...): runs a step in the namespace with the source and build trees
# hidden and the working directory /; fails unless it exits EXPECTED_RC. Sets run_out, run_err.
function(run name expected)
  execute_process(
    COMMAND ${ns} sh -c
            "src=$1; while [ \"$1\" != -- ]; do mount -t tmpfs travex-hidden \"$1\" || exit 90; \
shift; done; shift; test -e \"$src/datasets\" && exit 91; cd / && exec \"$@\""
            sh ${hidden} -- ${ARGN}
    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  file(WRITE "${tmp}/${name}.log" "${out}${err}")
  if(rc EQUAL 90 OR rc EQUAL 91)
    message(FATAL_ERROR "${name}: could not hide ${hidden}")
  endif()
  if(NOT rc EQUAL expected)
    list(JOIN ARGN " " command)
    message(FATAL_ERROR "${name}: exit ${rc}, expected ${expected}: ${command}\n${out}${err}")
  endif()
  message(STATUS "${name}: exit ${rc} as expected")
  set(run_out "${out}" PARENT_SCOPE)
  set(run_err "${err}" PARENT_SCOPE)
endfunction()

# 1. Install, then move the prefix.
execute_process(COMMAND "${CMAKE_COMMAND}" --install "${TRAVEX_BUILD_DIR}" --prefix "${tmp}/prefix"
                        --config "${CONFIG}"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cmake --install failed (${rc}):\n${out}${err}")
endif()
file(RENAME "${tmp}/prefix" "${tmp}/moved")
set(moved "${tmp}/moved")
set(datasets "${moved}/${DATADIR}/travex/datasets")

# The shipped worlds and terrain rules, nothing else: no previews, no generators.
file(GLOB worlds RELATIVE "${datasets}/worlds" "${datasets}/worlds/*")
list(SORT worlds)
if(NOT worlds STREQUAL "courtyard-large;courtyard-small;tiny")
  message(FATAL_ERROR "${datasets}/worlds holds '${worlds}', not the three shipped worlds")
endif()
foreach(w ${worlds})
  file(GLOB files RELATIVE "${datasets}/worlds/${w}" "${datasets}/worlds/${w}/*")
  list(SORT files)
  if(NOT files STREQUAL "color.png;elevation.png;terrain.png;world.yaml")
    message(FATAL_ERROR "the installed world ${w} holds '${files}', not world-format.md's files")
  endif()
endforeach()
if(NOT EXISTS "${datasets}/terrain-rules/hexapod-courtyard.yaml")
  message(FATAL_ERROR "the example terrain rules are not installed")
endif()
file(GLOB programs RELATIVE "${moved}/${BINDIR}" "${moved}/${BINDIR}/*")
list(SORT programs)
if(NOT programs STREQUAL "travex;travex-all;travex-lite")
  message(FATAL_ERROR "${BINDIR}/ holds '${programs}', not the three travex executables")
endif()

set(travex "${moved}/${BINDIR}/travex")
set(bench "${travex}" bench sim --quick)
set(env_unset env -u TRAVEX_DATASETS)

# 2. From the install beside the executable.
run(beside_the_executable 0 ${env_unset} ${bench})
foreach(row "pinhole 424x240, courtyard-small frames/s" "ring 10 m, courtyard-large frames/s")
  string(FIND "${run_out}" "${row}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "travex bench sim printed no '${row}' row:\n${run_out}")
  endif()
endforeach()

# 2b. $TRAVEX_DATASETS comes before the install: a world there (here a broken one) is the one
# loaded even though the installed copy exists.
file(WRITE "${tmp}/shadow/worlds/courtyard-small/world.yaml" "not_a_world_key: 1\n")
run(variable_first 2 env "TRAVEX_DATASETS=${tmp}/shadow" ${bench})
string(FIND "${run_err}" "${tmp}/shadow/worlds/courtyard-small/world.yaml" at)
if(at EQUAL -1)
  message(FATAL_ERROR "with TRAVEX_DATASETS set, travex did not load its world first:\n${run_err}")
endif()

# 3. From $TRAVEX_DATASETS, with the installed copy gone.
file(RENAME "${datasets}" "${tmp}/elsewhere")
run(from_the_variable 0 env "TRAVEX_DATASETS=${tmp}/elsewhere" ${bench})

# 4. Nowhere: exit 2 and one line naming the three paths tried.
run(missing 2 env "TRAVEX_DATASETS=${tmp}/nowhere" ${bench})
string(REGEX MATCHALL "\n" lines "${run_err}")
list(LENGTH lines n)
if(NOT n EQUAL 1)
  message(FATAL_ERROR "a missing world printed ${n} lines, expected one:\n${run_err}")
endif()
foreach(path "${tmp}/nowhere/worlds/courtyard-small"
             "${datasets}/worlds/courtyard-small"
             "${TRAVEX_SOURCE_DIR}/datasets/worlds/courtyard-small")
  string(FIND "${run_err}" "${path}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "the missing-world message does not name ${path}:\n${run_err}")
  endif()
endforeach()
message(STATUS "missing: ${run_err}")

file(REMOVE_RECURSE "${tmp}")
