# libFuzzer targets, one per mesh reader (-DSOFTINV_BUILD_FUZZ=ON, clang only; scripts/fuzz.sh runs them).
# Each target compiles the reader sources it needs with the fuzzer's coverage instrumentation and
# ASan + UBSan, so it does not depend on the rest of softinv::core.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SOFTINV_BUILD_FUZZ needs clang (libFuzzer), got ${CMAKE_CXX_COMPILER_ID}")
endif()

set(SOFTINV_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -g -O1)
set(SOFTINV_FUZZ_COMMON ${PROJECT_SOURCE_DIR}/core/parse_cursor.cpp ${PROJECT_SOURCE_DIR}/core/mesh.cpp)

function(softinv_add_fuzzer name)
  add_executable(${name} ${CMAKE_CURRENT_SOURCE_DIR}/${name}.cpp ${SOFTINV_FUZZ_COMMON} ${ARGN})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE ${SOFTINV_FUZZ_FLAGS})
  target_link_options(${name} PRIVATE ${SOFTINV_FUZZ_FLAGS})
  target_link_libraries(${name} PRIVATE Eigen3::Eigen softinv::warnings)
endfunction()

softinv_add_fuzzer(fuzz_vtk_reader ${PROJECT_SOURCE_DIR}/core/vtk_reader.cpp)
softinv_add_fuzzer(fuzz_msh_reader ${PROJECT_SOURCE_DIR}/core/msh_reader.cpp)
softinv_add_fuzzer(fuzz_stl_reader ${PROJECT_SOURCE_DIR}/core/stl_reader.cpp)
