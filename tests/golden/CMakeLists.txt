hooke_test_sources(test_golden golden_test.cpp legacy_test.cpp force_paths_test.cpp fused_updates_test.cpp)
