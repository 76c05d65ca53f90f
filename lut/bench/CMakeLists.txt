# lut/bench: `brdf bench`'s configurations, timings and reports (speed against error), as a
# library the command line and any other front end call. The baker, the runtime, model files;
# OpenCV for the plot.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
file(GLOB BRDF_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(brdf_bench STATIC ${BRDF_BENCH_SOURCES})
target_include_directories(brdf_bench PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(brdf_bench SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(brdf_bench PUBLIC brdf_bake brdf_runtime brdf_io brdf_physics
                      PRIVATE ${OpenCV_LIBS})
brdf_warnings(brdf_bench)
