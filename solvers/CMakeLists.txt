# softinv::solvers — QP, Gauss-Seidel, QPCC pivoting and its variants. Dense constraint-space data only:
# no mesh, no FEM, no backend, no CUDA.
file(GLOB SOFTINV_SOLVERS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(softinv_solvers ${SOFTINV_SOLVERS_SOURCES})
add_library(softinv::solvers ALIAS softinv_solvers)
target_include_directories(softinv_solvers PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(softinv_solvers
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE softinv::warnings)
