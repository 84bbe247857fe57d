# segdem-analyze: its library on constructed inputs (answers known by construction), and the
# tool on real runs of segdem (1 vs 2 ranks, snapshots vs merged file, a random mixture against
# its own reference, the run's coordination recounted, bad input).
add_executable(test_analyze_lib test_analyze_lib.cpp)
target_link_libraries(test_analyze_lib PRIVATE segdem_analyze_lib GTest::gtest GTest::gtest_main)
target_include_directories(test_analyze_lib PRIVATE ${PROJECT_SOURCE_DIR}/tests/common)
gtest_discover_tests(test_analyze_lib PROPERTIES LABELS "unit" TIMEOUT 120
                     ENVIRONMENT "${SEGDEM_MPI_TEST_ENV}" DISCOVERY_TIMEOUT 60)

add_test(NAME analyze_runs
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_analyze_runs.py
                 $<TARGET_FILE:segdem> $<TARGET_FILE:segdem-analyze> $<TARGET_FILE:segdem-merge>
                 ${PROJECT_SOURCE_DIR}/tools/make_reference
                 ${CMAKE_CURRENT_SOURCE_DIR}/analyze_box.toml ${CMAKE_CURRENT_BINARY_DIR}/runs
                 ${MPIEXEC_EXECUTABLE})
set_tests_properties(analyze_runs PROPERTIES LABELS "tools;mpi;analyze" TIMEOUT 600 PROCESSORS 2
                     ENVIRONMENT "${SEGDEM_MPI_TEST_ENV};MPLBACKEND=Agg")

add_test(NAME tools_sweep
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_sweep.py ${PROJECT_SOURCE_DIR}
                 $<TARGET_FILE:segdem> $<TARGET_FILE:segdem-analyze>
                 ${CMAKE_CURRENT_SOURCE_DIR}/analyze_box.toml ${CMAKE_CURRENT_BINARY_DIR}/sweep)
set_tests_properties(tools_sweep PROPERTIES LABELS "tools;analyze" TIMEOUT 600
                     ENVIRONMENT "${SEGDEM_MPI_TEST_ENV};MPIEXEC=${MPIEXEC_EXECUTABLE}")
