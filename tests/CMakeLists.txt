# doctest suites, one executable per folder, registered with ctest.
find_path(DOCTEST_INCLUDE_DIR doctest/doctest.h REQUIRED)

# hooke_add_suite(NAME DIR): every .cpp in DIR becomes one test executable run by ctest.
function(hooke_add_suite name dir)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
  if(NOT srcs)
    return()
  endif()
  add_executable(${name} ${CMAKE_CURRENT_SOURCE_DIR}/doctest_main.cpp ${srcs})
  target_include_directories(${name} PRIVATE ${DOCTEST_INCLUDE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE hooke_core ${ARGN})
  target_compile_options(${name} PRIVATE ${HOOKE_WARNINGS})
  add_test(NAME ${name} COMMAND ${name} --force-colors=false)
  set_tests_properties(${name} PROPERTIES ENVIRONMENT
    "HOOKE_SOURCE_DIR=${PROJECT_SOURCE_DIR};HOOKE_CLI=$<TARGET_FILE:hooke>")
endfunction()

hooke_add_suite(test_unit unit)
hooke_add_suite(test_analytic analytic)
hooke_add_suite(test_physics physics)
hooke_add_suite(test_golden golden)
# force_paths_test.cpp calls the force function itself (core/forces)
target_include_directories(test_golden PRIVATE ${PROJECT_SOURCE_DIR}/core)
hooke_add_suite(test_cli cli)
add_dependencies(test_cli hooke)

# Suites owned by other parts of the product register themselves here.
foreach(sub server web accuracy package)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt AND NOT HOOKE_CORE_ONLY)
    add_subdirectory(${sub})
  endif()
endforeach()
