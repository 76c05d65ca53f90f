# lut/line: the per-line correction shared by the board (firmware/pipeline) and the host replay
# (host/replay): transpose, geometry, kernel, flags, with buffers allocated once, and the site's
# part (georeferencing, facet frames, materials). Standard library + lut/runtime + lut/site
# only, so the firmware can link it. Added by lut/CMakeLists.txt in the
# product build and by firmware/CMakeLists.txt in the firmware's standalone build, each only
# where the target does not exist yet; needs brdf_runtime and brdf_site.
if(TARGET brdf_line)
  message(FATAL_ERROR "lut/line added twice: add it only where TARGET brdf_line is false")
endif()
get_filename_component(BRDF_LINE_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)
file(GLOB BRDF_LINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(brdf_line STATIC ${BRDF_LINE_SOURCES})
target_include_directories(brdf_line PUBLIC ${BRDF_LINE_ROOT})
target_link_libraries(brdf_line PUBLIC brdf_runtime brdf_site)
brdf_warnings(brdf_line)
