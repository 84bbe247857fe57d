find_package(GTest REQUIRED)
include(GoogleTest)

# Environment every MPI launch needs here: CI runs as root, and 3-4 rank runs oversubscribe the
# 2-core machine (Open MPI 4 and 5 spell it differently; setting both keeps both working).
set(SEGDEM_MPI_TEST_ENV
    "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1;PRTE_MCA_rmaps_default_mapping_policy=:oversubscribe;HDF5_USE_FILE_LOCKING=FALSE")

# gtest_discover_tests (CMake 3.25) hands its PROPERTIES to set_tests_properties element by
# element, so a list value keeps only its first element and the rest become stray property
# names ("LABELS unit;io TIMEOUT 300" lost its label io and its TIMEOUT). Discovered tests
# therefore get one label each, and of this environment only its first variable; tools/test
# exports the whole environment for the suite.
# A plain GoogleTest executable, one ctest case per TEST.
function(segdem_unit_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE segdem_lib GTest::gtest GTest::gtest_main)
  gtest_discover_tests(${name} PROPERTIES LABELS "unit" TIMEOUT 300
                       ENVIRONMENT "${SEGDEM_MPI_TEST_ENV}" DISCOVERY_TIMEOUT 60)
endfunction()

# A GoogleTest executable that builds Simulations (MPI initialised by the shared main), run as a
# single process (MPI singleton): one ctest case per TEST.
add_library(segdem_mpi_gtest_main STATIC common/mpi_gtest_main.cpp)
target_link_libraries(segdem_mpi_gtest_main PUBLIC segdem_lib GTest::gtest)
function(segdem_sim_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE segdem_mpi_gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/common)
  gtest_discover_tests(${name} PROPERTIES LABELS "unit" TIMEOUT 600
                       ENVIRONMENT "${SEGDEM_MPI_TEST_ENV}" DISCOVERY_TIMEOUT 60)
endfunction()

# Runs an executable under mpiexec with nprocs ranks. Extra arguments go to the executable.
function(segdem_mpi_test name nprocs target)
  add_test(NAME ${name}
           COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${nprocs} ${MPIEXEC_PREFLAGS}
                   $<TARGET_FILE:${target}> ${MPIEXEC_POSTFLAGS} ${ARGN})
  set(labels "mpi;np${nprocs}")
  if(nprocs GREATER 2)
    list(APPEND labels "oversubscribed")
  endif()
  set_tests_properties(${name} PROPERTIES PROCESSORS ${nprocs} TIMEOUT 600 LABELS "${labels}"
                                          ENVIRONMENT "${SEGDEM_MPI_TEST_ENV}")
endfunction()

add_subdirectory(unit)
add_subdirectory(mpi)
add_subdirectory(decks)
add_subdirectory(io)
add_subdirectory(tools)
add_subdirectory(analyze)
add_subdirectory(law_trace)
add_subdirectory(stability)
add_subdirectory(restart)
add_subdirectory(init)
add_subdirectory(e2e)
add_subdirectory(hostile)
