# Small runnable examples, numbered from the simplest; CI builds and runs them.
add_executable(01_grasp_wrenches 01_grasp_wrenches.cpp)
target_link_libraries(01_grasp_wrenches PRIVATE coopmanip::coopmanip)

add_executable(02_carry_the_box 02_carry_the_box.cpp)
target_link_libraries(02_carry_the_box PRIVATE coopmanip_io)  # the cell's composer (io/cell_scene.hpp)
target_compile_definitions(02_carry_the_box PRIVATE COOPMANIP_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")

if(COOPMANIP_BUILD_TESTS)
  add_test(NAME example_01_grasp_wrenches COMMAND 01_grasp_wrenches)
  add_test(NAME example_02_carry_the_box COMMAND 02_carry_the_box)
endif()
