hooke_test_sources(test_analytic spring_test.cpp)
hooke_test_sources(test_accuracy conservation_test.cpp integrators_test.cpp ode_test.cpp rattle_test.cpp rattle_contact_test.cpp xpbd_test.cpp)
hooke_test_sources(test_golden xpbd_sweep_test.cpp)
