# Runs COMMAND (a ;-list) and fails unless it exits with EXPECT_RC; its output is printed for the test's
# regular expression. Usage: cmake -DCOMMAND=prog;arg1;arg2 -DEXPECT_RC=3 -P expect_exit.cmake
execute_process(COMMAND ${COMMAND} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("${out}${err}")
if(NOT "${rc}" STREQUAL "${EXPECT_RC}")
  message(FATAL_ERROR "exit status ${rc}, expected ${EXPECT_RC}")
endif()
