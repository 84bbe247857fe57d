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

# The deck schema against the reader, the writer, --set and the fingerprint.
segdem_unit_test(test_deck_schema test_deck_schema.cpp)
target_compile_definitions(test_deck_schema PRIVATE SEGDEM_DECK_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

# docs/deck-reference.md's key tables are the schema's (`segdem keys --markdown`).
add_test(NAME docs_deck_reference_current
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/deck-reference --check
                 --segdem $<TARGET_FILE:segdem> ${PROJECT_SOURCE_DIR}/docs/deck-reference.md)
set_tests_properties(docs_deck_reference_current PROPERTIES LABELS "unit;cli" TIMEOUT 120
                                                            ENVIRONMENT "${SEGDEM_MPI_TEST_ENV}")
