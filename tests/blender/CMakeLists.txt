# Headless Blender tests of the add-on (ctest label "blender").  Each is a script run as
#   blender -b --factory-startup --python-exit-code 1 -P test_x.py -- <build dir>
# on the assembled add-on build/addon/hqd_uv (target hqd_addon, part of ALL: build first).
# Exit 77 means skipped: a shared mesh is absent, or build/addon/hqd_uv is (the Python module
# was not built; checked when the test runs, so the order of add_subdirectory calls does not
# matter).  Without blender on PATH a single test says so and is reported as skipped.
find_program(BLENDER blender)
if(NOT DEFINED HQD_SHARED_MESHES)
  get_filename_component(HQD_SHARED_MESHES "${CMAKE_SOURCE_DIR}/../shared/meshes" ABSOLUTE)
endif()

if(NOT BLENDER)
  message(STATUS "blender not found: the Blender add-on tests are skipped")
  add_test(NAME blender_not_found COMMAND sh -c "echo 'blender not found on PATH: Blender add-on tests skipped'; exit 77")
  set_tests_properties(blender_not_found PROPERTIES LABELS blender SKIP_RETURN_CODE 77)
  return()
endif()

# The interactive (modal) path needs a window: a virtual one from xvfb-run when installed.
find_program(XVFB_RUN xvfb-run)
if(XVFB_RUN)
  add_test(NAME blender_ui
           COMMAND ${XVFB_RUN} -a -s "-screen 0 1280x800x24"
                   ${BLENDER} --factory-startup --enable-event-simulate --python-exit-code 1
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/test_ui.py -- ${CMAKE_BINARY_DIR})
else()
  add_test(NAME blender_ui COMMAND sh -c "echo 'xvfb-run not found: the interactive test is skipped (apt-get install xvfb)'; exit 77")
endif()
set_tests_properties(blender_ui PROPERTIES LABELS blender TIMEOUT 600 SKIP_RETURN_CODE 77)

foreach(name genus2 polygons errors undo worker headless package shared_mesh subdivided)
  add_test(NAME blender_${name}
           COMMAND ${BLENDER} -b --factory-startup --python-exit-code 1
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/test_${name}.py -- ${CMAKE_BINARY_DIR})
  set_tests_properties(blender_${name} PROPERTIES
                       LABELS blender TIMEOUT 600 SKIP_RETURN_CODE 77
                       ENVIRONMENT "HQD_SHARED_MESHES=${HQD_SHARED_MESHES}")
endforeach()

# The add-on on the library's C ABI (how Blender 5.1+, Python 3.13, runs it): the results and
# the background solve with progress and cancel, with hqd/_cnative.py forced.
foreach(name genus2 worker)
  add_test(NAME blender_${name}_ctypes
           COMMAND ${BLENDER} -b --factory-startup --python-exit-code 1
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/test_${name}.py -- ${CMAKE_BINARY_DIR})
  set_tests_properties(blender_${name}_ctypes PROPERTIES
                       LABELS blender TIMEOUT 600 SKIP_RETURN_CODE 77
                       ENVIRONMENT "HQD_SHARED_MESHES=${HQD_SHARED_MESHES};HQD_BACKEND=ctypes")
endforeach()
