cmake_minimum_required(VERSION 3.25)
project(softinv VERSION 0.1.0 LANGUAGES CXX C)

# ---- options ---------------------------------------------------------------
set(SOFTINV_CUDA "AUTO" CACHE STRING "Build the CUDA backends in gpu/: AUTO (if nvcc is found), ON, OFF")
set_property(CACHE SOFTINV_CUDA PROPERTY STRINGS AUTO ON OFF)
set(SOFTINV_CUDSS "AUTO" CACHE STRING "Build the gpu-cudss backend (NVIDIA cuDSS, from PyPI by scripts/fetch-cudss.sh): AUTO, ON, OFF")
set_property(CACHE SOFTINV_CUDSS PROPERTY STRINGS AUTO ON OFF)
set(CUDSS_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/third_party/cudss" CACHE PATH "cuDSS folder holding include/cudss.h and lib/libcudss.so*")
option(SOFTINV_BUILD_TESTS "Build the GoogleTest suites in tests/" ON)
option(SOFTINV_BUILD_BENCH "Build the Google Benchmark suites in bench/ (not part of the default build)" OFF)
option(SOFTINV_BUILD_FUZZ "Build the libFuzzer targets in fuzz/ (needs clang)" OFF)
# Unity build: each target compiles its sources in batches of 8 per translation unit, which parse the heavy
# headers (Eigen, CLI11, nlohmann-json, GoogleTest) and instantiate their templates once per batch instead of
# once per file. A clean Release build (CUDA, tests) took 6.6 min instead of about 13.6 on 2 cores
# (2026-12-21), and scripts/test.sh, hence CI, builds twice. So the names at file scope of a target's sources
# (in anonymous namespaces too) must differ from file to file; test files keep theirs in a namespace named
# after the file. Configure with OFF for per-file tools (clang-tidy reads compile_commands.json), for
# incremental work, and to check that each file includes what it uses.
option(SOFTINV_UNITY_BUILD "Compile each target's sources in batches (CMake unity build)" ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type (Release, Debug, RelWithDebInfo, Sanitize)" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(SOFTINV_UNITY_BUILD)
  set(CMAKE_UNITY_BUILD ON)
  set(CMAKE_UNITY_BUILD_BATCH_SIZE 8)
endif()

# Sanitize: ASan + UBSan, exercised by CI on the tests (scripts/test.sh builds it with clang, which compiles it
# about 1.8 times faster than GCC 12). GCC 12's -Wmaybe-uninitialized gives false positives inside libstdc++
# (std::function in <regex>, reached through gtest) under the sanitizers' instrumentation, so it is off in this
# build type only; the Release build keeps it. -g1 (line tables: the reports' stack traces keep their
# file:line) compiles about 13 % faster than -g.
set(CMAKE_CXX_FLAGS_SANITIZE "-O1 -g1 -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=undefined")
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  string(APPEND CMAKE_CXX_FLAGS_SANITIZE " -Wno-maybe-uninitialized")
endif()
set(CMAKE_C_FLAGS_SANITIZE "${CMAKE_CXX_FLAGS_SANITIZE}")
set(CMAKE_EXE_LINKER_FLAGS_SANITIZE "-fsanitize=address,undefined")
set(CMAKE_SHARED_LINKER_FLAGS_SANITIZE "-fsanitize=address,undefined")

# ---- dependencies ----------------------------------------------------------
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_path(SUITESPARSE_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_library(SUITESPARSE_CONFIG_LIBRARY suitesparseconfig REQUIRED)
find_library(METIS_LIBRARY metis REQUIRED)
find_library(GMSH_LIBRARY gmsh REQUIRED)
find_path(GMSH_INCLUDE_DIR gmsh.h REQUIRED)
set(BLA_VENDOR OpenBLAS)
find_package(BLAS REQUIRED)

add_library(softinv_suitesparse INTERFACE)
target_include_directories(softinv_suitesparse SYSTEM INTERFACE ${SUITESPARSE_INCLUDE_DIR})
target_link_libraries(softinv_suitesparse INTERFACE ${CHOLMOD_LIBRARY} ${SUITESPARSE_CONFIG_LIBRARY} ${METIS_LIBRARY} BLAS::BLAS)
add_library(softinv::suitesparse ALIAS softinv_suitesparse)

add_library(softinv_gmsh INTERFACE)
target_include_directories(softinv_gmsh SYSTEM INTERFACE ${GMSH_INCLUDE_DIR})
target_link_libraries(softinv_gmsh INTERFACE ${GMSH_LIBRARY})
add_library(softinv::gmsh ALIAS softinv_gmsh)

# CUDA: auto-detected, overridable.
set(SOFTINV_HAVE_CUDA OFF)
if(NOT SOFTINV_CUDA STREQUAL "OFF")
  include(CheckLanguage)
  if(NOT CMAKE_CUDA_COMPILER AND EXISTS /usr/local/cuda/bin/nvcc)
    set(CMAKE_CUDA_COMPILER /usr/local/cuda/bin/nvcc)
  endif()
  check_language(CUDA)
  if(CMAKE_CUDA_COMPILER)
    set(CMAKE_CUDA_ARCHITECTURES 90 CACHE STRING "CUDA architectures (sm_90 = Hopper)")
    enable_language(CUDA)
    find_package(CUDAToolkit REQUIRED)
    set(SOFTINV_HAVE_CUDA ON)
  elseif(SOFTINV_CUDA STREQUAL "ON")
    message(FATAL_ERROR "SOFTINV_CUDA=ON but no CUDA compiler was found")
  endif()
endif()
message(STATUS "softinv: CUDA backends ${SOFTINV_HAVE_CUDA}")

# cuDSS (optional, not in the CUDA toolkit): the gpu-cudss backend.
set(SOFTINV_HAVE_CUDSS OFF)
if(SOFTINV_HAVE_CUDA AND NOT SOFTINV_CUDSS STREQUAL "OFF")
  find_path(CUDSS_INCLUDE_DIR cudss.h HINTS ${CUDSS_ROOT}/include)
  find_library(CUDSS_LIBRARY NAMES cudss libcudss.so.0 libcudss.so.1 HINTS ${CUDSS_ROOT}/lib)
  if(CUDSS_INCLUDE_DIR AND CUDSS_LIBRARY)
    set(SOFTINV_HAVE_CUDSS ON)
  elseif(SOFTINV_CUDSS STREQUAL "ON")
    message(FATAL_ERROR "SOFTINV_CUDSS=ON but cuDSS was not found under CUDSS_ROOT=${CUDSS_ROOT} (run scripts/fetch-cudss.sh)")
  endif()
endif()
if(SOFTINV_HAVE_CUDSS)
  message(STATUS "softinv: cuDSS backend ON (${CUDSS_LIBRARY})")
else()
  message(STATUS "softinv: cuDSS backend OFF")
endif()

# Warnings for our own targets.
# Drop shared libraries a binary does not use (GPU test binaries need no gmsh on the device machine).
add_link_options(LINKER:--as-needed)

add_library(softinv_warnings INTERFACE)
target_compile_options(softinv_warnings INTERFACE
  $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic -Wshadow -Wno-unused-parameter>)
add_library(softinv::warnings ALIAS softinv_warnings)

# ---- the project -----------------------------------------------------------
add_subdirectory(core)
add_subdirectory(gpu)   # before cpu/: the backend factory in cpu/ links it
add_subdirectory(cpu)
add_subdirectory(solvers)
add_subdirectory(robots)
add_subdirectory(apps)
if(SOFTINV_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SOFTINV_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(SOFTINV_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()
