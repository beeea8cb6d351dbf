cmake_minimum_required(VERSION 3.20)
project(hqd_uv VERSION 0.1.0 LANGUAGES CXX)

# Global conformal UVs via holomorphic quadratic differentials (Zhao, Wang & Wang).
# Builds the native library, the `hqd` command-line tool (build/bin/hqd), tests and benchmarks.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(HQD_BUILD_TESTS "Build the tests" ON)
option(HQD_BUILD_BENCH "Build the benchmark programs" ON)

add_subdirectory(native)

if(HQD_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(HQD_BUILD_BENCH)
  add_subdirectory(bench)
endif()
