#!/usr/bin/env bash
# One command on a fresh Debian 12 machine: installs what is missing (Debian packages
# only), builds rolypoly, and designs the bundled example toy into out/spot_toy/.
set -euo pipefail
cd "$(dirname "$0")"

packages=(
  build-essential cmake ninja-build ccache pkg-config
  libcgal-dev libgmp-dev libmpfr-dev libeigen3-dev libglpk-dev
  libpolyclipping-dev libzip-dev libpugixml-dev nlohmann-json3-dev libcli11-dev libfmt-dev libfast-float-dev
  libserialport-dev libusb-1.0-0-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  prusa-slicer cura-engine cura chromium
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  echo "setup: installing ${missing[*]}" >&2
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release ${ROLYPOLY_CMAKE_ARGS:-} >/dev/null
cmake --build build -j"$(nproc)"

echo "setup: designing the bundled example (examples/spot.stl, 80 mm tall)" >&2
./build/src/rolypoly design examples/spot.stl --up +y --height 80 -o out/spot_toy
