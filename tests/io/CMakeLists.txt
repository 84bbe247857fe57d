# Tests of io/ (snapshots, XDMF, SHA-256) and tools/merge. Snapshot writes go through MPI-IO, so
# the test executables use the shared GoogleTest main that initialises MPI
# (tests/common/mpi_gtest_main.cpp, target segdem_mpi_gtest_main).

# Serial (singleton MPI) gtest executable, one ctest case per TEST.
function(segdem_io_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE segdem_mpi_gtest_main segdem_merge_lib)
  target_compile_definitions(${name} PRIVATE SEGDEM_MERGE_EXE="$<TARGET_FILE:segdem-merge>")
  add_dependencies(${name} segdem-merge)
  gtest_discover_tests(${name} PROPERTIES LABELS "io" TIMEOUT 300
                       ENVIRONMENT "${SEGDEM_MPI_TEST_ENV}" DISCOVERY_TIMEOUT 60)
endfunction()

segdem_unit_test(test_io_sha256 test_sha256.cpp)
segdem_unit_test(test_io_particle_state test_particle_state.cpp)
segdem_io_test(test_io_snapshot_errors test_snapshot_errors.cpp)
segdem_io_test(test_io_merge test_merge.cpp)

# The collective round trip at 1, 2 and 3 ranks (3: a split plus an empty rank).
add_executable(test_io_snapshot_mpi test_snapshot_roundtrip.cpp)
target_link_libraries(test_io_snapshot_mpi PRIVATE segdem_mpi_gtest_main)
segdem_mpi_test(io_snapshot_np1 1 test_io_snapshot_mpi)
segdem_mpi_test(io_snapshot_np2 2 test_io_snapshot_mpi)
segdem_mpi_test(io_snapshot_np3 3 test_io_snapshot_mpi)

# A sample run (snapshots written on 2 ranks + snapshots.xdmf), merged by the real segdem-merge;
# then Python checks of both XDMF files against the HDF5 files and the documented example.
set(SAMPLE_DIR ${CMAKE_CURRENT_BINARY_DIR}/sample_run)
set(PY /usr/bin/python3)
add_executable(io-sample-run make_sample_run.cpp)
target_link_libraries(io-sample-run PRIVATE segdem_lib)
segdem_mpi_test(io_sample_write 2 io-sample-run ${SAMPLE_DIR})
set_tests_properties(io_sample_write PROPERTIES FIXTURES_SETUP io_sample_written)
add_test(NAME io_sample_merge COMMAND segdem-merge ${SAMPLE_DIR} --overwrite)
set_tests_properties(io_sample_merge PROPERTIES FIXTURES_REQUIRED io_sample_written
                     FIXTURES_SETUP io_sample_merged LABELS "io" TIMEOUT 120
                     ENVIRONMENT "HDF5_USE_FILE_LOCKING=FALSE")
add_test(NAME io_xdmf_snapshots
         COMMAND ${PY} ${CMAKE_CURRENT_SOURCE_DIR}/check_xdmf.py ${SAMPLE_DIR}/snapshots.xdmf 4)
add_test(NAME io_xdmf_merged
         COMMAND ${PY} ${CMAKE_CURRENT_SOURCE_DIR}/check_xdmf.py ${SAMPLE_DIR}/run.xdmf 4)
add_test(NAME io_read_output_example
         COMMAND ${PY} ${CMAKE_CURRENT_SOURCE_DIR}/../../docs/examples/read_output.py
                 ${SAMPLE_DIR}/snap_000003.h5 ${SAMPLE_DIR}/run.h5)
set_tests_properties(io_xdmf_snapshots PROPERTIES FIXTURES_REQUIRED io_sample_written)
set_tests_properties(io_xdmf_merged io_read_output_example PROPERTIES
                     FIXTURES_REQUIRED "io_sample_written;io_sample_merged")
set_tests_properties(io_xdmf_snapshots io_xdmf_merged io_read_output_example PROPERTIES
                     LABELS "io;python" TIMEOUT 120 ENVIRONMENT "HDF5_USE_FILE_LOCKING=FALSE")

# The merged trajectory walks as H5MD 1.1 requires (a checker written from the standard).
add_test(NAME io_merged_is_h5md
         COMMAND ${PY} ${CMAKE_CURRENT_SOURCE_DIR}/check_h5md.py ${SAMPLE_DIR}/run.h5)
set_tests_properties(io_merged_is_h5md PROPERTIES FIXTURES_REQUIRED
                     "io_sample_written;io_sample_merged" LABELS "io;python" TIMEOUT 120
                     ENVIRONMENT "HDF5_USE_FILE_LOCKING=FALSE")
