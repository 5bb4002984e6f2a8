# Test suites, registered with ctest. The folders mirror the code under test: tests/<area>/ for
# core/<area>/ (diagnostics, forces, integrators, json, model, protocol, rigid, scenes, sim, study),
# tests/server for server/, tests/cli for cli/, tests/golden for the lessons' golden files,
# tests/web and tests/package for the browser app and the Debian package. Test files are named
# <file>_test.cpp; helpers shared between them live in tests/support (namespace hooke::test).
#
# A suite is one doctest executable and one ctest test of the same name, with labels:
#   test_unit        fast      scene errors, edits, no allocation in a step
#   test_analytic    fast      the spring-mass against its closed form
#   test_physics     fast      cube, tops, floor, advisor, equilibrium starts against PHYSICS.md
#   test_cli         fast      the hooke command line
#   test_controller  fast      the protocol Controller in process
#   test_golden      golden    every lesson's expected.json, determinism, force paths, legacy scenes
#   test_accuracy    accuracy  ODE solvers, integrators, Jacobians, rigid reference, stability
#   test_extremes    accuracy  the advisor's advice and warnings at the extremes (test_extremes_grid:
#                              its full grid, accuracy;slow)
#   test_auto        accuracy;slow  the accuracy dial (integrator "auto") on every lesson
#   test_server      server    hooke-server over loopback (HTTP and WebSocket)
#   test_attacks     server;attack  the threat model's attacks over loopback
#   test_resume      server    reconnect, resumed sessions, classes persisted across kill -9
# Each folder's CMakeLists.txt adds its files to the suite they belong to (hooke_test_sources).
# `ctest -L fast` runs the quick ones; tests/web adds `web` (web_browser also `slow`) and
# tests/package `docs` and `package`.
find_path(DOCTEST_INCLUDE_DIR doctest/doctest.h REQUIRED)

# The suites' own code is compiled at -O1 in optimised builds: it checks results, the time goes in
# the core (its own flags), and -O1 compiles the doctest and JSON templates about a third faster
# than -O3. IEEE results do not depend on the level (-ffp-contract=off, no fast-math).
if(CMAKE_BUILD_TYPE MATCHES "^Rel")
  set(HOOKE_TEST_FLAGS_DEFAULT "-O1")
else()
  set(HOOKE_TEST_FLAGS_DEFAULT "")
endif()
set(HOOKE_TEST_FLAGS "${HOOKE_TEST_FLAGS_DEFAULT}" CACHE STRING "extra compile options for the test suites' own code")
separate_arguments(HOOKE_TEST_FLAGS_LIST UNIX_COMMAND "${HOOKE_TEST_FLAGS}")

# doctest's implementation and main, compiled once for every suite.
add_library(hooke_doctest_main OBJECT doctest_main.cpp)
target_include_directories(hooke_doctest_main PRIVATE ${DOCTEST_INCLUDE_DIR})
target_compile_options(hooke_doctest_main PRIVATE ${HOOKE_TEST_FLAGS_LIST})

# hooke_add_suite(NAME LABELS l1;l2 [TIMEOUT s] LIBS lib...): the executable (doctest's main only;
# the folders add the tests) and its ctest test.
function(hooke_add_suite name)
  cmake_parse_arguments(S "" "TIMEOUT" "LABELS;LIBS" ${ARGN})
  add_executable(${name} $<TARGET_OBJECTS:hooke_doctest_main>)
  target_include_directories(${name} PRIVATE ${DOCTEST_INCLUDE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}
                                             ${PROJECT_SOURCE_DIR}/core)
  target_link_libraries(${name} PRIVATE ${S_LIBS})
  target_compile_options(${name} PRIVATE ${HOOKE_WARNINGS} ${HOOKE_TEST_FLAGS_LIST})
  add_test(NAME ${name} COMMAND ${name} --force-colors=false)
  set_tests_properties(${name} PROPERTIES LABELS "${S_LABELS}" ENVIRONMENT
    "HOOKE_SOURCE_DIR=${PROJECT_SOURCE_DIR};HOOKE_CLI=$<TARGET_FILE:hooke>")
  # `ctest -j` runs suites side by side; the server suites' clients wait on real sockets and
  # time their answers, so each runs alone.
  if("server" IN_LIST S_LABELS)
    set_tests_properties(${name} PROPERTIES RUN_SERIAL ON)
  endif()
  if(S_TIMEOUT)
    set_tests_properties(${name} PROPERTIES TIMEOUT ${S_TIMEOUT})
  endif()
