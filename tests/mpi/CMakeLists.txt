# Tests in tests/mpi are registered here.
