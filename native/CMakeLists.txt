find_package(OpenMesh REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)

add_library(hqd
  src/mesh.cpp
  src/mesh_io.cpp
  src/loops.cpp
  src/loop_search.cpp
  src/foliation.cpp
  src/graph_search.cpp
  src/diffusion.cpp
  src/fast_diffusion.cpp
  src/pole_escape.cpp
  src/pole_repair.cpp
  src/pipeline.cpp
  src/subdivision.cpp
  src/coarsening.cpp
  src/generate.cpp
  src/uv_output.cpp
  src/natural_coords.cpp
  src/intrinsic.cpp
  src/uv_transfer.cpp
  src/parameterize.cpp
  src/report.cpp
)
target_include_directories(hqd PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hqd PUBLIC OpenMeshCore Eigen3::Eigen Threads::Threads nlohmann_json::nlohmann_json)
target_compile_definitions(hqd PUBLIC _USE_MATH_DEFINES)
# Position-independent so the Python module (a shared object) can link the static library.
set_target_properties(hqd PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_options(hqd PRIVATE -Wall -Wextra)
# Optional METIS (Debian: libmetis-dev): nested-dissection ordering for the Fast solver's
# factorizations (about half the time of AMD on mesh Laplacians).
find_library(HQD_METIS_LIBRARY metis)
find_path(HQD_METIS_INCLUDE metis.h)
if(HQD_METIS_LIBRARY AND HQD_METIS_INCLUDE)
  target_include_directories(hqd PRIVATE ${HQD_METIS_INCLUDE})
  target_link_libraries(hqd PRIVATE ${HQD_METIS_LIBRARY})
  target_compile_definitions(hqd PRIVATE HQD_HAVE_METIS)
  message(STATUS "METIS: ${HQD_METIS_LIBRARY}")
endif()
# Optional CHOLMOD (Debian: libsuitesparse-dev) for the Fast diffusion's sparse solves.
find_library(HQD_CHOLMOD_LIBRARY cholmod)
find_path(HQD_CHOLMOD_INCLUDE cholmod.h PATH_SUFFIXES suitesparse)
if(HQD_CHOLMOD_LIBRARY AND HQD_CHOLMOD_INCLUDE)
  target_include_directories(hqd PRIVATE ${HQD_CHOLMOD_INCLUDE})
  target_link_libraries(hqd PUBLIC ${HQD_CHOLMOD_LIBRARY})
  target_compile_definitions(hqd PRIVATE HQD_HAVE_CHOLMOD)
endif()

add_executable(hqd_cli cli/main.cpp)
set_target_properties(hqd_cli PROPERTIES OUTPUT_NAME hqd)
target_link_libraries(hqd_cli PRIVATE hqd)
target_compile_options(hqd_cli PRIVATE -Wall -Wextra)

option(HQD_BUILD_PYTHON "Build the Python module hqd._native (needs pybind11 and Python headers)" ON)
if(HQD_BUILD_PYTHON)
  add_subdirectory(python)
endif()
