# Tests in tests/decks are registered here.
