hooke_test_sources(test_server http_test.cpp ws_test.cpp options_test.cpp)
hooke_test_sources(test_attacks attack_test.cpp)
hooke_test_sources(test_classroom classroom_test.cpp roster_test.cpp)
hooke_test_sources(test_resume resume_test.cpp)
