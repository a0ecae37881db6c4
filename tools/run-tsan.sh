#!/usr/bin/env bash
# The tests of travex's concurrent code under ThreadSanitizer: parallelFor (core), the spatial
# gain and the GTSP distance matrix on several workers, the explorer's background spatial round
# (round_latency) and `travex experiment --jobs`. Installs what is missing, builds a
# ThreadSanitizer tree in build-tsan/ (RelWithDebInfo, TRAVEX_TARGET_CLONES off), and runs
# ctest on the tests that start threads; a data race fails its test (TSan's exit code 66).
# Usage: tools/run-tsan.sh [ctest -R regex]   (BUILD_DIR overrides the folder, JOBS the cores)
# ThreadSanitizer runs code 5-15 times slower: the default selection takes about 10 minutes of
# two cores after the build (and the build about 30 from scratch).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$here/tools/install-deps.sh"
build="${BUILD_DIR:-$here/build-tsan}"
jobs="${JOBS:-$(nproc)}"
# The build runs each test executable to list its tests (gtest_discover_tests): the same
# suppressions apply there.
export TSAN_OPTIONS="suppressions=$here/tools/tsan.supp second_deadlock_stack=1 ${TSAN_OPTIONS:-}"
cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_FLAGS=-fsanitize=thread -DCMAKE_CXX_FLAGS=-fsanitize=thread \
  -DCMAKE_EXE_LINKER_FLAGS=-fsanitize=thread -DTRAVEX_TARGET_CLONES=OFF \
  -DPython3_EXECUTABLE=/usr/bin/python3 >/dev/null
cmake --build "$build" -j "$jobs"
# The experiment's tests spawn TSan-built runs (minutes each): these two cover its worker pool,
# a run that fails and its children. Its signal tests wait 30 s for the runs to stop, which
# TSan-built runs on a loaded machine exceed (ask for them with the regex if you need them).
default='^Parallel\.|AnyNumberOfWorkers|^Explorer\.ABackgroundSpatialRound|^Explorer\.AReachedSpatialGoal|^ExperimentCommand\.(ReportHoldsEveryMethodNavigatorAndTest|AFailedRunMakesTheExitCodeOneAndTheReportKeepsTheRest)$'
cd "$build"
ctest --output-on-failure -j "$jobs" --timeout 3600 -R "${1:-$default}"
