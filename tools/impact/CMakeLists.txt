add_executable(segdem-impact main.cpp)
target_link_libraries(segdem-impact PRIVATE segdem_lib)
set_target_properties(segdem-impact PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
