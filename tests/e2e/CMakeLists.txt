# End-to-end runs of real decks through the command line.
add_test(NAME e2e_demo_fill_np1
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_demo_e2e.sh $<TARGET_FILE:segdem>
                 ${PROJECT_SOURCE_DIR}/decks/hopper-demo.toml ${CMAKE_CURRENT_BINARY_DIR}/demo)
set_tests_properties(e2e_demo_fill_np1 PROPERTIES LABELS "e2e" TIMEOUT 900
                     ENVIRONMENT "${SEGDEM_MPI_TEST_ENV};MPIEXEC=${MPIEXEC_EXECUTABLE}")

# A law part switched off equals the full law with its coefficient at zero, bit for bit.
add_test(NAME effects_off_bitwise
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/effects_off_bitwise.py
                 $<TARGET_FILE:segdem> ${PROJECT_SOURCE_DIR}/tests/analyze/analyze_box.toml
                 ${CMAKE_CURRENT_BINARY_DIR}/effects_off)
set_tests_properties(effects_off_bitwise PROPERTIES LABELS "e2e" TIMEOUT 300
                     ENVIRONMENT "${SEGDEM_MPI_TEST_ENV}")

# The feed column: segdem check's solid-fraction table and warning; the paper's 2 d_L inlet at
# its rate places every event with the default rule (docs/physics.md 6).
add_test(NAME cli_feed_column_check
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/feed_column.sh check $<TARGET_FILE:segdem>
                 ${CMAKE_CURRENT_SOURCE_DIR}/feed_2dl.toml)
set_tests_properties(cli_feed_column_check PROPERTIES LABELS "cli" TIMEOUT 60)
add_test(NAME e2e_feed_2dl_every_event
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/feed_column.sh run $<TARGET_FILE:segdem>
                 ${CMAKE_CURRENT_SOURCE_DIR}/feed_2dl.toml ${CMAKE_CURRENT_BINARY_DIR}/feed_2dl)
set_tests_properties(e2e_feed_2dl_every_event PROPERTIES LABELS "e2e" TIMEOUT 900 PROCESSORS 2
                     ENVIRONMENT "${SEGDEM_MPI_TEST_ENV};MPIEXEC=${MPIEXEC_EXECUTABLE}")
