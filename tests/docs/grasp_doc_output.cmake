# docs/grasp.md shows `coopmanip grasp examples/three_person_table.yaml` and its output: check that it is still
# what the binary prints. Called with -DBIN=... -DSOURCE_DIR=...
execute_process(COMMAND "${BIN}" grasp examples/three_person_table.yaml
  WORKING_DIRECTORY "${SOURCE_DIR}" RESULT_VARIABLE rc OUTPUT_VARIABLE actual)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "coopmanip grasp failed with ${rc}")
endif()
file(READ "${SOURCE_DIR}/docs/grasp.md" readme)
string(FIND "${readme}" "<!-- table-output-begin -->\n```text\n" begin)
string(FIND "${readme}" "```\n<!-- table-output-end -->" end)
if(begin LESS 0 OR end LESS 0)
  message(FATAL_ERROR "docs/grasp.md lacks the table-output markers")
endif()
string(LENGTH "<!-- table-output-begin -->\n```text\n" skip)
math(EXPR begin "${begin} + ${skip}")
math(EXPR length "${end} - ${begin}")
string(SUBSTRING "${readme}" ${begin} ${length} shown)
if(NOT shown STREQUAL actual)
  file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/table_output_actual.txt" "${actual}")
  message(FATAL_ERROR "docs/grasp.md's table output differs from what coopmanip prints now; "
                      "the current output is in ${CMAKE_CURRENT_BINARY_DIR}/table_output_actual.txt")
endif()
