# README.md shows what `coopmanip run --headless` prints for the reference cells: check that the figures
# lines (the whole cooperative phase's and the window's; not the wall time) are still what the binary prints, and
# every image README.md shows is in the tree.
# Called with -DBIN=... -DSOURCE_DIR=... -DWORK_DIR=...
file(READ "${SOURCE_DIR}/README.md" readme)
foreach(scenario two_puma_box three_puma_table four_arm_panel eight_panda_table two_panda_tray)
  execute_process(COMMAND "${BIN}" run --headless --out "${WORK_DIR}/${scenario}" scenarios/${scenario}.yaml
    WORKING_DIRECTORY "${SOURCE_DIR}" RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "coopmanip run ${scenario} failed with ${rc}: ${err}")
  endif()
  foreach(line "whole cooperative phase [^\n]*" "after its first second: [^\n]*")
    string(REGEX MATCH "${line}" figures "${out}")
    string(FIND "${readme}" "${figures}\n" at)
    if(figures STREQUAL "" OR at LESS 0)
      message(FATAL_ERROR "README.md does not show ${scenario}'s figures as coopmanip prints them now:\n${figures}")
    endif()
  endforeach()
endforeach()
# The pick and place's phase lines and verdict.
execute_process(COMMAND "${BIN}" run --headless --out "${WORK_DIR}/pick_place_box" scenarios/pick_place_box.yaml
  WORKING_DIRECTORY "${SOURCE_DIR}" RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "coopmanip run pick_place_box failed with ${rc}: ${err}")
endif()
foreach(line "  load     from t [^\n]*" "  place    from t [^\n]*" "task: [^\n]*")
  string(REGEX MATCH "${line}" figures "${out}")
  string(FIND "${readme}" "${figures}\n" at)
  if(figures STREQUAL "" OR at LESS 0)
    message(FATAL_ERROR "README.md does not show pick_place_box's lines as coopmanip prints them now:\n${figures}")
  endif()
endforeach()
string(REGEX MATCHALL "!\\[[^]]*\\]\\(([^)]+)\\)" images "${readme}")
foreach(image ${images})
  string(REGEX REPLACE "!\\[[^]]*\\]\\(([^)]+)\\)" "\\1" path "${image}")
  if(NOT EXISTS "${SOURCE_DIR}/${path}")
    message(FATAL_ERROR "README.md shows ${path}, which is not in the tree")
  endif()
endforeach()
