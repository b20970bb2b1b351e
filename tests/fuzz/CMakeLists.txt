# libFuzzer targets for the study, robot and mesh readers (tests/fuzz/run.sh builds and runs them).
#
# A project of its own, never part of the default (GCC) build: configured with clang, it adds the
# stewie tree below it EXCLUDE_FROM_ALL, so building a fuzz target compiles only the libraries
# that target links (stewie_studies and the layers under it), every one of them instrumented
# with AddressSanitizer and libFuzzer's coverage. The libraries come from the project's own
# CMakeLists, so the fuzz build follows whatever they become.
cmake_minimum_required(VERSION 3.25)
project(stewie_fuzz LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "the fuzz targets need clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
endif()

get_filename_component(STEWIE_SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
add_subdirectory(${STEWIE_SOURCE} stewie EXCLUDE_FROM_ALL)

function(stewie_fuzz_target name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE stewie_studies)
  target_include_directories(${name} PRIVATE ${STEWIE_SOURCE})
  target_compile_definitions(${name} PRIVATE STEWIE_FUZZ_SOURCE="${STEWIE_SOURCE}")
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
endfunction()

stewie_fuzz_target(fuzz_study fuzz_study.cpp)
stewie_fuzz_target(fuzz_robot fuzz_robot.cpp)
stewie_fuzz_target(fuzz_mesh fuzz_mesh.cpp)
add_custom_target(fuzz_targets DEPENDS fuzz_study fuzz_robot fuzz_mesh)
