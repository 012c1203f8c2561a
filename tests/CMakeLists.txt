# GoogleTest suites, one executable per library folder, mirroring the tree.
find_package(GTest REQUIRED)
include(GoogleTest)
# Tests that read ../shared/meshes find it through this path; they skip with a message where it is absent.
set(SOFTINV_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "Reference data (meshes) for tests; optional")

function(softinv_add_test_suite folder)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp)
  if(NOT sources)
    return()
  endif()
  set(target test_${folder})
  add_executable(${target} ${sources})
  target_link_libraries(${target} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main softinv::warnings)
  target_compile_definitions(${target} PRIVATE
    SOFTINV_SHARED_DIR="${SOFTINV_SHARED_DIR}" SOFTINV_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${folder})
endfunction()

softinv_add_test_suite(core softinv::core softinv::cpu)
softinv_add_test_suite(cpu softinv::cpu softinv::suitesparse)  # suitesparse: the multifrontal factor's test drives CHOLMOD directly
softinv_add_test_suite(gpu softinv::cpu softinv::gpu)
softinv_add_test_suite(solvers softinv::solvers)
softinv_add_test_suite(robots softinv::robots)
