# softinv::core — mesh, FEM, constraints, contacts, the simulation loop, the backend interface.
file(GLOB SOFTINV_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(softinv_core ${SOFTINV_CORE_SOURCES})
add_library(softinv::core ALIAS softinv_core)
target_include_directories(softinv_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(softinv_core
  PUBLIC softinv::solvers Eigen3::Eigen OpenMP::OpenMP_CXX nlohmann_json::nlohmann_json
  PRIVATE softinv::gmsh softinv::warnings)
