# lut/format: the table file container (standard library only), and brdf_signature, the Ed25519
# table signatures and key files (libsodium; Debian: libsodium-dev; docs/security.md). Both are
# linked by the firmware and the tools. This folder is added by lut/CMakeLists.txt in the
# product build and by firmware/CMakeLists.txt in the firmware's standalone build (the board's
# cross build), each only where the targets do not exist yet.
if(TARGET brdf_format)
  message(FATAL_ERROR "lut/format added twice: add it only where TARGET brdf_format is false")
endif()
get_filename_component(BRDF_FORMAT_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)

file(GLOB BRDF_FORMAT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER BRDF_FORMAT_SOURCES EXCLUDE REGEX "/signature\\.cpp$")
add_library(brdf_format STATIC ${BRDF_FORMAT_SOURCES})
target_include_directories(brdf_format PUBLIC ${BRDF_FORMAT_ROOT})
brdf_warnings(brdf_format)

find_package(PkgConfig REQUIRED)
# GLOBAL: the imported target is linked from other folders too (lut/site, firmware/).
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET GLOBAL libsodium>=1.0.18)
add_library(brdf_signature STATIC ${CMAKE_CURRENT_SOURCE_DIR}/signature.cpp)
target_include_directories(brdf_signature PUBLIC ${BRDF_FORMAT_ROOT})
target_link_libraries(brdf_signature PUBLIC brdf_format PRIVATE PkgConfig::SODIUM)
brdf_warnings(brdf_signature)
