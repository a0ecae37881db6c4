#!/usr/bin/env bash
# Configures and builds travex (Release, Ninja, ccache when available) into build/.
# Usage: tools/build.sh [extra cmake args]. BUILD_DIR overrides the folder.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$here/tools/install-deps.sh"
build="${BUILD_DIR:-$here/build}"
jobs="${JOBS:-$(nproc)}"
# Debian's python3 for CMake packages that run Python (ament templates of rosbag_storage).
cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DPython3_EXECUTABLE=/usr/bin/python3 "$@" >/dev/null
cmake --build "$build" -j "$jobs"
