# Hard cases that must stay numerically stable (issue #11): ctest label "stability".
add_executable(test_stability test_impact_stability.cpp test_rest_stability.cpp
                              test_ladder_stability.cpp test_fp_traps.cpp
                              test_contact_stability.cpp test_geometry_stability.cpp)
target_link_libraries(test_stability PRIVATE segdem_mpi_gtest_main)
target_include_directories(test_stability PRIVATE ${PROJECT_SOURCE_DIR}/tests/common)
# The hard cases run with floating-point traps (an invalid operation, a division by zero or an
# overflow stops the test with SIGFPE where it happens), in the Release build and in the
# sanitizer build (-O1 -g, the debug build).
# SEGDEM_TRAP_FP=1 comes first: CMake 3.25's gtest_discover_tests passes only the first element
# of a list-valued property through (the others become stray arguments); the run-as-root and
# oversubscription variables are exported by tools/test for the whole suite anyway.
set(SEGDEM_STABILITY_ENV "SEGDEM_TRAP_FP=1;${SEGDEM_MPI_TEST_ENV}")
gtest_discover_tests(test_stability PROPERTIES LABELS "stability" TIMEOUT 600
                     ENVIRONMENT "${SEGDEM_STABILITY_ENV}" DISCOVERY_TIMEOUT 60)

# H10: a run at ~5 Rayleigh times per step blows up and is stopped (exit 3, step and particle
# named, no final state).
add_test(NAME stability_blowup_watchdog
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/blowup_watchdog.sh $<TARGET_FILE:segdem>
                 ${PROJECT_SOURCE_DIR}/tests/analyze/analyze_box.toml
                 ${CMAKE_CURRENT_BINARY_DIR}/blowup)
set_tests_properties(stability_blowup_watchdog PROPERTIES LABELS "stability" TIMEOUT 300
                     ENVIRONMENT "${SEGDEM_MPI_TEST_ENV}")