endfunction()

# hooke_test_sources(SUITE file...): files of the calling folder become part of SUITE (nothing
# when the suite is not built, e.g. the server suites under HOOKE_CORE_ONLY).
function(hooke_test_sources suite)
  if(NOT TARGET ${suite})
    return()
  endif()
  foreach(f ${ARGN})
    target_sources(${suite} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/${f})
  endforeach()
endfunction()

hooke_add_suite(test_unit LABELS fast LIBS hooke_core)
hooke_add_suite(test_analytic LABELS fast LIBS hooke_core)
hooke_add_suite(test_physics LABELS fast LIBS hooke_core)
hooke_add_suite(test_cli LABELS fast LIBS hooke_core)
add_dependencies(test_cli hooke)
hooke_add_suite(test_controller LABELS fast LIBS hooke_core)
hooke_add_suite(test_golden LABELS golden LIBS hooke_core)
if(NOT HOOKE_CORE_ONLY)
  hooke_add_suite(test_accuracy LABELS accuracy TIMEOUT 600 LIBS hooke_core)
  # The advisor at the extremes (tests/diagnostics/extremes_test.cpp); its full grid (a skipped
  # test case, minutes) is the ctest test test_extremes_grid, not run under the sanitizers.
  hooke_add_suite(test_extremes LABELS accuracy TIMEOUT 300 LIBS hooke_core)
  if(NOT HOOKE_SANITIZE)
    add_test(NAME test_extremes_grid COMMAND test_extremes --force-colors=false --no-skip --test-case=*full_grid*)
    set_tests_properties(test_extremes_grid PROPERTIES LABELS "accuracy;slow" TIMEOUT 900
                         ENVIRONMENT "HOOKE_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  endif()
  # The accuracy dial on every lesson against the study's grid: minutes on a shared machine.
  hooke_add_suite(test_auto LABELS "accuracy;slow" TIMEOUT 900 LIBS hooke_core)
endif()
if(TARGET hooke_server_lib)
  # Both start the hooke-server binary on free loopback ports.
  hooke_add_suite(test_server LABELS server TIMEOUT 600 LIBS hooke_server_lib)
  add_dependencies(test_server hooke-server hooke)
  hooke_add_suite(test_attacks LABELS "server;attack" TIMEOUT 600 LIBS hooke_server_lib)
  add_dependencies(test_attacks hooke-server)
  # Class rosters, explore mode and verified hand-ins (tests/server/classroom_test.cpp).
  hooke_add_suite(test_classroom LABELS server TIMEOUT 600 LIBS hooke_server_lib)
  add_dependencies(test_classroom hooke-server)
  hooke_add_suite(test_resume LABELS server TIMEOUT 300 LIBS hooke_server_lib)
  add_dependencies(test_resume hooke-server)
  foreach(suite test_server test_attacks test_classroom test_resume)
    target_compile_definitions(${suite} PRIVATE HOOKE_SERVER_BIN="$<TARGET_FILE:hooke-server>"
                                                HOOKE_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/server/tmp")
  endforeach()
endif()

foreach(area cli diagnostics forces golden integrators protocol rigid scenes server sim study)
  add_subdirectory(${area})
endforeach()

# Suites of the browser app and the Debian package.
foreach(sub web package)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt AND NOT HOOKE_CORE_ONLY)
    add_subdirectory(${sub})
  endif()
endforeach()
