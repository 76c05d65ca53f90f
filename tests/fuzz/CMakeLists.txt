# tests/fuzz: libFuzzer targets, one per parser of outside input. Built only in a fuzz build:
#   cmake --preset fuzz      (clang, -DCMAKE_PROJECT_INCLUDE=cmake/Sanitizers.cmake,
#                             BRDF_SANITIZE=fuzzer,address,undefined, BRDF_FUZZ=ON)
# and run by .ci/fuzz.sh. The feeds (feed_*.h) are shared with tests/fuzz_regressions, which the
# plain build runs on every seed and regression input.
if(NOT DEFINED BRDF_FUZZ_LINK_FLAG)
  message(FATAL_ERROR "BRDF_FUZZ=ON needs the fuzzer instrumentation: configure with clang and "
                      "-DCMAKE_PROJECT_INCLUDE=<src>/cmake/Sanitizers.cmake "
                      "-DBRDF_SANITIZE=fuzzer,address,undefined (cmake --preset fuzz)")
endif()

set(BRDF_FUZZ_TARGETS "")
function(brdf_fuzz_target name)
  add_executable(fuzz_${name} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE ${ARGN})
  target_link_options(fuzz_${name} PRIVATE ${BRDF_FUZZ_LINK_FLAG})
  target_compile_definitions(fuzz_${name} PRIVATE BRDF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  brdf_warnings(fuzz_${name})
  set(BRDF_FUZZ_TARGETS ${BRDF_FUZZ_TARGETS} fuzz_${name} PARENT_SCOPE)
endfunction()

brdf_fuzz_target(model_toml brdf_io brdf_physics)
brdf_fuzz_target(scene_toml brdf_io brdf_physics)
brdf_fuzz_target(bake_scene brdf_bake brdf_io brdf_physics)
brdf_fuzz_target(csv brdf_io)
brdf_fuzz_target(atmosphere_csv brdf_io brdf_physics)
# The measurement and MERL readers are compiled in from lut/fit alone: the rest of brdf_fit
# (solver, spec reader) is not needed to parse their files.
brdf_fuzz_target(measurements_csv brdf_io brdf_physics)
target_sources(fuzz_measurements_csv PRIVATE ${PROJECT_SOURCE_DIR}/lut/fit/measurements.cpp)
brdf_fuzz_target(merl brdf_io brdf_physics)
target_sources(fuzz_merl PRIVATE ${PROJECT_SOURCE_DIR}/lut/fit/measurements.cpp
                                 ${PROJECT_SOURCE_DIR}/lut/fit/merl.cpp)
brdf_fuzz_target(envi_header brdf_host brdf_bake)
brdf_fuzz_target(envi_cube brdf_host)
brdf_fuzz_target(line_nav brdf_host brdf_firmware)
brdf_fuzz_target(nav_record brdf_fw_drivers)
brdf_fuzz_target(sensor_config brdf_firmware)
brdf_fuzz_target(lut_file brdf_firmware brdf_runtime brdf_format)
brdf_fuzz_target(nk_yaml brdf_io brdf_physics)
# lut/fit/fit_spec.cpp captures structured bindings in lambdas (C++20; clang >= 16): with an
# older clang the spec reader does not compile, and its target is left out with a warning
# (.ci/fuzz.sh then reports it as skipped).
include(CheckCXXSourceCompiles)
set(CMAKE_REQUIRED_FLAGS "-std=c++20")
check_cxx_source_compiles("
  #include <map>
  int main() {
    std::map<int, int> m{{1, 2}};
    int s = 0;
    for (const auto& [k, v] : m) s += [&] { return k + v; }();
    return s == 3 ? 0 : 1;
  }" BRDF_FUZZ_CXX_CAPTURES_BINDINGS)
unset(CMAKE_REQUIRED_FLAGS)
if(BRDF_FUZZ_CXX_CAPTURES_BINDINGS)
  brdf_fuzz_target(fit_spec brdf_fit brdf_io brdf_physics)
else()
  message(WARNING "fuzz_fit_spec is not built: lut/fit/fit_spec.cpp captures structured "
                  "bindings in lambdas, which ${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION} "
                  "does not support")
endif()

add_custom_target(fuzz_all DEPENDS ${BRDF_FUZZ_TARGETS})

# The generator of the committed lut_file seeds (not run by CI).
add_executable(fuzz_make_lut_seeds ${CMAKE_CURRENT_SOURCE_DIR}/make_lut_seeds.cpp)
target_link_libraries(fuzz_make_lut_seeds PRIVATE brdf_runtime brdf_format)
brdf_warnings(fuzz_make_lut_seeds)
