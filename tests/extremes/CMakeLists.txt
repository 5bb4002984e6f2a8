# Stability advice at the extremes: the grid of tops, cubes, ropes and irregular bodies over
# k = 1e3..1e9 N/m, M = 1e-3..1e3 kg, spin 0..1000 rad/s, every integrator, 3000 steps at half and
# twice the advised step. The full grid takes minutes (label `slow`); a fast subset runs always.
add_executable(test_extremes ${PROJECT_SOURCE_DIR}/tests/doctest_main.cpp
                             ${CMAKE_CURRENT_SOURCE_DIR}/test_extremes.cpp)
target_include_directories(test_extremes PRIVATE ${DOCTEST_INCLUDE_DIR} ${PROJECT_SOURCE_DIR}/core)
target_link_libraries(test_extremes PRIVATE hooke_core)
target_compile_options(test_extremes PRIVATE ${HOOKE_WARNINGS})
add_test(NAME test_extremes COMMAND test_extremes --force-colors=false --test-case-exclude=*full_grid*)
set_tests_properties(test_extremes PROPERTIES TIMEOUT 300 ENVIRONMENT "HOOKE_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
# The full grid is skipped under the sanitizers (CI runs it once, in the Release build).
if(NOT HOOKE_SANITIZE)
  add_test(NAME test_extremes_grid COMMAND test_extremes --force-colors=false --test-case=*full_grid*)
  set_tests_properties(test_extremes_grid PROPERTIES LABELS slow TIMEOUT 900)
endif()
