find_package(GTest REQUIRED)
include(GoogleTest)

# One test executable per layer folder; each TEST becomes its own ctest entry.
function(brdf_test_suite name folder)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(${name} ${sources})
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main GTest::gmock)
  target_compile_definitions(${name} PRIVATE
    BRDF_DATA_DIR="${BRDF_DATA_DIR}"
    BRDF_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    BRDF_TOOL_PATH="$<TARGET_FILE:brdf>")
  brdf_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

brdf_test_suite(physics_tests physics brdf_physics)
brdf_test_suite(io_tests io brdf_io brdf_physics)
brdf_test_suite(tool_tests tools brdf_io brdf_physics)
if(TARGET tool_tests)
  add_dependencies(tool_tests brdf)
endif()

# lut/format + lut/runtime + lut/bake: the table file, the fixed-point runtime and the baker.
brdf_test_suite(lut_tests lut brdf_bake brdf_runtime brdf_signature brdf_format brdf_io brdf_physics)
if(TARGET lut_tests)
  add_dependencies(lut_tests brdf)
endif()

# firmware/: the on-board program (drivers, fakes, pipeline); firmware/host: tests that also link the
# physics (the on-board sun ephemeris against SPA).
brdf_test_suite(firmware_tests firmware brdf_firmware)
brdf_test_suite(firmware_host_tests firmware/host brdf_firmware brdf_physics)

# The soak run, shortened (firmware/app/soak.h, brdf-soak): one simulated hour of flight with
# every fault kind, about 30 s of one core; it asserts the invariants (its exit status), never
# timing. Label `soak`: `ctest -LE soak` is the quick suite without it.
# (brdf-soak is defined in firmware/, configured after this folder: add_test resolves it.)
add_test(NAME firmware_soak_short
         COMMAND brdf-soak --lut ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/lut_file/ok-three-materials.lut
                 --duration-s 3600 --fault-rate 0.003 --quiet)
# COST: the longest single test (about 4 min under ThreadSanitizer); ctest -jN starts it first
# rather than last, so it runs beside the others instead of after them.
set_tests_properties(firmware_soak_short PROPERTIES LABELS soak TIMEOUT 900 COST 1000)
brdf_test_suite(fit_tests fit brdf_fit brdf_io brdf_physics)
# tests/atmosphere: spectral atmosphere files, importers, band integrals, scene and truth check.
brdf_test_suite(atmosphere_tests atmosphere brdf_bake brdf_runtime brdf_format brdf_io brdf_physics)
if(TARGET atmosphere_tests)
  add_dependencies(atmosphere_tests brdf)
endif()

# host/: cube I/O, replay, validation, pictures (GDAL, OpenCV; external-client tests).
brdf_test_suite(host_tests host brdf_host)
if(TARGET host_tests)
  add_dependencies(host_tests brdf)
endif()

# Independent long-double cross-check of `brdf eval` / `brdf dhr` (runs the executable).
brdf_test_suite(crosscheck_tests crosscheck brdf_io brdf_physics)
if(TARGET crosscheck_tests)
  add_dependencies(crosscheck_tests brdf)
endif()

# Stored fuzz inputs (seed corpora and minimized findings of tests/fuzz) through every parser,
# with the same feeds and properties as the libFuzzer targets: every finding stays fixed.
option(BRDF_FUZZ_REGRESSIONS "Run the stored fuzz inputs through every parser" ON)
if(BRDF_FUZZ_REGRESSIONS)
  brdf_test_suite(fuzz_regression_tests fuzz_regressions brdf_firmware brdf_host brdf_bake brdf_fit
                  brdf_runtime brdf_format brdf_io brdf_physics)
  # One ctest entry per stored finding (the executable lists the files when it is discovered): a
  # finding added or removed relinks the suite, so the discovered list follows the folder.
  file(GLOB_RECURSE BRDF_FUZZ_FINDINGS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/regressions/*)
  set_property(TARGET fuzz_regression_tests APPEND PROPERTY LINK_DEPENDS ${BRDF_FUZZ_FINDINGS})
endif()

# libFuzzer targets: only in a fuzz build (cmake --preset fuzz; .ci/fuzz.sh).
if(BRDF_FUZZ)
  add_subdirectory(fuzz)
endif()

# fit_tests run `brdf synth` and `brdf fit` too.
if(TARGET fit_tests)
  add_dependencies(fit_tests brdf)
endif()

# Python bindings (tools/python: brdf_lwir) and the Dask campaign: pytest under the interpreter
# the module is built for (Debian's /usr/bin/python3), importing the module from the build tree.
if(TARGET brdf_python)
  add_test(NAME python_tests
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python_tests PROPERTIES
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/tools/python;PYTHONDONTWRITEBYTECODE=1;BRDF_TOOL=$<TARGET_FILE:brdf>;BRDF_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
    TIMEOUT 300)
endif()

# The repository stands alone: no tracked file outside the documentation refers outside the tree
# (.ci/check_standalone.py; a user's clone has nothing beside it).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME repository_stands_alone
         COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/.ci/check_standalone.py ${PROJECT_SOURCE_DIR})
add_subdirectory(site)  # lut/site and `brdf site`: site packs, georeferencing (tests/site/CMakeLists.txt)
