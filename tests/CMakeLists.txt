find_package(GTest REQUIRED)
include(GoogleTest)
# NLopt: the general solver the optimal internal forces are checked against (tests/support).
find_package(PkgConfig REQUIRED)
pkg_check_modules(NLOPT REQUIRED IMPORTED_TARGET nlopt)

# One test binary per source folder; tests mirror src/.
# SERIAL: tests (a gtest filter) that measure real-time behaviour and run alone, not beside another test.
# CORE: the binary tests the core and its io layer only; the sanitizer build (below) builds and runs these.
# Labels: `quick` is every test but the fuzz, sanitizer and soak ones (ctest -L quick, a few minutes here).
function(coopmanip_add_test_binary name)
  cmake_parse_arguments(ARG "CORE" "SERIAL" "SOURCES;LIBS" ${ARGN})
  set(labels quick)
  if(ARG_CORE)  # labelled core too, after discovery (core_labels.cmake, below)
    set_property(GLOBAL APPEND PROPERTY COOPMANIP_CORE_TEST_BINARIES ${name})
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main)
  target_compile_options(${name} PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
  target_compile_definitions(${name} PRIVATE COOPMANIP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(ARG_SERIAL)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "-${ARG_SERIAL}" PROPERTIES LABELS "${labels}")
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "${ARG_SERIAL}"
                         PROPERTIES RUN_SERIAL TRUE LABELS "${labels}")
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${labels}")
  endif()
endfunction()

coopmanip_add_test_binary(coopmanip_grasp_tests CORE
  SOURCES
    grasp/grasp_layout_test.cpp
    grasp/grasp_matrix_test.cpp
    grasp/mobility_test.cpp
    support/alloc_counter.cpp
  LIBS coopmanip::coopmanip)

coopmanip_add_test_binary(coopmanip_io_tests CORE
  SOURCES
    io/cell_scene_test.cpp
    io/cell_poses_test.cpp
    io/feasibility_report_test.cpp
    io/grasp_problem_test.cpp
    io/grasp_report_test.cpp
    io/plots_test.cpp
    io/run_log_test.cpp
    io/run_summary_test.cpp
    io/scenario_test.cpp
    io/signal_schema_test.cpp
    io/live_channel_test.cpp
    io/study_test.cpp
    io/urdf_arm_test.cpp
    support/run_command.cpp
  LIBS coopmanip_io)

# model/, control/ and sim/ run the real MuJoCo scene (loaded through the default scenario file).
coopmanip_add_test_binary(coopmanip_model_tests CORE
  SOURCES
    model/robot_model_test.cpp
    model/panda_model_test.cpp
    model/augmented_object_test.cpp
    model/recursive_dynamics_test.cpp
    model/cholesky6_test.cpp
    model/inverse_kinematics_test.cpp
    support/run_command.cpp
  LIBS coopmanip_io)

coopmanip_add_test_binary(coopmanip_control_tests CORE
  SOURCES
    control/trajectory_test.cpp
    control/pose_path_test.cpp
    control/cooperative_controller_test.cpp
    control/controller_stages_test.cpp
    control/safety_monitor_test.cpp
    control/redundant_arm_test.cpp
    control/internal_forces_test.cpp
    control/wrist_sensing_test.cpp
    control/disturbance_observer_test.cpp
    control/schemes_test.cpp
    support/alloc_counter.cpp
    support/general_internal_forces.cpp
    support/run_command.cpp
  LIBS coopmanip_io PkgConfig::NLOPT)

coopmanip_add_test_binary(coopmanip_sim_tests CORE
  SOURCES
    sim/cameras_test.cpp
    sim/world_test.cpp
    sim/closed_loop_test.cpp
    sim/feasibility_test.cpp
    sim/environment_test.cpp
    sim/pick_place_test.cpp
    sim/schemes_test.cpp
    support/alloc_counter.cpp
    support/run_command.cpp
  LIBS coopmanip_io)

coopmanip_add_test_binary(coopmanip_run_tests CORE
  SOURCES
    run/run_test.cpp
    run/session_test.cpp
    support/alloc_counter.cpp
  LIBS coopmanip_io)

# The core binaries' discovered tests get the label core beside quick. Not through gtest_discover_tests'
# PROPERTIES, which splits a list of labels into "LABELS quick" and a stray "core": ctest includes this file
# after the discovered tests, whose names each binary's include file lists in <binary>_TESTS.
get_property(core_binaries GLOBAL PROPERTY COOPMANIP_CORE_TEST_BINARIES)
set(core_labels "")
foreach(binary ${core_binaries})
  string(APPEND core_labels "foreach(test IN LISTS ${binary}_TESTS)\n"
                            "  set_tests_properties(\"\${test}\" PROPERTIES LABELS \"quick;core\")\n"
                            "endforeach()\n")
endforeach()
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/core_labels.cmake "${core_labels}")
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_BINARY_DIR}/core_labels.cmake)

