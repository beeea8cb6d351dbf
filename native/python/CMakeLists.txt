# hqd._native, the Python module, built for the interpreter Blender uses (Debian's Python 3.11:
# /usr/bin/python3 unless Python_EXECUTABLE is given), and libhqd_c.so, the same calls behind a C
# ABI, which hqd/_cnative.py loads with ctypes on any other Python (Blender 5.1+: 3.13).  Output:
# build/python/hqd/ (a package: PYTHONPATH=build/python python3 -c "import hqd").
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python 3.8 COMPONENTS Interpreter Development.Module REQUIRED)
find_package(pybind11 CONFIG REQUIRED)
set(HQD_PYTHON ${Python_EXECUTABLE} CACHE INTERNAL "the interpreter the module is built for (tests use it)")

set(HQD_PYTHON_DIR ${CMAKE_BINARY_DIR}/python/hqd)
# What both bindings share (binding_core.h).
add_library(hqd_binding_core OBJECT binding_core.cpp)
set_target_properties(hqd_binding_core PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden
                      VISIBILITY_INLINES_HIDDEN ON)
target_link_libraries(hqd_binding_core PUBLIC hqd)
target_compile_options(hqd_binding_core PRIVATE -Wall -Wextra)

pybind11_add_module(hqd_python MODULE bindings.cpp)
set_target_properties(hqd_python PROPERTIES OUTPUT_NAME _native LIBRARY_OUTPUT_DIRECTORY ${HQD_PYTHON_DIR})
target_link_libraries(hqd_python PRIVATE hqd_binding_core hqd)
target_compile_definitions(hqd_python PRIVATE HQD_VERSION="${PROJECT_VERSION}")
target_compile_options(hqd_python PRIVATE -Wall -Wextra)
# The add-on zip carries the module's shared libraries next to it (addon/bundle_libs.cmake).  A
# DT_RPATH of $ORIGIN finds them before the system's; RPATH, not RUNPATH, because the loader
# then also uses it for their own dependencies (libcholmod's libamd, ...).  In build/python/hqd
# nothing is bundled and the system's libraries are used.
set_target_properties(hqd_python PROPERTIES BUILD_RPATH "$ORIGIN" INSTALL_RPATH "$ORIGIN")
target_link_options(hqd_python PRIVATE "LINKER:--disable-new-dtags")

# libhqd_c.so (hqd_c.h): no Python inside, so one build serves every CPython; same RPATH rule.
add_library(hqd_c SHARED c_api.cpp)
set_target_properties(hqd_c PROPERTIES OUTPUT_NAME hqd_c LIBRARY_OUTPUT_DIRECTORY ${HQD_PYTHON_DIR}
                      C_VISIBILITY_PRESET hidden CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
                      BUILD_RPATH "$ORIGIN" INSTALL_RPATH "$ORIGIN")
target_link_libraries(hqd_c PRIVATE hqd_binding_core hqd)
target_compile_definitions(hqd_c PRIVATE HQD_VERSION="${PROJECT_VERSION}")
target_compile_options(hqd_c PRIVATE -Wall -Wextra)
# Exported: hqd_c.h (and some libstdc++ template instances), not the library's own symbols.
target_link_options(hqd_c PRIVATE "LINKER:--disable-new-dtags" "LINKER:--exclude-libs,ALL")

# The pure-Python part of the package, copied next to the module.
set(HQD_PY_SOURCES hqd/__init__.py hqd/_args.py hqd/_cnative.py)
foreach(f ${HQD_PY_SOURCES})
  add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/python/${f}
                     COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/${f} ${CMAKE_BINARY_DIR}/python/${f}
                     DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${f})
  list(APPEND HQD_PY_OUTPUTS ${CMAKE_BINARY_DIR}/python/${f})
endforeach()
add_custom_target(hqd_python_files ALL DEPENDS ${HQD_PY_OUTPUTS})
add_dependencies(hqd_python hqd_python_files)
add_dependencies(hqd_c hqd_python_files)
