# softinv::gpu — CUDA compliance backends (cuSPARSE, cuBLAS, cuSOLVER). Without CUDA, stub.cpp provides
# the same functions, which throw NotCompiledError naming the CMake option SOFTINV_CUDA.
if(SOFTINV_HAVE_CUDA)
  file(GLOB SOFTINV_GPU_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cu ${CMAKE_CURRENT_SOURCE_DIR}/*_cuda.cpp)
  add_library(softinv_gpu ${SOFTINV_GPU_SOURCES})
  target_link_libraries(softinv_gpu
    PUBLIC softinv::core
    PRIVATE CUDA::cudart CUDA::cusparse CUDA::cublas CUDA::cusolver softinv::suitesparse softinv::warnings)
  # CMake 3.25 knows no C++20 flag for nvcc: the kernels (gpu/*.cu) are C++17, the host files C++20.
  set_target_properties(softinv_gpu PROPERTIES CUDA_SEPARABLE_COMPILATION OFF CUDA_RUNTIME_LIBRARY Shared
    CUDA_STANDARD 17 CUDA_STANDARD_REQUIRED ON)
  target_compile_definitions(softinv_gpu PUBLIC SOFTINV_HAVE_CUDA=1)
  if(SOFTINV_HAVE_CUDSS)
    target_include_directories(softinv_gpu SYSTEM PRIVATE ${CUDSS_INCLUDE_DIR})
    target_link_libraries(softinv_gpu PRIVATE ${CUDSS_LIBRARY})
    target_compile_definitions(softinv_gpu PRIVATE SOFTINV_HAVE_CUDSS=1)
  endif()
else()
  add_library(softinv_gpu ${CMAKE_CURRENT_SOURCE_DIR}/stub.cpp)
  target_link_libraries(softinv_gpu PUBLIC softinv::core PRIVATE softinv::warnings)
endif()
add_library(softinv::gpu ALIAS softinv_gpu)
