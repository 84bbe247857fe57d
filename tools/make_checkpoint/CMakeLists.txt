# segdem-make-checkpoint: a synthetic checkpoint of N particles (a development tool for measuring
# what a resume costs at scale).
add_executable(segdem-make-checkpoint main.cpp)
target_link_libraries(segdem-make-checkpoint PRIVATE segdem_lib)
set_target_properties(segdem-make-checkpoint PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                                                        ${PROJECT_BINARY_DIR})
