# lut/physics: double-precision reference physics. Standard library only.
file(GLOB BRDF_PHYSICS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/physics/*.cpp)
add_library(brdf_physics STATIC ${BRDF_PHYSICS_SOURCES})
target_include_directories(brdf_physics PUBLIC ${PROJECT_SOURCE_DIR})
brdf_warnings(brdf_physics)

# lut/io: readers for model/scene TOML, refractiveindex.info YAML and CSV tables.
find_package(tomlplusplus REQUIRED)
find_package(yaml-cpp REQUIRED)
file(GLOB BRDF_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/io/*.cpp)
add_library(brdf_io STATIC ${BRDF_IO_SOURCES})
target_include_directories(brdf_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(brdf_io PUBLIC brdf_physics PRIVATE tomlplusplus::tomlplusplus yaml-cpp)
brdf_warnings(brdf_io)

# lut/format: the table file container (standard library only; linked by the firmware).
file(GLOB BRDF_FORMAT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/format/*.cpp)
list(FILTER BRDF_FORMAT_SOURCES EXCLUDE REGEX "/format/signature\\.cpp$")
add_library(brdf_format STATIC ${BRDF_FORMAT_SOURCES})
target_include_directories(brdf_format PUBLIC ${PROJECT_SOURCE_DIR})
brdf_warnings(brdf_format)

# lut/format/signature: Ed25519 table signatures and key files (libsodium; linked by the
# firmware and the tools). docs/security.md.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium>=1.0.18)
add_library(brdf_signature STATIC ${CMAKE_CURRENT_SOURCE_DIR}/format/signature.cpp)
target_include_directories(brdf_signature PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(brdf_signature PUBLIC brdf_format PRIVATE PkgConfig::SODIUM)
brdf_warnings(brdf_signature)

# lut/runtime: fixed-point types, interpolation, the per-pixel correction kernel (standard
# library only; linked by the firmware). It must never link brdf_physics: checked below and by
# tests/lut/test_layering.cpp.
file(GLOB BRDF_RUNTIME_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/runtime/*.cpp)
add_library(brdf_runtime STATIC ${BRDF_RUNTIME_SOURCES})
target_include_directories(brdf_runtime PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(brdf_runtime PUBLIC brdf_format)
brdf_warnings(brdf_runtime)
brdf_runtime_options(brdf_runtime)  # cmake/Warnings.cmake

# lut/fit: measured-data readers (CSV, MERL), synthetic CASI-like scans, solver-based fitting
# (Ceres) and residual plots (OpenCV). Physics + io + Ceres + Eigen; used by tools only.
find_package(Ceres REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
file(GLOB BRDF_FIT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fit/*.cpp)
add_library(brdf_fit STATIC ${BRDF_FIT_SOURCES})
target_include_directories(brdf_fit PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(brdf_fit SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(brdf_fit PUBLIC brdf_io brdf_physics
                      PRIVATE Ceres::ceres tomlplusplus::tomlplusplus ${OpenCV_LIBS})
brdf_warnings(brdf_fit)

# lut/bake: scene -> correction tables, the reference chain and the error measurement
# (physics, model files, toml++, Eigen for the spectral x angular SVD).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
file(GLOB BRDF_BAKE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bake/*.cpp)
add_library(brdf_bake STATIC ${BRDF_BAKE_SOURCES})
target_include_directories(brdf_bake PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(brdf_bake PUBLIC brdf_runtime brdf_format brdf_io brdf_physics
                      PRIVATE tomlplusplus::tomlplusplus Eigen3::Eigen)
brdf_warnings(brdf_bake)

# Layering: the firmware-facing libraries must not reach the physics, I/O or bake layers.
foreach(lib brdf_format brdf_runtime)
  get_target_property(_brdf_links ${lib} LINK_LIBRARIES)
  if(_brdf_links)
    foreach(forbidden brdf_physics brdf_io brdf_bake tomlplusplus::tomlplusplus yaml-cpp Eigen3::Eigen)
      if(forbidden IN_LIST _brdf_links)
        message(FATAL_ERROR "${lib} links ${forbidden}: lut/format and lut/runtime are standard-library only")
      endif()
    endforeach()
  endif()
endforeach()
add_subdirectory(bench)  # lut/bench: `brdf bench`'s measurements (own CMakeLists.txt)
add_subdirectory(site)  # lut/site: site packs and direct georeferencing (std + lut/format)
