add_executable(segdem-bench segdem_bench.cpp)
target_link_libraries(segdem-bench PRIVATE segdem_lib)
