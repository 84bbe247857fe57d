# Post-processing tools.
add_subdirectory(merge) # segdem-merge, bench-io
add_subdirectory(bench)
add_subdirectory(make_checkpoint) # segdem-make-checkpoint
add_subdirectory(partition) # segdem-partition
add_subdirectory(analyze) # segdem-analyze
add_subdirectory(impact) # segdem-impact
