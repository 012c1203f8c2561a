# softinv::cpu — OpenMP + sparse Cholesky compliance backends (cpu-ref, cpu) and the backend factory.
file(GLOB SOFTINV_CPU_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(softinv_cpu ${SOFTINV_CPU_SOURCES})
add_library(softinv::cpu ALIAS softinv_cpu)
target_link_libraries(softinv_cpu
  PUBLIC softinv::core softinv::gpu
  PRIVATE softinv::suitesparse softinv::warnings)
