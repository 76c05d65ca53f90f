# The `brdf` command: one executable, one source file per subcommand.
file(GLOB BRDF_TOOL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/brdf/*.cpp)
add_executable(brdf ${BRDF_TOOL_SOURCES})
target_include_directories(brdf PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(brdf PRIVATE brdf_io brdf_physics)
brdf_warnings(brdf)

# The host harness subcommands (replay, validate, demo).
target_link_libraries(brdf PRIVATE brdf_host)

# `brdf fit` and `brdf synth` (lut/fit: Ceres, OpenCV).
target_link_libraries(brdf PRIVATE brdf_fit)

# Table subcommands (bake, lut-info, lut-check, bench, keygen): the baker, the runtime, the file
# format and its signatures.
target_link_libraries(brdf PRIVATE brdf_bake brdf_bench brdf_runtime brdf_format brdf_signature)

# Python bindings (brdf_lwir: pybind11 module and the Dask campaign runner).
add_subdirectory(python)

# `brdf bench` plots speed against error with OpenCV (PNG).
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
target_include_directories(brdf SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(brdf PRIVATE ${OpenCV_LIBS})
