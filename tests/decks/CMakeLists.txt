# Tests in tests/decks are registered here.

# The deck reader: good decks, the table of bad decks, --set overrides, the resolved deck.
segdem_unit_test(test_deck test_deck.cpp)
target_compile_definitions(test_deck PRIVATE SEGDEM_DECK_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
                                            SEGDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The real CLI on every bad deck: `segdem check` must exit 2 with "error: ..." on stderr and
# leave no output behind.
add_test(NAME deck_check_rejects_bad_decks
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/check_bad_decks.sh $<TARGET_FILE:segdem>
                 ${CMAKE_CURRENT_SOURCE_DIR}/bad)
set_tests_properties(deck_check_rejects_bad_decks PROPERTIES LABELS "unit;cli" TIMEOUT 300
                                                             ENVIRONMENT "${SEGDEM_MPI_TEST_ENV}")