coopmanip_add_test_binary(coopmanip_web_tests
  SOURCES web/web_server_test.cpp
  LIBS coopmanip_web)
target_compile_definitions(coopmanip_web_tests PRIVATE COOPMANIP_WEB_BUILD_DIR="${PROJECT_BINARY_DIR}/web")
add_dependencies(coopmanip_web_tests coopmanip_page)

coopmanip_add_test_binary(coopmanip_redis_tests
  SOURCES redis/redis_bridge_test.cpp support/redis_server.cpp support/run_command.cpp
  LIBS coopmanip_redis)

if(TARGET coopmanip_app)
  # The simulation and the controller as two processes pace themselves in real time: alone, not beside others.
  coopmanip_add_test_binary(coopmanip_app_tests SERIAL "SimAndControl.*"
    SOURCES apps/batch_command_test.cpp apps/check_command_test.cpp apps/grasp_command_test.cpp apps/run_command_test.cpp apps/scene_command_test.cpp apps/video_plot_test.cpp
      apps/redis_run_test.cpp apps/log_settings_test.cpp
      support/run_command.cpp support/redis_server.cpp
    LIBS nlohmann_json::nlohmann_json coopmanip_io)
  add_dependencies(coopmanip_app_tests coopmanip_app)
  target_compile_definitions(coopmanip_app_tests PRIVATE COOPMANIP_BIN="$<TARGET_FILE:coopmanip_app>")
endif()

