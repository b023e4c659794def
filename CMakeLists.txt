cmake_minimum_required(VERSION 3.25)
project(bdl VERSION 0.1.0 LANGUAGES CXX)

# Release with -O3 unless the user asks otherwise: the LBM kernels are the
# hot path and a debug build is two orders of magnitude slower.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# All executables land in build/bin so that scripts and tests find them in one place.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(BDL_NATIVE_ARCH "Tune for the build machine (-march=native)" ON)
option(BDL_BUILD_BENCH "Build the benchmarks in bench/" ON)
option(BDL_BUILD_PALABOS_BENCH "Build the Palabos peer benchmark (needs libplb-dev)" ON)

add_library(bdl_warnings INTERFACE)
target_compile_options(bdl_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
  -Wno-sign-conversion)
add_library(bdl::warnings ALIAS bdl_warnings)

# The kernels rely on `#pragma omp simd` for vectorisation and on OpenMP for
# threads; without -fopenmp the compiler ignores the pragma.
find_package(OpenMP REQUIRED)
add_library(bdl_simd INTERFACE)
target_link_libraries(bdl_simd INTERFACE OpenMP::OpenMP_CXX)
if(BDL_NATIVE_ARCH)
  target_compile_options(bdl_simd INTERFACE -march=native)
endif()
add_library(bdl::simd ALIAS bdl_simd)

find_package(Protobuf REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZMQ REQUIRED IMPORTED_TARGET libzmq)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
# The VTK snapshots' compression (zlib1g-dev, which libprotobuf-dev pulls in as well).
find_package(ZLIB REQUIRED)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(Liggghts)

enable_testing()
find_package(GTest REQUIRED)

add_subdirectory(protocol)
add_subdirectory(lbm_server)
add_subdirectory(dem_adapter)
add_subdirectory(orchestrator)
add_subdirectory(tests)
if(BDL_BUILD_BENCH)
  add_subdirectory(bench)
endif()
