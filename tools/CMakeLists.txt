# Post-processing tools.
add_subdirectory(merge) # segdem-merge, bench-io
add_subdirectory(bench)
add_subdirectory(partition) # segdem-partition
