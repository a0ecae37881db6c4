#!/usr/bin/env bash
# Installs what travex needs on Debian 12 when it is missing: the toolchain and the -dev packages.
# Works as root (no sudo needed) or as a normal user through sudo. Idempotent: installs nothing
# when everything is present.
set -euo pipefail

PACKAGES=(
  g++ make cmake ninja-build pkg-config ccache git ca-certificates python3 python3-yaml
  libeigen3-dev libpcl-dev liboctomap-dev libopencv-dev libfcl-dev libembree-dev libgdal-dev
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev libgtest-dev libgmock-dev libbenchmark-dev
  libxerces-c-dev librosbag-storage-dev libconsole-bridge-dev libroslz4-dev libsensor-msgs-dev zlib1g-dev
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
[ ${#missing[@]} -eq 0 ] && exit 0

if [ "$(id -u)" -eq 0 ]; then
  SUDO=()
elif command -v sudo >/dev/null 2>&1; then
  SUDO=(sudo)
else
  echo "install-deps: missing packages (${missing[*]}) and not root, and sudo is not installed" >&2
  exit 2
fi
echo "install-deps: installing ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
"${SUDO[@]}" apt-get update -q
"${SUDO[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${missing[@]}"
