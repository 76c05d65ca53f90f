cmake_minimum_required(VERSION 3.25)
project(brdf_lwir VERSION 0.1.0 LANGUAGES CXX)

# Spectral BRDF correction for airborne LWIR hyperspectral sensing.
# The version above is the only place it is written: the firmware (firmware/CMakeLists.txt, also
# in its standalone build) and the baker's provenance (lut/CMakeLists.txt) take it from there.
# Layers (a folder is a layer; each CMakeLists.txt says what it may link):
#   lut/physics  double-precision reference physics (std only)
#   lut/io       readers for model/scene TOML, nk YAML, CSV (physics + toml++ + yaml-cpp)
#   lut/format   the table file container (std only) and its Ed25519 signatures (libsodium)
#   lut/runtime  the fixed-point table runtime and per-pixel kernel (std only)
#   lut/fit      measured-data readers and BRDF fitting (physics + io + Ceres + OpenCV)
#   lut/bake     scene -> correction tables and their error measurement (+ Eigen)
#   firmware/    the on-board program brdf-sensor (lut/format, lut/runtime, libgpiod only;
#                also builds standalone for the board: .ci/cross-aarch64.sh)
#   host/        the workstation harness: replay, validation, pictures (+ GDAL, OpenCV)
#   tools/       the `brdf` command (tools/brdf) and the Python module (tools/python)
#   tests/       GoogleTest suites, run by ctest

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(Warnings)

option(BRDF_BUILD_TESTS "Build the test suites" ON)

# Reference data the examples and tests read in place: data/ (nk files, CC0; data/nk/README.md).
# Nothing outside the repository is read by the build, the tests, the examples or the demo
# (.ci/check-standalone.sh enforces it).
set(BRDF_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/data")

add_subdirectory(lut)
add_subdirectory(tools)

if(BRDF_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
add_subdirectory(firmware)

# host/: the workstation harness (GDAL, OpenCV; replay, validation, pictures).
add_subdirectory(host)
