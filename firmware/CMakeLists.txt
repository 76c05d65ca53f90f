# firmware/: the on-board program `brdf-sensor` and its libraries.
#   drivers/   hardware behind small interfaces: V4L2 capture, libgpiod sync lines, nav input,
#              clock, ENVI sink; each with an in-process fake
#   geometry/  solar ephemeris, sensor view model
#   pipeline/  capture -> calibrate -> geometry -> correct -> sink, queues, health, LUT swap
#   app/       the program (config file + flags)
# Layering: the firmware links lut/format (with its libsodium signature check), lut/runtime,
# lut/site and lut/line (the per-line correction shared with the host replay)
# and its own code only (no physics, Eigen, OpenCV, GDAL, TOML or YAML); brdf_firmware_layering
# below checks it at configure time.
#
# Two ways to build it:
#  * inside the whole product (top-level CMakeLists.txt: add_subdirectory(firmware));
#  * standalone, for the board: `cmake -S firmware -B build-aarch64
#    -DCMAKE_TOOLCHAIN_FILE=cmake/toolchain-aarch64.cmake` builds lut/format, lut/runtime, the
#    firmware and its unit tests, and none of the host-only libraries (.ci/cross-aarch64.sh).
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  cmake_minimum_required(VERSION 3.25)
  get_filename_component(BRDF_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/.." ABSOLUTE)
  # The version is written once, in the top-level CMakeLists.txt's project(); read from there.
  file(STRINGS ${BRDF_ROOT}/CMakeLists.txt _brdf_project REGEX "^project\\(brdf_lwir VERSION ")
  string(REGEX MATCH "VERSION ([0-9]+\\.[0-9]+\\.[0-9]+)" _brdf_project "${_brdf_project}")
  if(NOT CMAKE_MATCH_1)
    message(FATAL_ERROR "no 'project(brdf_lwir VERSION X.Y.Z' in ${BRDF_ROOT}/CMakeLists.txt")
  endif()
  project(brdf_firmware VERSION ${CMAKE_MATCH_1} LANGUAGES CXX)
  set(CMAKE_CXX_STANDARD 20)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  set(CMAKE_CXX_EXTENSIONS OFF)
  set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
  if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
  endif()
  list(APPEND CMAKE_MODULE_PATH ${BRDF_ROOT}/cmake)
  include(Warnings)
  option(BRDF_BUILD_TESTS "Build the firmware unit tests" ON)
  set(BRDF_FIRMWARE_STANDALONE ON)
else()
  set(BRDF_ROOT ${PROJECT_SOURCE_DIR})
  set(BRDF_FIRMWARE_STANDALONE OFF)
endif()

# The lut/ layers the firmware links (standard library only, and libsodium for the
# signatures), from their own folders: the product build has added them already (lut/), the
# standalone build adds them here.
if(NOT TARGET brdf_format)
  add_subdirectory(${BRDF_ROOT}/lut/format ${CMAKE_BINARY_DIR}/lut/format)
endif()
if(NOT TARGET brdf_runtime)
  add_subdirectory(${BRDF_ROOT}/lut/runtime ${CMAKE_BINARY_DIR}/lut/runtime)
endif()
if(NOT TARGET brdf_site)
  add_subdirectory(${BRDF_ROOT}/lut/site ${CMAKE_BINARY_DIR}/lut/site)
endif()
if(NOT TARGET brdf_line)
  add_subdirectory(${BRDF_ROOT}/lut/line ${CMAKE_BINARY_DIR}/lut/line)
endif()

find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
# libgpiod 1.6 C++ bindings (Debian: libgpiod-dev). A hard dependency: the GPIO driver is real
# code compiled on every build.
pkg_check_modules(GPIOD REQUIRED IMPORTED_TARGET libgpiodcxx>=1.6 libgpiod>=1.6)

file(GLOB BRDF_FW_DRIVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/drivers/*.cpp)
add_library(brdf_fw_drivers STATIC ${BRDF_FW_DRIVER_SOURCES})
target_include_directories(brdf_fw_drivers PUBLIC ${BRDF_ROOT})
target_link_libraries(brdf_fw_drivers PUBLIC Threads::Threads PRIVATE PkgConfig::GPIOD)
brdf_warnings(brdf_fw_drivers)

file(GLOB BRDF_FW_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/geometry/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/pipeline/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/app/*.cpp)
list(FILTER BRDF_FW_SOURCES EXCLUDE REGEX "/app/(main|soak_main)\\.cpp$")
add_library(brdf_firmware STATIC ${BRDF_FW_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/firmware.cpp)
target_include_directories(brdf_firmware PUBLIC ${BRDF_ROOT})
target_link_libraries(brdf_firmware PUBLIC brdf_fw_drivers brdf_format brdf_signature
                      brdf_runtime brdf_line)
brdf_warnings(brdf_firmware)
# `brdf-sensor --version` and every output header: the project VERSION (top-level CMakeLists.txt).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/firmware.cpp PROPERTIES
                            COMPILE_DEFINITIONS "BRDF_VERSION=\"${PROJECT_VERSION}\"")

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/app/main.cpp)
  add_executable(brdf-sensor ${CMAKE_CURRENT_SOURCE_DIR}/app/main.cpp)
  target_link_libraries(brdf-sensor PRIVATE brdf_firmware)
  brdf_warnings(brdf-sensor)
endif()

# The soak run (firmware/app/soak.h): a benchmark-style program, not a unit test.
add_executable(brdf-soak ${CMAKE_CURRENT_SOURCE_DIR}/app/soak_main.cpp)
target_link_libraries(brdf-soak PRIVATE brdf_firmware)
brdf_warnings(brdf-soak)

# Layering check: the firmware's libraries may link only these.
function(brdf_firmware_layering target)
  set(allowed brdf_fw_drivers brdf_firmware brdf_format brdf_signature brdf_runtime brdf_line
              brdf_site Threads::Threads PkgConfig::GPIOD PkgConfig::SODIUM)
  get_target_property(libs ${target} LINK_LIBRARIES)
  foreach(lib IN LISTS libs)
    string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" lib "${lib}")
    if(NOT lib IN_LIST allowed)
      message(FATAL_ERROR "firmware layering: ${target} links ${lib}; the firmware may link "
                          "only lut/format, lut/runtime, lut/site, lut/line, libgpiod, libsodium and its own libraries")
    endif()
  endforeach()
endfunction()
foreach(t brdf_signature brdf_site brdf_line brdf_fw_drivers brdf_firmware brdf-sensor)
  if(TARGET ${t})
    brdf_firmware_layering(${t})
  endif()
endforeach()

# The board build carries its own unit tests (the product build lists them in tests/).
if(BRDF_FIRMWARE_STANDALONE AND BRDF_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  file(GLOB BRDF_FW_TEST_SOURCES CONFIGURE_DEPENDS ${BRDF_ROOT}/tests/firmware/*.cpp)
  if(NOT BRDF_FW_TEST_SOURCES)
    return()
  endif()
  add_executable(firmware_tests ${BRDF_FW_TEST_SOURCES})
  target_link_libraries(firmware_tests PRIVATE brdf_firmware GTest::gtest GTest::gtest_main
                                               GTest::gmock)
  target_compile_definitions(firmware_tests PRIVATE BRDF_SOURCE_DIR="${BRDF_ROOT}")
  brdf_warnings(firmware_tests)
  gtest_discover_tests(firmware_tests DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 120
                       PROPERTIES TIMEOUT 600)
endif()
