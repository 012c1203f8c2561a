# softinv::cpu — OpenMP + sparse Cholesky compliance backends (cpu-ref, cpu) and the backend factory.
file(GLOB SOFTINV_CPU_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(softinv_cpu ${SOFTINV_CPU_SOURCES})
add_library(softinv::cpu ALIAS softinv_cpu)
target_link_libraries(softinv_cpu
  PUBLIC softinv::core softinv::gpu
  PRIVATE softinv::suitesparse softinv::warnings)
# The backends parallelise over blocks of rows themselves; Eigen's own OpenMP GEMM inside those blocks
# (one-thread teams leave nesting free) would fork a team per small product and stall on shared cores.
target_compile_definitions(softinv_cpu PRIVATE EIGEN_DONT_PARALLELIZE)
