#!/usr/bin/env bash
# The whole test suite: installs what is missing, builds, and runs ctest.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$here/tools/build.sh"
build="${BUILD_DIR:-$here/build}"
cd "$build"
ctest --output-on-failure -j "${JOBS:-$(nproc)}" --timeout 900
