# Tests of the helper scripts in tools/ (no MPI, no engine needed).
# Debian's interpreter, which has python3-numpy, python3-h5py and python3-matplotlib; the first
# python3 on PATH may be another one without them.
set(SEGDEM_PYTHON /usr/bin/python3 CACHE FILEPATH "Python with numpy, h5py and matplotlib")

add_test(NAME tools_plot_final_state
         COMMAND ${SEGDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_plot_final_state.py
                 ${PROJECT_SOURCE_DIR}/tools/plot_final_state.py
                 ${CMAKE_CURRENT_BINARY_DIR}/plot_final_state)
set_tests_properties(tools_plot_final_state PROPERTIES LABELS "tools" TIMEOUT 300
                     ENVIRONMENT "MPLBACKEND=Agg")

add_test(NAME tools_paper_size_tables
         COMMAND ${SEGDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_paper_size_tables.py
                 ${PROJECT_SOURCE_DIR}/tools/paper_size_tables.py
                 ${CMAKE_CURRENT_BINARY_DIR}/paper_size_tables)
set_tests_properties(tools_paper_size_tables PROPERTIES LABELS "tools" TIMEOUT 60)

find_program(SEGDEM_BASH bash REQUIRED)
add_test(NAME tools_paper_study_cli
         COMMAND ${SEGDEM_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/test_paper_study_cli.sh
                 ${PROJECT_SOURCE_DIR}/tools/paper_study ${CMAKE_CURRENT_BINARY_DIR}/paper_study_cli)
set_tests_properties(tools_paper_study_cli PROPERTIES LABELS "tools" TIMEOUT 60)
add_test(NAME tools_setup_idempotent
         COMMAND ${SEGDEM_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/test_setup_idempotent.sh
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/setup_idempotent)
set_tests_properties(tools_setup_idempotent PROPERTIES LABELS "tools" TIMEOUT 300)

# segdem-bench --json on a small filling deck, and its refusal of bad step counts.
add_test(NAME tools_bench_smoke
         COMMAND ${SEGDEM_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/test_bench_smoke.sh
                 $<TARGET_FILE:segdem-bench> ${PROJECT_SOURCE_DIR}/tests/restart/restart.toml
                 ${CMAKE_CURRENT_BINARY_DIR}/bench_smoke)
set_tests_properties(tools_bench_smoke PROPERTIES LABELS "tools;mpi" TIMEOUT 300 PROCESSORS 2
                     ENVIRONMENT "${SEGDEM_MPI_TEST_ENV};MPIEXEC=${MPIEXEC_EXECUTABLE}")

# segdem-make-checkpoint writes a checkpoint that resumes on 2 and 3 ranks to the same state.
add_test(NAME tools_make_checkpoint
         COMMAND ${SEGDEM_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/test_make_checkpoint.sh
                 $<TARGET_FILE:segdem-make-checkpoint> $<TARGET_FILE:segdem>
                 ${PROJECT_SOURCE_DIR}/tools/make_checkpoint/box-lattice.toml
                 ${CMAKE_CURRENT_BINARY_DIR}/make_checkpoint)
set_tests_properties(tools_make_checkpoint PROPERTIES LABELS "tools;mpi;restart" TIMEOUT 300
                     PROCESSORS 2
                     ENVIRONMENT "${SEGDEM_MPI_TEST_ENV};MPIEXEC=${MPIEXEC_EXECUTABLE}")

# segdem-partition on a small state made by segdem run, every figure of the static slabs
# recounted from the state file, and its refusal of bad input.
add_test(NAME tools_partition
         COMMAND ${SEGDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_partition_tool.py
                 $<TARGET_FILE:segdem> $<TARGET_FILE:segdem-partition>
                 ${CMAKE_CURRENT_SOURCE_DIR}/partition_state.toml
                 ${CMAKE_CURRENT_BINARY_DIR}/partition_tool)
set_tests_properties(tools_partition PROPERTIES LABELS "tools" TIMEOUT 300
                     ENVIRONMENT "${SEGDEM_MPI_TEST_ENV}")

# Every sweep row documented in jobs/ is a case `segdem check` accepts.
add_test(NAME tools_sweep_examples
         COMMAND ${SEGDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_sweep_examples.py
                 $<TARGET_FILE:segdem> ${PROJECT_SOURCE_DIR})
set_tests_properties(tools_sweep_examples PROPERTIES LABELS "tools" TIMEOUT 120
                     ENVIRONMENT "${SEGDEM_MPI_TEST_ENV}")

# tools/accuracy-cost end to end on a tiny fill: per-contact errors converge with dt, every skin
# gives bitwise the same state, bed figures recomputed, bad input refused.
add_test(NAME tools_accuracy_cost
         COMMAND ${SEGDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_accuracy_cost.py
                 ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/accuracy_cost)
set_tests_properties(tools_accuracy_cost PROPERTIES LABELS "tools;mpi" TIMEOUT 900 PROCESSORS 2
                     ENVIRONMENT "${SEGDEM_MPI_TEST_ENV};MPIEXEC=${MPIEXEC_EXECUTABLE};MPLBACKEND=Agg")

# segdem check's per-contact accuracy section against closed forms and first-order convergence.
add_test(NAME cli_check_accuracy
         COMMAND ${SEGDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_check_accuracy.py
                 $<TARGET_FILE:segdem> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_check_accuracy PROPERTIES LABELS "cli" TIMEOUT 120
                     ENVIRONMENT "${SEGDEM_MPI_TEST_ENV}")
