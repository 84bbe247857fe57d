# segdem-merge: snapshots -> one trajectory file + XDMF. The library half is shared with tests.
add_library(segdem_merge_lib STATIC scan.cpp write.cpp)
target_include_directories(segdem_merge_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(segdem_merge_lib PUBLIC segdem_lib)
target_compile_options(segdem_merge_lib PRIVATE -Wall -Wextra -Wpedantic -Wno-unused-parameter)

add_executable(segdem-merge main.cpp)
target_link_libraries(segdem-merge PRIVATE segdem_merge_lib)
# Next to build/segdem, where the README and tools/demo look for it.
set_target_properties(segdem-merge PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
install(TARGETS segdem-merge RUNTIME DESTINATION bin)

# Benchmark (not a test): writes synthetic snapshots collectively and times them; see
# bench_merge.sh for the whole write + merge measurement.
add_executable(bench-io bench_io.cpp)
target_link_libraries(bench-io PRIVATE segdem_lib)
