# Small runnable examples, numbered from the simplest; CI builds and runs them.
add_executable(01_grasp_wrenches 01_grasp_wrenches.cpp)
target_link_libraries(01_grasp_wrenches PRIVATE coopmanip::coopmanip)

if(COOPMANIP_BUILD_TESTS)
  add_test(NAME example_01_grasp_wrenches COMMAND 01_grasp_wrenches)
endif()
