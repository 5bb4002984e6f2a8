# Benchmarks: each bench/*.cpp is one executable printing tables (never pass/fail).
file(GLOB HOOKE_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src ${HOOKE_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(bench_${name} ${src})
  target_link_libraries(bench_${name} PRIVATE hooke_core)
  target_compile_options(bench_${name} PRIVATE ${HOOKE_WARNINGS})
endforeach()
