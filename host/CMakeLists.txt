# host/: the workstation harness. Cube I/O through GDAL (ENVI BIL/BIP/BSQ, GeoTIFF), replay of
# recorded flights through the firmware's correction kernel (lut/runtime, the same library the
# board links), validation against the double-precision reference physics (lut/physics),
# pictures through OpenCV and Markdown reports. Host only: nothing in lut/ or firmware/
# includes host/.
find_package(GDAL CONFIG REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(Threads REQUIRED)

file(GLOB BRDF_HOST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(brdf_host STATIC ${BRDF_HOST_SOURCES})
target_include_directories(brdf_host PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(brdf_host SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(brdf_host
                      PUBLIC brdf_firmware brdf_line brdf_runtime brdf_format brdf_io brdf_physics
                             Threads::Threads
                      PRIVATE GDAL::GDAL ${OpenCV_LIBS})
# The reference chain and the baker (lut/bake) for validation and the demo.
if(TARGET brdf_bake)
  target_link_libraries(brdf_host PUBLIC brdf_bake)
endif()
brdf_warnings(brdf_host)
target_link_libraries(brdf_host PUBLIC brdf_site)  # site packs (lut/site): `brdf site`, georeferencing
