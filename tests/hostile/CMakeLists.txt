# Hostile-input probes through the real command line (issue 9): one ctest case per probe.
set(SEGDEM_PROBES
    check_dev_zero
    check_huge_deck
    check_step_overflow
    run_step_overflow
    check_feed_attempts
    check_coincident_particles
    nan_stops_the_run
    stop_file_is_consumed
    resume_complete
    resume_over_run
    resume_unreadable_newest
    no_checkpoint_yet
    cli_errors_prefixed
    check_and_run_report
    deck_change_merges
    merge_never_overwrites_input
    sigterm_during_feed)
foreach(probe ${SEGDEM_PROBES})
  add_test(NAME hostile_${probe}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/probes.sh ${probe} $<TARGET_FILE:segdem>
                   $<TARGET_FILE:segdem-merge> ${CMAKE_CURRENT_SOURCE_DIR}/two_spheres.toml
                   ${CMAKE_CURRENT_BINARY_DIR}/${probe})
  set_tests_properties(hostile_${probe} PROPERTIES LABELS "hostile;cli" TIMEOUT 300 PROCESSORS 2
                       ENVIRONMENT "${SEGDEM_MPI_TEST_ENV};MPIEXEC=${MPIEXEC_EXECUTABLE}")
endforeach()

# The MPI-free core (ARCHITECTURE.md, "Rooms") includes neither MPI, HDF5, toml++ nor the
# parallel/ and io/ rooms.
add_test(NAME core_includes_no_mpi_hdf5_toml
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/check_core_includes.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(core_includes_no_mpi_hdf5_toml PROPERTIES LABELS "unit;hygiene" TIMEOUT 60)

# Random mutations of the shipped decks and of TOML syntax (fixed seed and count, about 1.5 min):
# exit 0 or 2 only, a message with every refusal, no output folder after a refused run, no
# signal, no hang; accepted mutants must also start a run without crashing.
add_test(NAME hostile_deck_fuzz
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/deck_fuzz.py $<TARGET_FILE:segdem>
                 ${PROJECT_SOURCE_DIR}/decks ${CMAKE_CURRENT_BINARY_DIR}/deck_fuzz)
set_tests_properties(hostile_deck_fuzz PROPERTIES LABELS "hostile;cli" TIMEOUT 600 PROCESSORS 2
                     ENVIRONMENT "${SEGDEM_MPI_TEST_ENV}")
