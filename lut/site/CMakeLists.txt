# lut/site: the site pack (terrain, materials, horizons of a survey area in the table container)
# and direct georeferencing of look rays on it. Standard library + lut/format only, so the
# firmware can link it (no GDAL, PROJ or Eigen: the geodesy is analytic). Added by
# lut/CMakeLists.txt in the product build and by firmware/CMakeLists.txt in the firmware's
# standalone build, each only where the target does not exist yet.
if(TARGET brdf_site)
  message(FATAL_ERROR "lut/site added twice: add it only where TARGET brdf_site is false")
endif()
get_filename_component(BRDF_SITE_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)
file(GLOB BRDF_SITE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER BRDF_SITE_SOURCES EXCLUDE REGEX "/site_signature\\.cpp$")
add_library(brdf_site STATIC ${BRDF_SITE_SOURCES})
target_include_directories(brdf_site PUBLIC ${BRDF_SITE_ROOT})
target_link_libraries(brdf_site PUBLIC brdf_format)
brdf_warnings(brdf_site)

# The streamed signature check of a site pack (libsodium, as brdf_signature).
add_library(brdf_site_signature STATIC ${CMAKE_CURRENT_SOURCE_DIR}/site_signature.cpp)
target_include_directories(brdf_site_signature PUBLIC ${BRDF_SITE_ROOT})
target_link_libraries(brdf_site_signature PUBLIC brdf_site brdf_signature PRIVATE PkgConfig::SODIUM)
brdf_warnings(brdf_site_signature)
