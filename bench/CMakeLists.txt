find_package(benchmark REQUIRED)

find_package(PkgConfig REQUIRED)
pkg_check_modules(NLOPT REQUIRED IMPORTED_TARGET nlopt)  # the general solver the internal forces are measured against

add_executable(coopmanip_bench grasp_solve_bench.cpp control_step_bench.cpp internal_forces_bench.cpp
  live_page_bench.cpp study_bench.cpp task_cell_bench.cpp ${PROJECT_SOURCE_DIR}/tests/support/general_internal_forces.cpp)
target_include_directories(coopmanip_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # the naive baseline lives there
target_compile_definitions(coopmanip_bench PRIVATE COOPMANIP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(coopmanip_bench PRIVATE coopmanip::coopmanip coopmanip_io coopmanip_web benchmark::benchmark_main
  PkgConfig::NLOPT)
target_compile_definitions(coopmanip_bench PRIVATE COOPMANIP_WEB_BUILD_DIR="${PROJECT_BINARY_DIR}/web")
add_dependencies(coopmanip_bench coopmanip_page)

if(COOPMANIP_BUILD_TESTS)
  # A smoke run, so a benchmark that breaks fails the suite; the figures themselves are read by hand (docs/performance.md).
  add_test(NAME bench_smoke
    COMMAND coopmanip_bench --benchmark_min_time=0.001 --benchmark_filter=/2$|/8$|Fixed|ControlStep|/0$|LiveLoop/20|StudyWorkerMemory|CheckFourArms$)
  set_tests_properties(bench_smoke PROPERTIES LABELS quick)
endif()

# coopmanip's inverse kinematics against Orocos KDL's, where Debian's liborocos-kdl-dev is installed (it is not a
# dependency: only this comparison uses it).
find_package(orocos_kdl QUIET)
if(orocos_kdl_FOUND)
  add_executable(coopmanip_bench_kdl kdl_ik_bench.cpp)
  target_include_directories(coopmanip_bench_kdl PRIVATE ${orocos_kdl_INCLUDE_DIRS})
  target_compile_definitions(coopmanip_bench_kdl PRIVATE COOPMANIP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(coopmanip_bench_kdl PRIVATE coopmanip::coopmanip ${orocos_kdl_LIBRARIES} benchmark::benchmark_main)
endif()
