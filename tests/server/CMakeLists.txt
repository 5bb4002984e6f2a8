# Server suites: the protocol Controller in process, and the hooke-server binary over loopback.
add_executable(test_controller ${PROJECT_SOURCE_DIR}/tests/doctest_main.cpp
               ${CMAKE_CURRENT_SOURCE_DIR}/controller_test.cpp)
target_include_directories(test_controller PRIVATE ${DOCTEST_INCLUDE_DIR} ${PROJECT_SOURCE_DIR}/core/protocol)
target_link_libraries(test_controller PRIVATE hooke_core)
target_compile_options(test_controller PRIVATE ${HOOKE_WARNINGS})
add_test(NAME test_controller COMMAND test_controller --force-colors=false)

# Integration suite: starts hooke-server on free loopback ports and talks to it.
set(HOOKE_SERVER_TEST_TMP ${CMAKE_CURRENT_BINARY_DIR}/tmp)
add_executable(test_server ${PROJECT_SOURCE_DIR}/tests/doctest_main.cpp
               ${CMAKE_CURRENT_SOURCE_DIR}/http_test.cpp ${CMAKE_CURRENT_SOURCE_DIR}/ws_test.cpp)
target_include_directories(test_server PRIVATE ${DOCTEST_INCLUDE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(test_server PRIVATE hooke_server_lib)
target_compile_definitions(test_server PRIVATE HOOKE_SERVER_BIN="$<TARGET_FILE:hooke-server>"
                                               HOOKE_TEST_TMP="${HOOKE_SERVER_TEST_TMP}")
target_compile_options(test_server PRIVATE ${HOOKE_WARNINGS})
add_dependencies(test_server hooke-server hooke)
add_test(NAME test_server COMMAND test_server --force-colors=false)
set_tests_properties(test_server PROPERTIES TIMEOUT 600 ENVIRONMENT
  "HOOKE_SOURCE_DIR=${PROJECT_SOURCE_DIR};HOOKE_CLI=$<TARGET_FILE:hooke>")

# Attacks (docs/server.md "Security"): real sockets on 127.0.0.1, bounded loops, exact answers.
add_executable(test_attacks ${PROJECT_SOURCE_DIR}/tests/doctest_main.cpp ${CMAKE_CURRENT_SOURCE_DIR}/attack_test.cpp)
target_include_directories(test_attacks PRIVATE ${DOCTEST_INCLUDE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(test_attacks PRIVATE hooke_server_lib)
target_compile_definitions(test_attacks PRIVATE HOOKE_SERVER_BIN="$<TARGET_FILE:hooke-server>"
                                                HOOKE_TEST_TMP="${HOOKE_SERVER_TEST_TMP}")
target_compile_options(test_attacks PRIVATE ${HOOKE_WARNINGS})
add_dependencies(test_attacks hooke-server)
add_test(NAME test_attacks COMMAND test_attacks --force-colors=false)
set_tests_properties(test_attacks PROPERTIES TIMEOUT 600 LABELS "server;attack")
