# Unit and analytic physics tests (single process).
segdem_sim_test(test_smoke_impact test_smoke_impact.cpp)
segdem_sim_test(test_impact test_impact.cpp)
segdem_sim_test(test_restitution test_restitution.cpp)
segdem_sim_test(test_rolling test_rolling.cpp)
segdem_sim_test(test_sliding test_sliding.cpp)
segdem_sim_test(test_cone_rest test_cone_rest.cpp)
segdem_sim_test(test_walls_geometry test_walls_geometry.cpp)
segdem_sim_test(test_contact_law test_contact_law.cpp)
segdem_sim_test(test_state_check test_state_check.cpp)
segdem_sim_test(test_law_lanes test_law_lanes.cpp)
segdem_sim_test(test_initial_forces test_initial_forces.cpp)
# Partitioning library (no MPI).
segdem_unit_test(test_partition test_partition.cpp)
