# segdem-analyze: segregation analysis of a run (tables + summary.json). The library half is
# shared with the tests.
add_library(segdem_analyze_lib STATIC frame.cpp hopper_geometry.cpp contacts.cpp mixing.cpp
                                      analysis.cpp trajectories.cpp output.cpp summary.cpp)
target_include_directories(segdem_analyze_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(segdem_analyze_lib PUBLIC segdem_lib segdem_merge_lib)
target_compile_options(segdem_analyze_lib PRIVATE -Wall -Wextra -Wpedantic -Wno-unused-parameter)

add_executable(segdem-analyze main.cpp)
target_link_libraries(segdem-analyze PRIVATE segdem_analyze_lib)
target_compile_options(segdem-analyze PRIVATE -Wall -Wextra -Wpedantic -Wno-unused-parameter)
# Next to build/segdem, like the other tools.
set_target_properties(segdem-analyze PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
install(TARGETS segdem-analyze RUNTIME DESTINATION bin)
