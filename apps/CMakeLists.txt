# The `softinv` command-line program: parses, calls the libraries, prints.
file(GLOB SOFTINV_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(softinv ${SOFTINV_APP_SOURCES})
target_include_directories(softinv PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(softinv PRIVATE softinv::core softinv::cpu softinv::solvers softinv::robots
  CLI11::CLI11 softinv::warnings)
