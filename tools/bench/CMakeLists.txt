add_executable(segdem-bench segdem_bench.cpp)
target_link_libraries(segdem-bench PRIVATE segdem_lib)
set_target_properties(segdem-bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
