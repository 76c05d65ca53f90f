# The Python package brdf_lwir: a pybind11 module (_brdf) over the same C++ libraries as the
# `brdf` command, and pure-Python parts (the Dask campaign runner). Debian's pybind11-dev and
# the Debian interpreter (/usr/bin/python3 unless Python_EXECUTABLE says otherwise).
#
# Build-tree layout (import with PYTHONPATH=<build>/tools/python):
#   <build>/tools/python/brdf_lwir/__init__.py, campaign.py, ...   copied from here
#   <build>/tools/python/brdf_lwir/_brdf.cpython-*.so              the native module
if(NOT DEFINED Python_EXECUTABLE AND NOT DEFINED PYTHON_EXECUTABLE)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Interpreter the brdf_lwir module is built for")
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python COMPONENTS Interpreter Development.Module REQUIRED)
find_package(pybind11 CONFIG REQUIRED)

set(BRDF_PY_PACKAGE_DIR ${CMAKE_CURRENT_BINARY_DIR}/brdf_lwir)

pybind11_add_module(brdf_python MODULE NO_EXTRAS brdf_module.cpp)
set_target_properties(brdf_python PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
set_target_properties(brdf_python PROPERTIES
  OUTPUT_NAME _brdf
  LIBRARY_OUTPUT_DIRECTORY ${BRDF_PY_PACKAGE_DIR})
target_include_directories(brdf_python PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(brdf_python PRIVATE brdf_host brdf_bake brdf_fit brdf_runtime brdf_format
                      brdf_io brdf_physics)
brdf_warnings(brdf_python)

# The pure-Python files, copied next to the module (re-copied when they change).
file(GLOB BRDF_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/brdf_lwir/*.py)
foreach(src ${BRDF_PY_SOURCES})
  get_filename_component(name ${src} NAME)
  configure_file(${src} ${BRDF_PY_PACKAGE_DIR}/${name} COPYONLY)
endforeach()

# The module is a shared object, so every static library it links is compiled position-
# independent (-fPIC instead of the toolchain's default -fPIE: the same code and arithmetic,
# addressed through the GOT). host/ and firmware/ define their libraries after tools/, so the
# walk over the link graph runs at the end of the top-level directory.
function(brdf_python_make_pic target)
  get_property(done GLOBAL PROPERTY BRDF_PYTHON_PIC_DONE)
  foreach(kind LINK_LIBRARIES INTERFACE_LINK_LIBRARIES)
    get_target_property(deps ${target} ${kind})
    if(NOT deps)
      continue()
    endif()
    foreach(dep ${deps})
      if(NOT TARGET ${dep} OR dep IN_LIST done)
        continue()
      endif()
      get_target_property(imported ${dep} IMPORTED)
      get_target_property(type ${dep} TYPE)
      if(imported OR NOT type MATCHES "^(STATIC|OBJECT)_LIBRARY$")
        continue()
      endif()
      set_property(TARGET ${dep} PROPERTY POSITION_INDEPENDENT_CODE ON)
      set_property(GLOBAL APPEND PROPERTY BRDF_PYTHON_PIC_DONE ${dep})
      get_property(done GLOBAL PROPERTY BRDF_PYTHON_PIC_DONE)
      brdf_python_make_pic(${dep})
    endforeach()
  endforeach()
endfunction()
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL brdf_python_make_pic brdf_python)