# The live page in Debian's Chromium, driven by Playwright, against a real `coopmanip run --port 0`.
if(TARGET coopmanip_app)
  find_program(NODE_EXECUTABLE node REQUIRED)
  add_test(NAME web_page
    COMMAND ${NODE_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/web/page_test.mjs $<TARGET_FILE:coopmanip_app>
      ${PROJECT_SOURCE_DIR}/web/node_modules ${PROJECT_BINARY_DIR}/test-artifacts)
  set_tests_properties(web_page PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE LABELS quick)
endif()

# A shorter soak (scripts/soak.sh --short): the live page's client reconnecting, Redis restarted, memory flat,
# first and last stretch alike. The hour-long one is run by hand (docs/reliability.md).
if(TARGET coopmanip_app)
  find_program(COOPMANIP_REDIS_SERVER redis-server)
  if(COOPMANIP_REDIS_SERVER)
    add_test(NAME soak_short COMMAND ${PROJECT_SOURCE_DIR}/scripts/soak.sh --short ${PROJECT_BINARY_DIR})
    set_tests_properties(soak_short PROPERTIES LABELS soak TIMEOUT 600 RUN_SERIAL TRUE)
  endif()
endif()

# Packaging is tested too: install, then find_package(coopmanip) from a separate project.
add_test(NAME package_consumer
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DWORK_DIR=${PROJECT_BINARY_DIR}/package_test "-DCXX_FLAGS=${CMAKE_CXX_FLAGS}"
    "-DPYTHON=$<$<TARGET_EXISTS:_coopmanip>:${Python_EXECUTABLE}>"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/package/check_install.cmake)
set_tests_properties(package_consumer PROPERTIES LABELS quick)

# Docs stay true to the code: docs/grasp.md's example output is what the binary prints.
if(TARGET coopmanip_app)
  add_test(NAME docs_grasp_output
    COMMAND ${CMAKE_COMMAND} -DBIN=$<TARGET_FILE:coopmanip_app> -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/docs/grasp_doc_output.cmake)
  # README.md's figures for the two reference cells are what `coopmanip run --headless` prints.
  add_test(NAME docs_readme_figures
    COMMAND ${CMAKE_COMMAND} -DBIN=$<TARGET_FILE:coopmanip_app> -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
      -DWORK_DIR=${PROJECT_BINARY_DIR}/readme_figures -P ${CMAKE_CURRENT_SOURCE_DIR}/docs/readme_figures.cmake)
  # docs/robustness.md's table is what scripts/robustness.py prints (thirty 10 s runs).
  add_test(NAME docs_robustness_table
    COMMAND ${CMAKE_COMMAND} -DSCRIPT=scripts/robustness.py -DPAGE=docs/robustness.md -DMIN_ROWS=38
      -DBIN=$<TARGET_FILE:coopmanip_app> -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
      -DWORK_DIR=${PROJECT_BINARY_DIR}/robustness_table -P ${CMAKE_CURRENT_SOURCE_DIR}/docs/script_rows.cmake)
  set_tests_properties(docs_grasp_output docs_readme_figures docs_robustness_table PROPERTIES LABELS quick)
  # 100 pick and places (about a minute on two cores): the full suite's, not the quick label's.
  add_test(NAME docs_pick_place_table
    COMMAND ${CMAKE_COMMAND} -DSCRIPT=scripts/pick_place_robustness.py -DPAGE=docs/robustness.md -DMIN_ROWS=4
      -DBIN=$<TARGET_FILE:coopmanip_app> -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
      -DWORK_DIR=${PROJECT_BINARY_DIR}/pick_place_table -P ${CMAKE_CURRENT_SOURCE_DIR}/docs/script_rows.cmake)
  # The schemes side by side (docs/schemes.md): 120 runs of 8 s (about two minutes on two cores), full suite only.
  add_test(NAME docs_schemes_table
    COMMAND ${CMAKE_COMMAND} -DSCRIPT=scripts/schemes.py -DPAGE=docs/schemes.md -DMIN_ROWS=60
      -DBIN=$<TARGET_FILE:coopmanip_app> -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
      -DWORK_DIR=${PROJECT_BINARY_DIR}/schemes_table -P ${CMAKE_CURRENT_SOURCE_DIR}/docs/script_rows.cmake)
endif()

# The core tests again, and the fuzz targets (tests/fuzz), built with AddressSanitizer and UndefinedBehaviorSanitizer
# in one build folder of their own (sanitize/build_sanitized.cmake; with clang, and without it the core tests
# alone with this compiler). The build takes both cores for several minutes: alone. Then each core binary runs
# whole (the simulation's in two shards) beside the other tests; any sanitizer report fails the binary that
# made it (UBSan aborts, -fno-sanitize-recover; ASan halts on the first error and reports leaks too).
find_program(COOPMANIP_CLANGXX NAMES clang++-14 clang++)
set(sanitized_dir ${PROJECT_BINARY_DIR}/sanitized)
if(COOPMANIP_CLANGXX)
  set(sanitized_build_args -DCXX=${COOPMANIP_CLANGXX} -DFUZZ=ON)
else()
  set(sanitized_build_args -DCXX=${CMAKE_CXX_COMPILER} -DFUZZ=OFF)
  message(STATUS "coopmanip: no clang++ found, the fuzz tests are left out (scripts/setup.sh installs clang-14)")
endif()
add_test(NAME sanitized_build
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DWORK_DIR=${sanitized_dir} ${sanitized_build_args}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/sanitize/build_sanitized.cmake)
set_tests_properties(sanitized_build PROPERTIES FIXTURES_SETUP sanitized_tree LABELS sanitize TIMEOUT 2400
                     RUN_SERIAL TRUE)
set(sanitizer_env "ASAN_OPTIONS=halt_on_error=1:detect_leaks=1:strict_string_checks=1"
    "UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")
# A binary that ran no test fails too (gtest passes on none).
set(sanitized_fail "Running 0 tests|ERROR: AddressSanitizer|ERROR: LeakSanitizer|runtime error:")
foreach(binary grasp io model control sim run)
  set(shards 1)
  if(binary STREQUAL "sim")
    set(shards 2)
  endif()
  math(EXPR last "${shards} - 1")
  foreach(shard RANGE ${last})
    set(name sanitized_${binary}_tests)
    set(env ${sanitizer_env})
    if(shards GREATER 1)
      string(APPEND name "_${shard}")
      list(APPEND env GTEST_TOTAL_SHARDS=${shards} GTEST_SHARD_INDEX=${shard})
    endif()
    add_test(NAME ${name} COMMAND ${sanitized_dir}/bin/coopmanip_${binary}_tests
             WORKING_DIRECTORY ${sanitized_dir}/tests)
    set_tests_properties(${name} PROPERTIES FIXTURES_REQUIRED sanitized_tree LABELS sanitize TIMEOUT 1800
                         ENVIRONMENT "${env}" FAIL_REGULAR_EXPRESSION "${sanitized_fail}")
  endforeach()
endforeach()

# The fuzz targets, each run for 20 s on its committed seed corpus (fuzz/run_fuzzers.cmake).
if(COOPMANIP_CLANGXX)
  foreach(target grasp_problem scenario study setting page_command redis_input sensor_message)
    add_test(NAME fuzz_${target} COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DWORK_DIR=${sanitized_dir}
             -DTARGET=${target} -DSECONDS=20 -P ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run_fuzzers.cmake)
    set_tests_properties(fuzz_${target} PROPERTIES FIXTURES_REQUIRED sanitized_tree LABELS fuzz TIMEOUT 120)
  endforeach()
endif()

# The Python module (python/) with Debian's pytest, numpy, pandas and Dask: against the command line, the C++
# grasp analysis and a real distributed.LocalCluster. The Dask tests start worker processes: alone.
if(TARGET _coopmanip AND TARGET coopmanip_app)
  set(python_env "PYTHONPATH=${PROJECT_BINARY_DIR}/python:${CMAKE_CURRENT_SOURCE_DIR}/python"
      "COOPMANIP_BIN=$<TARGET_FILE:coopmanip_app>")
  add_test(NAME python_module
    COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python
      --ignore=${CMAKE_CURRENT_SOURCE_DIR}/python/test_dask.py)
  add_test(NAME python_dask
    COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python/test_dask.py)
  set_tests_properties(python_module python_dask PROPERTIES ENVIRONMENT "${python_env}" TIMEOUT 600 LABELS quick)
  set_tests_properties(python_dask PROPERTIES RUN_SERIAL TRUE)
endif()
