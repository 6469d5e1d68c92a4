# Builds, in WORK_DIR, the core tests (the test binaries of grasp, io, model, control, sim and run) and, with clang,
# the fuzz targets (tests/fuzz), all with AddressSanitizer and UndefinedBehaviorSanitizer: one build, so the
# library is compiled with the sanitizers once. The test suite then runs each binary (tests/CMakeLists.txt).
# Left out, with the reason: the command line, the page, Redis's bridge tests, video and the benchmarks (front
# ends above the core, tested unsanitized in the main build; the Redis and page messages are fuzzed).
# Called by the test suite: -DSOURCE_DIR=... -DWORK_DIR=... -DCXX=... [-DFUZZ=ON (CXX is clang)]
# Line tables only (-gline-tables-only with clang, -g1 with gcc): the reports' stacks name file and line, and
# the build is faster than with full debug information. Debug, for Eigen's and our assertions (its -g replaced).
set(flags "-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -O1")
set(targets coopmanip_grasp_tests coopmanip_io_tests coopmanip_model_tests coopmanip_control_tests
    coopmanip_sim_tests coopmanip_run_tests)
if(FUZZ)
  # libFuzzer's edge counters without its comparison tracing (-fsanitize=fuzzer-no-link less trace-cmp): a
  # callback on every comparison made the core tests 2.9 times slower under the sanitizers, for guidance the
  # fuzz targets' string compares get from libFuzzer's memcmp and strcmp hooks anyway.
  string(APPEND flags " -fsanitize-coverage=inline-8bit-counters,indirect-calls,pc-table -gline-tables-only")
  foreach(target grasp_problem scenario study setting page_command redis_input sensor_message)
    list(APPEND targets fuzz_${target})
  endforeach()
else()
  string(APPEND flags " -g1")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${WORK_DIR} -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG=
                  -DCMAKE_CXX_COMPILER=${CXX} "-DCMAKE_CXX_FLAGS=${flags}"
                  "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=address,undefined" -DCOOPMANIP_BUILD_FUZZ=${FUZZ}
                  -DCOOPMANIP_BUILD_APPS=OFF -DCOOPMANIP_BUILD_BENCH=OFF -DCOOPMANIP_BUILD_EXAMPLES=OFF
                  -DCOOPMANIP_BUILD_PYTHON=OFF
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "configuring the sanitized build failed:\n${out}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK_DIR} -j 2 --target ${targets}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "building the sanitized tests and fuzz targets failed:\n${out}")
endif()
