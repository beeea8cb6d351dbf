# The Blender add-on, assembled with the native module inside:
#   build/addon/hqd_uv/        the add-on folder (addon/*.py, blender_manifest.toml, hqd/ = the
#                              Python package built by hqd_python and hqd_c, copied from
#                              build/python/hqd, with the shared libraries they need:
#                              bundle_libs.cmake)
#   build/hqd_uv.zip           that folder zipped (top-level folder hqd_uv/): installs with
#                              Preferences > Add-ons > Install in Blender 3.x/4.x, and as an
#                              extension (Install from Disk) in 4.2+, which accepts one top-level
#                              folder holding blender_manifest.toml.
# Target: hqd_addon (part of ALL).  Needs the Python module target hqd_python.
if(NOT TARGET hqd_python)
  message(STATUS "hqd_addon: the Python module (hqd_python) is not built; the add-on is not packaged")
  return()
endif()

set(HQD_ADDON_STAGE ${CMAKE_BINARY_DIR}/addon)
set(HQD_ADDON_DIR ${HQD_ADDON_STAGE}/hqd_uv)
set(HQD_ADDON_ZIP ${CMAKE_BINARY_DIR}/hqd_uv.zip)
set(HQD_ADDON_MANIFEST ${CMAKE_CURRENT_SOURCE_DIR}/../blender_manifest.toml)
set(HQD_ADDON_SOURCES __init__.py headless.py meshdata.py native.py operators.py panels.py preview.py props.py)
list(TRANSFORM HQD_ADDON_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/ OUTPUT_VARIABLE HQD_ADDON_SOURCE_PATHS)

# The module package as hqd_python leaves it (the compiled module and its pure-Python files).
set(HQD_PYTHON_PACKAGE ${CMAKE_BINARY_DIR}/python/hqd)

add_custom_command(
  OUTPUT ${HQD_ADDON_ZIP}
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${HQD_ADDON_DIR}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${HQD_ADDON_DIR}
  COMMAND ${CMAKE_COMMAND} -E copy ${HQD_ADDON_SOURCE_PATHS} ${HQD_ADDON_MANIFEST} ${HQD_ADDON_DIR}/
  COMMAND ${CMAKE_COMMAND} -E copy_directory ${HQD_PYTHON_PACKAGE} ${HQD_ADDON_DIR}/hqd
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${HQD_ADDON_DIR}/hqd/__pycache__
  COMMAND ${CMAKE_COMMAND} -DMODULE=$<TARGET_FILE:hqd_python> -DDEST=${HQD_ADDON_DIR}/hqd
          -P ${CMAKE_CURRENT_SOURCE_DIR}/bundle_libs.cmake
  COMMAND ${CMAKE_COMMAND} -DMODULE=$<TARGET_FILE:hqd_c> -DDEST=${HQD_ADDON_DIR}/hqd
          -P ${CMAKE_CURRENT_SOURCE_DIR}/bundle_libs.cmake
  COMMAND ${CMAKE_COMMAND} -E rm -f ${HQD_ADDON_ZIP}
  COMMAND ${CMAKE_COMMAND} -E chdir ${HQD_ADDON_STAGE} ${CMAKE_COMMAND} -E tar cf ${HQD_ADDON_ZIP} --format=zip hqd_uv
  DEPENDS ${HQD_ADDON_SOURCE_PATHS} ${HQD_ADDON_MANIFEST} $<TARGET_FILE:hqd_python> $<TARGET_FILE:hqd_c>
          ${CMAKE_CURRENT_SOURCE_DIR}/bundle_libs.cmake
          ${HQD_PYTHON_PACKAGE}/__init__.py ${HQD_PYTHON_PACKAGE}/_args.py ${HQD_PYTHON_PACKAGE}/_cnative.py
  COMMENT "Assembling the Blender add-on: build/addon/hqd_uv and build/hqd_uv.zip"
  VERBATIM)
add_custom_target(hqd_addon ALL DEPENDS ${HQD_ADDON_ZIP})
add_dependencies(hqd_addon hqd_python hqd_c)
if(TARGET hqd_python_files)
  add_dependencies(hqd_addon hqd_python_files)
endif()
