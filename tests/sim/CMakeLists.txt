hooke_test_sources(test_unit edits_test.cpp allocation_test.cpp)
hooke_test_sources(test_physics cube_test.cpp top_test.cpp)
hooke_test_sources(test_unit spring_ids_test.cpp)
