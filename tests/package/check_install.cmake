# Installs the built project into a fresh prefix, then configures, builds and runs the consumer against it.
# Called by ctest with -DBUILD_DIR=... -DSOURCE_DIR=... -DWORK_DIR=...
file(REMOVE_RECURSE "${WORK_DIR}")
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
endfunction()
run(${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${WORK_DIR}/prefix")
run(${CMAKE_COMMAND} -S "${SOURCE_DIR}/tests/package" -B "${WORK_DIR}/build"
    -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix -DCMAKE_BUILD_TYPE=Release "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}")
run(${CMAKE_COMMAND} --build "${WORK_DIR}/build")
run("${WORK_DIR}/build/consumer")
# The Python package, installed beside the rest, runs the installed default scenario.
if(PYTHON)
  run(${CMAKE_COMMAND} -E env "PYTHONPATH=${WORK_DIR}/prefix/lib/python3/dist-packages" ${PYTHON} -c
      "import coopmanip; r = coopmanip.run(duration=0.05); assert r.summary['control_steps'] == 50; assert coopmanip.default_scenario().startswith('${WORK_DIR}/prefix/share/coopmanip'), coopmanip.default_scenario()")
endif()
message(STATUS "the installed package builds and runs a consumer")
