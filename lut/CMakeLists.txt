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

# lut/format (the table file container, standard library only; brdf_signature, its Ed25519
# signatures, libsodium) and lut/runtime (the fixed-point kernel, standard library only), the
# layers the firmware links: in their own CMakeLists.txt, which firmware/CMakeLists.txt also
# adds in its standalone build.
add_subdirectory(format)
add_subdirectory(runtime)
add_subdirectory(line)  # lut/line: the per-line correction of the board and the host replay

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
target_link_libraries(brdf_bake PUBLIC brdf_runtime brdf_site brdf_format brdf_io brdf_physics
                      PRIVATE tomlplusplus::tomlplusplus Eigen3::Eigen)
brdf_warnings(brdf_bake)
# The tool version written into every table's provenance ("brdf X.Y.Z"): the project VERSION of
# the top-level CMakeLists.txt, the one place it is written.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/bake/baker.cpp PROPERTIES
                            COMPILE_DEFINITIONS "BRDF_VERSION=\"${PROJECT_VERSION}\"")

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
