hooke_test_sources(test_unit scene_errors_test.cpp)
hooke_test_sources(test_physics equilibrium_test.cpp)
hooke_test_sources(test_unit roles_test.cpp)
hooke_test_sources(test_unit lesson_test.cpp)
