#!/usr/bin/env bash
# Cross-builds the on-board part of the product for aarch64 (firmware/ + lut/format +
# lut/runtime + the firmware unit tests) with Debian's g++-aarch64-linux-gnu, then runs the
# firmware unit tests under qemu-aarch64. Installs what it needs (idempotent):
#   host:  g++-aarch64-linux-gnu qemu-user cmake ninja-build pkg-config
#   arm64: libgpiod-dev libsodium-dev libgtest-dev libgmock-dev (Debian multiarch; each is
#          Multi-Arch: same, so it installs beside the host's copy of the same version)
# Usage: .ci/cross-aarch64.sh [--deps-only]      (BUILD_DIR overrides build-fw-aarch64)
set -euo pipefail
cd "$(dirname "$0")/.."

build_dir="${BUILD_DIR:-build-fw-aarch64}"
deps_only=0
[ "${1:-}" = "--deps-only" ] && deps_only=1

SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"

installed() { dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q "install ok installed"; }

need_update=0
if ! dpkg --print-foreign-architectures | grep -qx arm64; then
  echo "cross: adding the arm64 architecture (multiarch)" >&2
  $SUDO dpkg --add-architecture arm64
  need_update=1
fi

pkgs=(cmake ninja-build pkg-config g++-aarch64-linux-gnu qemu-user
      libgpiod-dev:arm64 libsodium-dev:arm64 libgtest-dev:arm64 libgmock-dev:arm64)
missing=()
for p in "${pkgs[@]}"; do installed "$p" || missing+=("$p"); done
if [ ${#missing[@]} -gt 0 ]; then
  echo "cross: installing ${missing[*]}" >&2
  # arm64 package lists are absent until an update after --add-architecture.
  if [ "$need_update" = 1 ] || ! apt-cache show libgpiod-dev:arm64 >/dev/null 2>&1; then
    $SUDO apt-get update -qq
  fi
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends \
    "${missing[@]}" >/dev/null
fi
[ "$deps_only" = 1 ] && exit 0

cmake -S firmware -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DCMAKE_TOOLCHAIN_FILE="$PWD/cmake/toolchain-aarch64.cmake" >/dev/null
cmake --build "$build_dir" -j "$(nproc)"

# The binaries really are for the board.
for bin in "$build_dir/brdf-sensor" "$build_dir/firmware_tests"; do
  readelf -h "$bin" | grep -q 'Machine:.*AArch64' || { echo "cross: $bin is not aarch64" >&2; exit 1; }
done

ctest --test-dir "$build_dir" --output-on-failure -j "$(nproc)" < /dev/null
