# README's first C++ block on a rendered frame: vlcloc_simulate writes a two-lamp
# dataset, the block localizes its first frame (no angle sensor: two lamps suffice).
file(REMOVE_RECURSE ${WORK_DIR})
execute_process(COMMAND ${SIMULATE} --preset two-lamps-static --out ${WORK_DIR} --seed 3 --frames 1 --quiet
  RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "vlcloc_simulate failed: ${rc}")
endif()
execute_process(COMMAND ${BLOCK} ${WORK_DIR}/camera.yaml ${WORK_DIR}/leds.yaml ${WORK_DIR}/frames/000000.png
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message(STATUS "block printed: ${out}${err}")
if(rc OR NOT out MATCHES "^camera at ")
  message(FATAL_ERROR "README block 1 did not localize the frame (exit ${rc})")
endif()
# A missing file: a clear message and exit status 2, no crash.
execute_process(COMMAND ${BLOCK} ${WORK_DIR}/missing.yaml ${WORK_DIR}/leds.yaml ${WORK_DIR}/frames/000000.png
  RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 2 OR NOT err MATCHES "missing.yaml")
  message(FATAL_ERROR "README block 1 on a missing camera file: exit ${rc}, '${err}'")
endif()
