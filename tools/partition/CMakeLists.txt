# segdem-partition: static / Hilbert / METIS partitions of a saved state compared (serial).
add_library(segdem_partition_lib STATIC state.cpp cell_load.cpp evaluate.cpp report.cpp)
target_include_directories(segdem_partition_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(segdem_partition_lib PUBLIC segdem_lib)
target_compile_options(segdem_partition_lib PRIVATE -Wall -Wextra -Wpedantic -Wno-unused-parameter)

add_executable(segdem-partition main.cpp)
target_link_libraries(segdem-partition PRIVATE segdem_partition_lib)
target_compile_options(segdem-partition PRIVATE -Wall -Wextra -Wpedantic -Wno-unused-parameter)
# Next to build/segdem, like segdem-merge and segdem-bench.
set_target_properties(segdem-partition PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
install(TARGETS segdem-partition RUNTIME DESTINATION bin)
