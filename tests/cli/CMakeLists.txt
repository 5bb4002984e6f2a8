hooke_test_sources(test_cli cli_test.cpp)
