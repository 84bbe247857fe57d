# Unit and analytic physics tests (single process).
segdem_sim_test(test_smoke_impact test_smoke_impact.cpp)
