# Server suites: the protocol Controller in process, and the hooke-server binary over loopback.
add_executable(test_controller ${PROJECT_SOURCE_DIR}/tests/doctest_main.cpp
               ${CMAKE_CURRENT_SOURCE_DIR}/controller_test.cpp)
target_include_directories(test_controller PRIVATE ${DOCTEST_INCLUDE_DIR} ${PROJECT_SOURCE_DIR}/core/protocol)
target_link_libraries(test_controller PRIVATE hooke_core)
target_compile_options(test_controller PRIVATE ${HOOKE_WARNINGS})
add_test(NAME test_controller COMMAND test_controller --force-colors=false)
