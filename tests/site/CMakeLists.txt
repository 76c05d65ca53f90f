# Site packs (lut/site), direct georeferencing and `brdf site` (host/site_build): analytic
# terrain written as GeoTIFF through GDAL, checked against closed forms, an independent
# geodesy, PROJ and gdaldem.
find_package(GDAL CONFIG REQUIRED)
brdf_test_suite(site_tests . brdf_line brdf_site_signature brdf_site brdf_host brdf_runtime brdf_signature brdf_format GDAL::GDAL)
if(TARGET site_tests)
  add_dependencies(site_tests brdf)
endif()

# The georeferencing benchmark (not a test: it prints timings; docs/site.md gives the command).
add_executable(site_georef_bench ${CMAKE_CURRENT_SOURCE_DIR}/bench/georef_bench.cpp)
target_link_libraries(site_georef_bench PRIVATE brdf_site)
brdf_warnings(site_georef_bench)
