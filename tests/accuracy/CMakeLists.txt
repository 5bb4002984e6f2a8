# Accuracy suite (issue 3): ODE solvers, rigid reference, new integrators, Jacobians, stability at
# the extremes, the study and compare commands.
file(GLOB HOOKE_ACCURACY_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(test_accuracy ${PROJECT_SOURCE_DIR}/tests/doctest_main.cpp ${HOOKE_ACCURACY_TESTS})
target_include_directories(test_accuracy PRIVATE ${DOCTEST_INCLUDE_DIR} ${PROJECT_SOURCE_DIR}/core
                                                 ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(test_accuracy PRIVATE hooke_core)
target_compile_options(test_accuracy PRIVATE -Wall -Wextra -Wpedantic)
add_test(NAME test_accuracy COMMAND test_accuracy --force-colors=false)
set(HOOKE_ACCURACY_ENV "HOOKE_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
if(TARGET hooke)
  list(APPEND HOOKE_ACCURACY_ENV "HOOKE_CLI=$<TARGET_FILE:hooke>")
endif()
set_tests_properties(test_accuracy PROPERTIES ENVIRONMENT "${HOOKE_ACCURACY_ENV}" TIMEOUT 600)
