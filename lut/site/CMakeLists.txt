# lut/site: the site pack (terrain, materials, horizons of a survey area in the table container)
# and direct georeferencing of look rays on it. Standard library + lut/format only, so the
# firmware can link it (no GDAL, PROJ or Eigen: the geodesy is analytic).
file(GLOB BRDF_SITE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER BRDF_SITE_SOURCES EXCLUDE REGEX "/site_signature\\.cpp$")
add_library(brdf_site STATIC ${BRDF_SITE_SOURCES})
target_include_directories(brdf_site PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(brdf_site PUBLIC brdf_format)
brdf_warnings(brdf_site)

# The streamed signature check of a site pack (libsodium, as brdf_signature).
add_library(brdf_site_signature STATIC ${CMAKE_CURRENT_SOURCE_DIR}/site_signature.cpp)
target_include_directories(brdf_site_signature PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(brdf_site_signature PUBLIC brdf_site brdf_signature PRIVATE PkgConfig::SODIUM)
brdf_warnings(brdf_site_signature)
