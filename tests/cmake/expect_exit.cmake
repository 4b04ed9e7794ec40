# Runs COMMAND (a ;-list) and fails unless it exits with EXPECT_RC; its output is printed for the test's
# regular expression. Usage: cmake -DCOMMAND=prog;arg1;arg2 -DEXPECT_RC=3 -P expect_exit.cmake
execute_process(COMMAND ${COMMAND} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("${out}${err}")
if(NOT "${rc}" STREQUAL "${EXPECT_RC}")
  # vpsc_add_command_test_ fails the test on this line's text (FAIL_REGULAR_EXPRESSION): with a
  # PASS_REGULAR_EXPRESSION, ctest judges the output alone and would not see this script's exit status.
  message(FATAL_ERROR "expect_exit: exit status ${rc}, expected ${EXPECT_RC}")
endif()
