# Tests in tests/unit are registered here.
