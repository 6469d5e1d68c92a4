find_package(GTest REQUIRED)
include(GoogleTest)

# One test binary per source folder; tests mirror src/ (style.md #11).
function(coopmanip_add_test_binary name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main)
  target_compile_options(${name} PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

coopmanip_add_test_binary(coopmanip_grasp_tests
  SOURCES
    grasp/grasp_layout_test.cpp
    grasp/grasp_matrix_test.cpp
    grasp/mobility_test.cpp
    support/alloc_counter.cpp
  LIBS coopmanip::coopmanip)
