# Tests in tests/io are registered here.
