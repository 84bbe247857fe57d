# [init] from and damaged checkpoints, end to end (tests/init/init_test.sh).
foreach(case roundtrip reject corrupt)
  add_test(NAME init_${case}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/init_test.sh ${case} $<TARGET_FILE:segdem>
                   ${PROJECT_SOURCE_DIR}/tests/restart/restart.toml
                   ${CMAKE_CURRENT_BINARY_DIR}/init_${case})
  set_tests_properties(init_${case} PROPERTIES LABELS "init;io;mpi" TIMEOUT 600 PROCESSORS 2
                       ENVIRONMENT "${SEGDEM_MPI_TEST_ENV};MPIEXEC=${MPIEXEC_EXECUTABLE}")
endforeach()
