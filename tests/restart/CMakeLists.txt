# End-to-end restart, stop and crash tests (tests/restart/restart_test.sh).
function(segdem_restart_test case np_a np_b)
  set(name restart_${case}_np${np_a}to${np_b})
  add_test(NAME ${name}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/restart_test.sh ${case} $<TARGET_FILE:segdem>
                   $<TARGET_FILE:segdem-merge> ${CMAKE_CURRENT_SOURCE_DIR}/restart.toml
                   ${CMAKE_CURRENT_BINARY_DIR}/${name} ${np_a} ${np_b})
  set(procs ${np_a})
  if(np_b GREATER np_a)
    set(procs ${np_b})
  endif()
  set_tests_properties(${name} PROPERTIES LABELS "restart;mpi" TIMEOUT 600 PROCESSORS ${procs}
                       ENVIRONMENT "${SEGDEM_MPI_TEST_ENV};MPIEXEC=${MPIEXEC_EXECUTABLE}")
endfunction()

segdem_restart_test(exact 1 1)
segdem_restart_test(exact 2 2)
segdem_restart_test(exact 2 1)
segdem_restart_test(exact 1 2)
segdem_restart_test(stop_file 2 2)
segdem_restart_test(walltime 1 1)
segdem_restart_test(kill 2 2)
segdem_restart_test(deck_change 1 1)
segdem_restart_test(ranks 2 3)
segdem_restart_test(stored_map 2 2)

# A write failing on one rank mid-collective stops every rank with one message, no hang, earlier
# files intact (tests/restart/write_failure_test.sh, test-only SEGDEM_TEST_FAIL_WRITE hook).
foreach(case checkpoint snapshot close)
  add_test(NAME write_failure_${case}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/write_failure_test.sh ${case} $<TARGET_FILE:segdem>
                   ${CMAKE_CURRENT_SOURCE_DIR}/restart.toml
                   ${CMAKE_CURRENT_BINARY_DIR}/write_failure_${case})
  set_tests_properties(write_failure_${case} PROPERTIES LABELS "restart;io;mpi" TIMEOUT 400
                       PROCESSORS 2
                       ENVIRONMENT "${SEGDEM_MPI_TEST_ENV};MPIEXEC=${MPIEXEC_EXECUTABLE}")
endforeach()
