# lut/runtime: fixed-point types, interpolation, the per-pixel correction kernel (standard
# library only; linked by the firmware, the host replay and the tools). It must never link
# brdf_physics: checked by lut/CMakeLists.txt and tests/lut/test_layering.cpp. Added by
# lut/CMakeLists.txt in the product build and by firmware/CMakeLists.txt in the firmware's
# standalone build (the board's cross build), each only where the target does not exist yet;
# needs brdf_format (lut/format) first.
if(TARGET brdf_runtime)
  message(FATAL_ERROR "lut/runtime added twice: add it only where TARGET brdf_runtime is false")
endif()
get_filename_component(BRDF_RUNTIME_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)

file(GLOB BRDF_RUNTIME_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(brdf_runtime STATIC ${BRDF_RUNTIME_SOURCES})
target_include_directories(brdf_runtime PUBLIC ${BRDF_RUNTIME_ROOT})
target_link_libraries(brdf_runtime PUBLIC brdf_format)
brdf_warnings(brdf_runtime)
brdf_runtime_options(brdf_runtime)  # cmake/Warnings.cmake
# The portable kernel (kernel.cpp, its lane traits in inversion.h) multiplies and adds in two
# roundings on every target: GCC's default in C++ mode, -ffp-contract=fast, would fuse a * b + c
# where the target has an FMA (aarch64), and the board would no longer compute the bits of the
# portable path that the x86 tests check. (No effect on x86-64's baseline, which has no FMA; the
# x86 intrinsics files keep the default, their FMAs are explicit.)
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/kernel.cpp PROPERTIES COMPILE_OPTIONS
                            -ffp-contract=off)
