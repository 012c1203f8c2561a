# Google Benchmark suites (JSON output with --benchmark_format=json). Built only with -DSOFTINV_BUILD_BENCH=ON.
find_package(benchmark REQUIRED)
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${bench_sources})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE softinv::core softinv::cpu softinv::solvers softinv::robots
    benchmark::benchmark softinv::warnings)
  target_compile_definitions(${name} PRIVATE SOFTINV_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
endforeach()
