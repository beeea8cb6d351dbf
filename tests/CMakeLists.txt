find_package(GTest REQUIRED)

# Shared meshes live beside the project (../shared/meshes); tests that need them skip cleanly
# when the folder is absent.
get_filename_component(HQD_SHARED_MESHES "${CMAKE_SOURCE_DIR}/../shared/meshes" ABSOLUTE)

add_library(hqd_test_support STATIC cpp/support.cpp)
target_link_libraries(hqd_test_support PUBLIC hqd GTest::gtest)
target_compile_definitions(hqd_test_support PUBLIC HQD_SHARED_MESHES="${HQD_SHARED_MESHES}")

foreach(name mesh_io loops foliation diffusion fast_diffusion pole_repair pole_escape wrong_moves uv_output natural_coords auto_loops configurations intrinsic uv_transfer subdivision coarsening)
  add_executable(test_${name} cpp/test_${name}.cpp)
  target_link_libraries(test_${name} PRIVATE hqd_test_support GTest::gtest_main)
  gtest_discover_tests(test_${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 1800)
endforeach()
# Inputs the fuzzers found (tests/fuzz), replayed by test_mesh_io.
target_compile_definitions(test_mesh_io PRIVATE HQD_FUZZ_REGRESSIONS="${CMAKE_CURRENT_SOURCE_DIR}/fuzz/regressions")
# The private parallel loop, tested through its header.
add_executable(test_parallel cpp/test_parallel.cpp)
target_include_directories(test_parallel PRIVATE ${CMAKE_SOURCE_DIR}/native/src)
target_link_libraries(test_parallel PRIVATE Threads::Threads GTest::gtest_main)
gtest_discover_tests(test_parallel DISCOVERY_TIMEOUT 60)
# The threaded LDLT factorization against Eigen's, through its private header (the nested-
# dissection case only where METIS is there, as in the library).
add_executable(test_parallel_ldlt cpp/test_parallel_ldlt.cpp)
target_include_directories(test_parallel_ldlt PRIVATE ${CMAKE_SOURCE_DIR}/native/src)
target_link_libraries(test_parallel_ldlt PRIVATE hqd_test_support GTest::gtest_main)
if(HQD_METIS_LIBRARY AND HQD_METIS_INCLUDE)
  target_include_directories(test_parallel_ldlt PRIVATE ${HQD_METIS_INCLUDE})
  target_link_libraries(test_parallel_ldlt PRIVATE ${HQD_METIS_LIBRARY})
  target_compile_definitions(test_parallel_ldlt PRIVATE HQD_HAVE_METIS)
endif()
gtest_discover_tests(test_parallel_ldlt DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# The C ABI (libhqd_c.so, built with the Python module), called from C++ as C would.
if(TARGET hqd_c)
  add_executable(test_c_api cpp/test_c_api.cpp)
  target_include_directories(test_c_api PRIVATE ${CMAKE_SOURCE_DIR}/native/python)
  target_link_libraries(test_c_api PRIVATE hqd_c GTest::gtest_main)
  gtest_discover_tests(test_c_api DISCOVERY_TIMEOUT 60)
endif()

add_test(NAME cli_bad_inputs
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/bad_inputs.sh $<TARGET_FILE:hqd_cli> ${HQD_SHARED_MESHES})
add_test(NAME cli_demo
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/demo.sh $<TARGET_FILE:hqd_cli>)
add_test(NAME cli_determinism
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/determinism.sh $<TARGET_FILE:hqd_cli> ${HQD_SHARED_MESHES})
add_test(NAME cli_huge_pages
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/huge_pages.sh $<TARGET_FILE:hqd_cli>)
set_tests_properties(cli_huge_pages PROPERTIES TIMEOUT 120)  # a restart loop fails, not hangs

# The Python module (pytest, with Debian's interpreter: the one the module is built for).
if(TARGET hqd_python)
  add_test(NAME python_module
           COMMAND ${HQD_PYTHON} -m pytest -q -rs -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python_module PROPERTIES
                       ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;HQD_CLI=$<TARGET_FILE:hqd_cli>"
                       TIMEOUT 600)
  # The same suite through libhqd_c.so with ctypes (how a Python other than 3.11 calls it).
  add_test(NAME python_module_ctypes
           COMMAND ${HQD_PYTHON} -m pytest -q -rs -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python_module_ctypes PROPERTIES
                       ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;HQD_CLI=$<TARGET_FILE:hqd_cli>;HQD_BACKEND=ctypes"
                       TIMEOUT 600)
endif()

# The Blender add-on, in headless Blender.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/blender/CMakeLists.txt)
  add_subdirectory(blender)
endif()
