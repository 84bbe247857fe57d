# The engine against the independent Python reference of the contact law (tests/reference): the
# same scenario decks, traced step by step by both, compared to 1e-10.
add_executable(law-trace law_trace.cpp)
target_link_libraries(law-trace PRIVATE segdem_lib)

# 52 scenario decks (wall and pair impacts with spin at several angles and contact phases,
# rolling with N_roll > 1, turning normals with stored history, tangential reversal, every law
# option) traced by the engine and by the reference written from the documentation alone.
add_test(NAME law_matches_independent_reference
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/compare_traces.py
                 $<TARGET_FILE:law-trace> ${PROJECT_SOURCE_DIR}/tests/reference
                 ${CMAKE_CURRENT_BINARY_DIR}/traces --tol 1e-10)
set_tests_properties(law_matches_independent_reference PROPERTIES LABELS "unit;reference"
                     TIMEOUT 600 ENVIRONMENT "${SEGDEM_MPI_TEST_ENV}")
# The reference itself against the closed forms of physics.md (restitution, Hertz, rolling).
add_test(NAME reference_sanity
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/reference/sanity_checks.py)
set_tests_properties(reference_sanity PROPERTIES LABELS "reference" TIMEOUT 300)
