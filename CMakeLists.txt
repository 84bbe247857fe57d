cmake_minimum_required(VERSION 3.25)
project(segdem VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")

option(SEGDEM_NATIVE "Tune for this CPU (-march=native); results stay rank-count independent" OFF)
option(SEGDEM_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(SEGDEM_BUILD_TESTS "Build the test suite" ON)
# The 4-wide pair pass (AVX2) is compiled into one file and chosen at run time when the CPU
# has AVX2; otherwise, or with -DSEGDEM_SIMD=OFF, the scalar pass runs. Both give bitwise the
# same results.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64")
  set(SEGDEM_SIMD_DEFAULT ON)
else()
  set(SEGDEM_SIMD_DEFAULT OFF)
endif()
option(SEGDEM_SIMD "Build the AVX2 pair pass (x86-64)" ${SEGDEM_SIMD_DEFAULT})

find_package(MPI REQUIRED COMPONENTS C CXX)
set(HDF5_PREFER_PARALLEL TRUE) # must precede find_package(HDF5)
find_package(HDF5 REQUIRED COMPONENTS C)
if(NOT HDF5_IS_PARALLEL)
  message(FATAL_ERROR "segdem needs parallel HDF5 (Debian: libhdf5-openmpi-dev); "
                      "the HDF5 found at ${HDF5_INCLUDE_DIRS} is serial")
endif()
find_package(METIS REQUIRED)
if(NOT METIS_IDXTYPEWIDTH STREQUAL "32" AND NOT METIS_IDXTYPEWIDTH STREQUAL "64")
  message(FATAL_ERROR "Could not read IDXTYPEWIDTH from ${METIS_INCLUDE_DIR}/metis.h")
endif()
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(tomlplusplus 3 REQUIRED)
find_package(CLI11 REQUIRED)

# Bitwise determinism (design.md 2.3): no fused multiply-add contraction, so inlining or a
# different call site can never change the rounding of a kernel.
set(SEGDEM_FP_FLAGS -ffp-contract=off -fno-fast-math)
set(SEGDEM_WARNINGS -Wall -Wextra -Wpedantic -Wno-unused-parameter)

execute_process(COMMAND git rev-parse --short=12 HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                OUTPUT_VARIABLE SEGDEM_GIT_SHA OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT SEGDEM_GIT_SHA)
  set(SEGDEM_GIT_SHA "unknown")
endif()
configure_file(cmake/version.hpp.in ${PROJECT_BINARY_DIR}/generated/segdem/version.hpp @ONLY)

# One library holds the engine; the rooms inside it (physics / parallel / io) are kept apart by
# include rules, checked in review: physics headers never include MPI or HDF5.
# Sources are globbed so that adding a file needs no edit of a shared list.
file(GLOB_RECURSE SEGDEM_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/*.cpp)
list(REMOVE_ITEM SEGDEM_SOURCES ${PROJECT_SOURCE_DIR}/src/main.cpp)
set(SEGDEM_SIMD4_SOURCE ${PROJECT_SOURCE_DIR}/src/simd/force_pass_simd4.cpp)
list(REMOVE_ITEM SEGDEM_SOURCES ${SEGDEM_SIMD4_SOURCE})
if(SEGDEM_SIMD)
  list(APPEND SEGDEM_SOURCES ${SEGDEM_SIMD4_SOURCE})
  # AVX2 for this one file only (no FMA: -ffp-contract=off applies, and -mavx2 does not enable
  # it), so the rest of the binary runs on any x86-64 and can fall back to the scalar pass.
  set_source_files_properties(${SEGDEM_SIMD4_SOURCE} PROPERTIES COMPILE_OPTIONS "-mavx2;-mno-fma")
endif()
add_library(segdem_lib STATIC ${SEGDEM_SOURCES})
if(SEGDEM_SIMD)
  target_compile_definitions(segdem_lib PUBLIC SEGDEM_HAVE_SIMD4)
endif()
target_include_directories(segdem_lib PUBLIC ${PROJECT_SOURCE_DIR}/include
                                             ${PROJECT_BINARY_DIR}/generated)
target_include_directories(segdem_lib SYSTEM PUBLIC ${HDF5_INCLUDE_DIRS})
target_link_libraries(segdem_lib PUBLIC MPI::MPI_CXX ${HDF5_C_LIBRARIES} METIS::METIS
                                        Eigen3::Eigen tomlplusplus::tomlplusplus CLI11::CLI11)
target_compile_definitions(segdem_lib PUBLIC ${HDF5_DEFINITIONS} EIGEN_DONT_PARALLELIZE)
target_compile_options(segdem_lib PUBLIC ${SEGDEM_FP_FLAGS} PRIVATE ${SEGDEM_WARNINGS})
if(SEGDEM_NATIVE)
  target_compile_options(segdem_lib PUBLIC -march=native)
endif()
if(SEGDEM_SANITIZE)
  target_compile_options(segdem_lib PUBLIC -fsanitize=address,undefined -fno-omit-frame-pointer)
  target_link_options(segdem_lib PUBLIC -fsanitize=address,undefined)
endif()

add_executable(segdem src/main.cpp)
target_link_libraries(segdem PRIVATE segdem_lib)
install(TARGETS segdem RUNTIME DESTINATION bin)

add_subdirectory(tools)

if(SEGDEM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
