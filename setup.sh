#!/usr/bin/env bash
# One-step set-up: installs the Debian packages the project needs (if missing),
# configures and builds, then runs what was asked:
#   ./setup.sh demo [ARGS...]   build, then run `brdf demo` on the embedded default
#   ./setup.sh test             build, then run the whole test suite (ctest)
#   ./setup.sh build            build only
set -euo pipefail
cd "$(dirname "$0")"

# Each dependency and why it is here is listed in README.md ("Dependencies").
DEPS=(cmake ninja-build g++ pkg-config
      libeigen3-dev libtomlplusplus-dev libyaml-cpp-dev
      libgtest-dev libgmock-dev
      libopencv-dev libceres-dev
      libgpiod-dev
      libgdal-dev gdal-bin proj-data python3 python3-spectral
      libsodium-dev
      pybind11-dev python3-dev python3-numpy python3-pytest python3-dask python3-distributed python3-xarray)

missing=()
for p in "${DEPS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}" >&2
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

what="${1:-build}"; [ $# -gt 0 ] && shift
cmake --preset default >/dev/null
case "$what" in
  # The demo needs only the `brdf` command: build that (and what it links), not the test suites.
  demo)  cmake --build --preset default -j "$(nproc)" --target brdf
         exec ./build/tools/brdf demo "$@" ;;
  test)  cmake --build --preset default -j "$(nproc)"
         exec ctest --preset default "$@" ;;
  build) cmake --build --preset default -j "$(nproc)" ;;
  *) echo "setup: unknown step '$what' (use demo, test or build)" >&2; exit 2 ;;
esac
