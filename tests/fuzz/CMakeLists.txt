# libFuzzer targets (clang only): configured in a build of their own, where everything is compiled with
# -fsanitize=fuzzer-no-link,address,undefined (see run_fuzzers.cmake, which the test suite calls).
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "COOPMANIP_BUILD_FUZZ needs clang (CMAKE_CXX_COMPILER=clang++-14)")
endif()
foreach(target grasp_problem scenario setting)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE coopmanip_io)
  target_compile_definitions(fuzz_${target} PRIVATE COOPMANIP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
