# Benchmarks: each bench/*.cpp is one executable printing tables (never pass/fail).
# (load_*.cpp drive the server and are built by server/CMakeLists.txt)
file(GLOB HOOKE_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER HOOKE_BENCH_SOURCES EXCLUDE REGEX "/load_[^/]*\\.cpp$")
foreach(src ${HOOKE_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(bench_${name} ${src})
  target_link_libraries(bench_${name} PRIVATE hooke_core)
  target_include_directories(bench_${name} PRIVATE ${PROJECT_SOURCE_DIR}/core ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(bench_${name} PRIVATE ${HOOKE_WARNINGS})
endforeach()

# The plain C++ peer measured beside hooke (a student's code: -O2, nothing tuned).
target_sources(bench_kernels PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/peers/plain_top.cpp)
target_include_directories(bench_kernels PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/peers/plain_top.cpp PROPERTIES COMPILE_OPTIONS -O2)
