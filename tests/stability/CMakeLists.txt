# Hard cases that must stay numerically stable (issue #11): ctest label "stability".
add_executable(test_stability test_impact_stability.cpp)
target_link_libraries(test_stability PRIVATE segdem_mpi_gtest_main)
target_include_directories(test_stability PRIVATE ${PROJECT_SOURCE_DIR}/tests/common)
gtest_discover_tests(test_stability PROPERTIES LABELS "stability" TIMEOUT 600
                     ENVIRONMENT "${SEGDEM_MPI_TEST_ENV}" DISCOVERY_TIMEOUT 60)
