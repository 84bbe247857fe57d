# Multi-rank tests. Each executable is launched by mpiexec at 1, 2, 3 and 4 ranks (3 and 4
# oversubscribe the 2-core machine; segdem_mpi_test labels them) and is self-contained at every
# rank count: the determinism tests compute their own 1-rank reference on rank 0.

# Rank-count independence (design.md 2.3) and the loss error, one ctest case per scene.
add_executable(test_mpi_determinism test_determinism.cpp)
target_link_libraries(test_mpi_determinism PRIVATE segdem_mpi_gtest_main)
target_include_directories(test_mpi_determinism PRIVATE ${PROJECT_SOURCE_DIR}/tests/common)

set(SEGDEM_DETERMINISM_CASES
    "settled_bed:Determinism.SettledBed"
    "feed_through_cone:Determinism.FeedThroughCone"
    "feed_onto_bed:Determinism.FeedOntoBed"
    "cell_boundaries:Determinism.CellBoundariesAndCorners"
    "all_in_one_cell:Determinism.AllInOneCell"
    "loss_error:LossError.FastParticleCrossesCells"
    "rebalance_metis:Rebalance.MetisFill"
    "rebalance_sfc:Rebalance.SfcOntoBed"
    "rebalance_new_neighbours:Rebalance.NewNeighbourRanks"
    "rebalance_all_in_one_cell:Rebalance.AllInOneCell")
foreach(np 1 2 3 4)
  foreach(case IN LISTS SEGDEM_DETERMINISM_CASES)
    string(REPLACE ":" ";" parts "${case}")
    list(GET parts 0 short)
    list(GET parts 1 filter)
    segdem_mpi_test(mpi_determinism_${short}_np${np} ${np} test_mpi_determinism
                    --gtest_filter=${filter})
    # A hang (a rank left behind in a collective) should fail well before the default 600 s.
    set_tests_properties(mpi_determinism_${short}_np${np} PROPERTIES TIMEOUT 300)
  endforeach()
endforeach()

# The halo plan against a brute-force ghost set, on random clouds and random cell -> rank maps.
add_executable(test_mpi_halo_plan test_halo_plan.cpp)
target_link_libraries(test_mpi_halo_plan PRIVATE segdem_mpi_gtest_main)
target_include_directories(test_mpi_halo_plan PRIVATE ${PROJECT_SOURCE_DIR}/tests/common)
foreach(np 1 2 3 4)
  segdem_mpi_test(mpi_halo_plan_np${np} ${np} test_mpi_halo_plan)
  set_tests_properties(mpi_halo_plan_np${np} PROPERTIES TIMEOUT 300)
endforeach()

# Results independent of the skin (rebuild schedule, feed events joining the lists) and of the
# pair pass (scalar or SIMD), bitwise, at 1, 2 and 3 ranks (3 oversubscribed: correctness only).
add_executable(test_mpi_rebuild_independence test_rebuild_independence.cpp)
target_link_libraries(test_mpi_rebuild_independence PRIVATE segdem_mpi_gtest_main)
target_include_directories(test_mpi_rebuild_independence PRIVATE ${PROJECT_SOURCE_DIR}/tests/common)
foreach(np 1 2 3)
  segdem_mpi_test(mpi_rebuild_independence_np${np} ${np} test_mpi_rebuild_independence)
  set_tests_properties(mpi_rebuild_independence_np${np} PROPERTIES TIMEOUT 600)
endforeach()

# The particle-field registry: every registered field through migration, the halo build, a
# checkpoint, snapshots and segdem-merge, bit for bit; and the registry covers Particles.
add_executable(test_mpi_field_registry test_field_registry.cpp)
target_link_libraries(test_mpi_field_registry PRIVATE segdem_mpi_gtest_main segdem_merge_lib)
foreach(np 1 2 3)
  segdem_mpi_test(mpi_field_registry_np${np} ${np} test_mpi_field_registry)
  set_tests_properties(mpi_field_registry_np${np} PROPERTIES TIMEOUT 300)
endforeach()

# Comm's collective helpers (first_failure, all_to_all_v) at 1-4 ranks.
add_executable(test_mpi_comm test_comm.cpp)
target_link_libraries(test_mpi_comm PRIVATE segdem_mpi_gtest_main)
foreach(np 1 2 3 4)
  segdem_mpi_test(mpi_comm_np${np} ${np} test_mpi_comm)
  set_tests_properties(mpi_comm_np${np} PROPERTIES TIMEOUT 120)
endforeach()
