# Builds the core tests (the test binaries labelled core: grasp, io, model, control, sim, run) with
# AddressSanitizer and UndefinedBehaviorSanitizer in WORK_DIR and runs them there. Any sanitizer report fails
# the test that made it (UBSan aborts: -fno-sanitize-recover). Left out, with the reason: the command line, the
# page, Redis, video and the benchmarks (front ends above the core, tested unsanitized in the main build).
# Called by the test suite: -DSOURCE_DIR=... -DWORK_DIR=... -DCXX=...
set(flags "-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -O1 -g")
execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${WORK_DIR} -DCMAKE_BUILD_TYPE=Debug
                  -DCMAKE_CXX_COMPILER=${CXX} "-DCMAKE_CXX_FLAGS=${flags}"
                  "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=address,undefined"
                  -DCOOPMANIP_BUILD_APPS=OFF -DCOOPMANIP_BUILD_BENCH=OFF -DCOOPMANIP_BUILD_EXAMPLES=OFF -DCOOPMANIP_BUILD_PYTHON=OFF
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "configuring the sanitized build failed:\n${out}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK_DIR} -j 2 --target coopmanip_grasp_tests
                  coopmanip_io_tests coopmanip_model_tests coopmanip_control_tests coopmanip_sim_tests
                  coopmanip_run_tests
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "building the sanitized core tests failed:\n${out}")
endif()
# Leaks are reported too (LeakSanitizer, part of ASan); halt_on_error makes the first report fail its test.
# Each binary runs whole, in one process (not through ctest's labels: the discovered tests' label list reaches
# them as the one label "quick", so `-L core` found none and this test ran nothing but the build).
set(ENV{ASAN_OPTIONS} "halt_on_error=1:detect_leaks=1:strict_string_checks=1")
set(ENV{UBSAN_OPTIONS} "print_stacktrace=1:halt_on_error=1")
set(total 0)
foreach(binary grasp io model control sim run)
  execute_process(COMMAND ${WORK_DIR}/bin/coopmanip_${binary}_tests WORKING_DIRECTORY ${WORK_DIR}/tests
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
  string(REGEX MATCH "\\[  PASSED  \\] ([0-9]+) test" passed "${out}")
  message(STATUS "sanitized ${binary} tests: ${CMAKE_MATCH_1} passed")
  if(NOT rc EQUAL 0)
    string(LENGTH "${out}" length)
    math(EXPR from "${length} - 12000")
    if(from LESS 0)
      set(from 0)
    endif()
    string(SUBSTRING "${out}" ${from} -1 tail)
    message(FATAL_ERROR "sanitized ${binary} tests failed (exit ${rc}):\n${tail}")
  endif()
  if(CMAKE_MATCH_1 STREQUAL "" OR CMAKE_MATCH_1 EQUAL 0)
    message(FATAL_ERROR "sanitized ${binary} tests ran no test:\n${out}")
  endif()
  math(EXPR total "${total} + ${CMAKE_MATCH_1}")
endforeach()
message(STATUS "sanitized core tests: ${total} passed")
