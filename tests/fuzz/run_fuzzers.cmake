# Runs the fuzz target TARGET, built with ASan and UBSan in WORK_DIR by sanitize/build_sanitized.cmake, for SECONDS
# from its seeds (into a fresh corpus folder). A crash,
# a sanitizer report, a leak or a hang (over 10 s on one input; 60 s on a study) fails; the reproducer is left in WORK_DIR.
# Called by the test suite: -DSOURCE_DIR=... -DWORK_DIR=... -DTARGET=... -DSECONDS=...
# Seeds: the shipped inputs of that kind, and the target's own (regressions among them).
set(seeds_grasp_problem ${SOURCE_DIR}/examples)
set(seeds_scenario ${SOURCE_DIR}/scenarios)
set(seeds_study ${SOURCE_DIR}/studies)
set(seeds ${seeds_${TARGET}})
if(EXISTS ${SOURCE_DIR}/tests/fuzz/corpus/${TARGET})
  list(APPEND seeds ${SOURCE_DIR}/tests/fuzz/corpus/${TARGET})
endif()
# A hang is an input over 10 s; a study's check loads its scenario once per end of every parameter's range (a
# pick and place's with its inverse kinematics along the whole task: 15 loads, some 12 s under the sanitizers).
# A scenario of eight arms follows each arm's inverse-kinematics candidates along its path when it loads (the
# eight-Panda seed 2.5 s under the sanitizers, an infeasible turn of it 9 s; bounded by io's 15 s choice span).
set(timeout 10)
set(timeout_scenario 30)
set(timeout_study 60)
if(DEFINED timeout_${TARGET})
  set(timeout ${timeout_${TARGET}})
endif()
set(corpus ${WORK_DIR}/corpus_${TARGET})
file(REMOVE_RECURSE ${corpus})
file(MAKE_DIRECTORY ${corpus})
execute_process(COMMAND ${WORK_DIR}/bin/fuzz_${TARGET} -max_total_time=${SECONDS} -timeout=${timeout}
                  -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix=${WORK_DIR}/crash_${TARGET}_
                  ${corpus} ${seeds}
                WORKING_DIRECTORY ${WORK_DIR} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
string(REGEX MATCH "stat::number_of_executed_units: *[0-9]+" runs "${out}")
string(REGEX MATCH "cov: [0-9]+" cov "${out}")
message(STATUS "fuzz_${TARGET}: ${runs}, ${cov}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "fuzz_${TARGET} found a failure (reproducer in ${WORK_DIR}):\n${out}")
endif()
