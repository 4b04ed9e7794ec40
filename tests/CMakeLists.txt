find_package(GTest REQUIRED)
include(GoogleTest)

# Every test carries exactly one label, so that a kind can be run alone (ctest -L unit) and the kinds add up to
# the whole suite (checked by tests.every_test_has_exactly_one_kind_label, below):
#   unit         tests/unit: gtest executables, in-process and DDS-free or participant-free; seconds.
#   cli          tests/cli: one program run with arguments; its exit status and output are checked.
#   integration  tests/integration: the real executables on a private DDS domain, or a script that starts
#                several processes or builds the project again.
#   fuzz         a bounded libFuzzer run of every parser (tests/fuzz, a separate clang project).
# Every test runs in the build's tests/ folder, and every test executable is built there (build/tests/test_NAME),
# whichever subfolder registers it.
set(VPSC_TESTS_DIR ${CMAKE_CURRENT_SOURCE_DIR})
set(VPSC_TESTS_BINARY_DIR ${CMAKE_CURRENT_BINARY_DIR})

# vpsc_unit_test(NAME [SOURCES file...] [LIBS lib...] [INCLUDES dir...] [TIMEOUT s]): the gtest executable
# test_NAME from SOURCES (default: test_NAME.cpp beside the caller), each test case its own ctest entry, with
# the paths of the params and the test data compiled in. TIMEOUT per test case, default 300 s.
function(vpsc_unit_test name)
  cmake_parse_arguments(PARSE_ARGV 1 ARG "" "TIMEOUT" "SOURCES;LIBS;INCLUDES")
  if(ARG_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "vpsc_unit_test(${name}): unknown arguments '${ARG_UNPARSED_ARGUMENTS}'")
  endif()
  if(NOT ARG_SOURCES)
    set(ARG_SOURCES test_${name}.cpp)
  endif()
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  add_executable(test_${name} ${ARG_SOURCES})
  set_target_properties(test_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${VPSC_TESTS_BINARY_DIR})
  target_link_libraries(test_${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(test_${name} PRIVATE ${ARG_INCLUDES})
  target_compile_definitions(test_${name} PRIVATE VPSC_TEST_DATA_DIR="${VPSC_TEST_DATA_DIR}"
    VPSC_PARAMS_DIR="${VPSC_PARAMS_DIR}")
  gtest_discover_tests(test_${name} DISCOVERY_TIMEOUT 60 WORKING_DIRECTORY ${VPSC_TESTS_BINARY_DIR}
    PROPERTIES TIMEOUT ${ARG_TIMEOUT} LABELS unit)
endfunction()

# vpsc_integration_test(NAME LIBS lib... [TIMEOUT s] [PARALLEL] [INCLUDES dir...]): test_NAME from
# integration/test_NAME.cpp with the harness's paths; one at a time (RUN_SERIAL) unless PARALLEL: each starts
# a whole graph, and two at once would share the 2 cores of the CI machine.
function(vpsc_integration_test name)
  cmake_parse_arguments(PARSE_ARGV 1 ARG "PARALLEL" "TIMEOUT" "LIBS;INCLUDES")
  if(ARG_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "vpsc_integration_test(${name}): unknown arguments '${ARG_UNPARSED_ARGUMENTS}'")
  endif()
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  add_executable(test_${name} ${VPSC_TESTS_DIR}/integration/test_${name}.cpp)
  set_target_properties(test_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${VPSC_TESTS_BINARY_DIR})
  target_link_libraries(test_${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(test_${name} PRIVATE ${VPSC_TESTS_DIR}/integration ${ARG_INCLUDES})
  target_compile_definitions(test_${name} PRIVATE VPSC_TEST_DATA_DIR="${VPSC_TEST_DATA_DIR}"
    VPSC_BIN_DIR="${CMAKE_BINARY_DIR}/components" VPSC_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  set(serial TRUE)
  if(ARG_PARALLEL)
    set(serial FALSE)
  endif()
  gtest_discover_tests(test_${name} DISCOVERY_TIMEOUT 60 WORKING_DIRECTORY ${VPSC_TESTS_BINARY_DIR}
    PROPERTIES TIMEOUT ${ARG_TIMEOUT} RUN_SERIAL ${serial} LABELS integration)
endfunction()

# vpsc_cli_test(NAME COMMAND prog arg... [EXPECT_EXIT rc] [PASS regex] [FAIL regex] [TIMEOUT s]
#               [PROPERTIES name value...]): one program run with arguments (label cli).
#   COMMAND      a list; generator expressions allowed.
#   EXPECT_EXIT  the command must exit with rc (through cmake/expect_exit.cmake, which prints the command's
#                output for PASS); without it ctest's rule applies: exit 0, or PASS decides when given.
#   PASS / FAIL  PASS_REGULAR_EXPRESSION / FAIL_REGULAR_EXPRESSION on the output.
#   PROPERTIES   any further test properties (fixtures, RUN_SERIAL, ENVIRONMENT, SKIP_RETURN_CODE, ...).
function(vpsc_cli_test name)
  cmake_parse_arguments(PARSE_ARGV 1 ARG "" "EXPECT_EXIT;PASS;FAIL;TIMEOUT" "COMMAND;PROPERTIES")
  vpsc_add_command_test_(cli ${name})
endfunction()

# vpsc_integration_script(NAME COMMAND script arg... [PARALLEL] [EXPECT_EXIT rc] [PASS regex] [FAIL regex]
#                         [TIMEOUT s] [PROPERTIES name value...]): a script that starts several processes or
# builds the project (label integration); one at a time (RUN_SERIAL) unless PARALLEL. Keywords as vpsc_cli_test.
function(vpsc_integration_script name)
  cmake_parse_arguments(PARSE_ARGV 1 ARG "PARALLEL" "EXPECT_EXIT;PASS;FAIL;TIMEOUT" "COMMAND;PROPERTIES")
  if(NOT ARG_PARALLEL)
    list(APPEND ARG_PROPERTIES RUN_SERIAL TRUE)
  endif()
  vpsc_add_command_test_(integration ${name})
endfunction()

# The common part of the two above: registers NAME from the ARG_* variables its caller parsed (parsed there
# with PARSE_ARGV, so that arguments holding a ';' -- a bash -c script, a regex -- stay whole).
function(vpsc_add_command_test_ label name)
  if(ARG_UNPARSED_ARGUMENTS OR NOT ARG_COMMAND)
    message(FATAL_ERROR "${label} test ${name}: needs COMMAND; unknown arguments '${ARG_UNPARSED_ARGUMENTS}'")
  endif()
  if(DEFINED ARG_EXPECT_EXIT)
    add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} "-DCOMMAND=${ARG_COMMAND}" -DEXPECT_RC=${ARG_EXPECT_EXIT}
      -P ${VPSC_TESTS_DIR}/cmake/expect_exit.cmake WORKING_DIRECTORY ${VPSC_TESTS_BINARY_DIR})
  else()
    add_test(NAME ${name} COMMAND ${ARG_COMMAND} WORKING_DIRECTORY ${VPSC_TESTS_BINARY_DIR})
  endif()
  # One call per property: a regex holding a ';' must stay one value, as written.
  set_tests_properties(${name} PROPERTIES LABELS ${label} ${ARG_PROPERTIES})
  if(DEFINED ARG_PASS)
    # The property is a list: a ';' in the regex would split it into alternatives that pass on any one part
    # ("unknown link 'x'; the URDF has: ..." passed on "the URDF has: ..." alone). [;] keeps it one regex.
    string(REPLACE ";" "[;]" pass_regex "${ARG_PASS}")
    set_tests_properties(${name} PROPERTIES PASS_REGULAR_EXPRESSION "${pass_regex}")
  endif()
  # With EXPECT_EXIT, a wrong exit status must fail the test even when PASS matches: ctest ignores the exit
  # status of a test that has a PASS_REGULAR_EXPRESSION, so expect_exit.cmake's verdict is matched by text.
  set(fail_regexes ${ARG_FAIL})
  if(DEFINED ARG_EXPECT_EXIT)
    list(APPEND fail_regexes "expect_exit: exit status [^\n]*, expected ")
  endif()
  if(fail_regexes)
    set_tests_properties(${name} PROPERTIES FAIL_REGULAR_EXPRESSION "${fail_regexes}")
  endif()
  if(DEFINED ARG_TIMEOUT)
    set_tests_properties(${name} PROPERTIES TIMEOUT ${ARG_TIMEOUT})
  endif()
endfunction()

add_subdirectory(unit)
add_subdirectory(cli)
add_subdirectory(integration)

# ---- Fuzzing: every parser of outside input, a bounded libFuzzer run each (a separate clang build) ----
add_test(NAME fuzz.bounded_run_of_every_parser
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run.sh --build-dir ${CMAKE_BINARY_DIR}/fuzz --seconds 30
  WORKING_DIRECTORY ${VPSC_TESTS_BINARY_DIR})
set_tests_properties(fuzz.bounded_run_of_every_parser PROPERTIES TIMEOUT 900 RUN_SERIAL TRUE SKIP_RETURN_CODE 77
  LABELS fuzz
  PASS_REGULAR_EXPRESSION "fuzz_params: 30 s, .* nothing found.*fuzz_urdf: 30 s, .* nothing found.*fuzz_operator_packet: 30 s, .* nothing found.*fuzz_mcap: 30 s, .* nothing found.*fuzz_foxglove_protocol: 30 s, .* nothing found.*fuzz_console_input: 30 s, .* nothing found" FAIL_REGULAR_EXPRESSION "FOUND a problem|fails again")

# ---- Every test has exactly one of the kind labels (the gtest cases too: read from ctest -N, after the
# build has discovered them), and the checker itself refuses a listing with an unlabelled test ----
vpsc_cli_test(tests.every_test_has_exactly_one_kind_label
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/check_test_labels.py --ctest ${CMAKE_CTEST_COMMAND}
          --build-dir ${CMAKE_BINARY_DIR}
  PASS "test labels: [0-9]+ tests, each with one of unit, cli, integration, fuzz \\(unit [0-9]+, cli [0-9]+, integration [0-9]+, fuzz 1\\)")
vpsc_cli_test(tests.label_check_refuses_an_unlabelled_test
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/check_test_labels.py
          --listing ${VPSC_TEST_DATA_DIR}/ctest/labels_wrong.json
  EXPECT_EXIT 1
  PASS "no_label\\.at_all: no kind label.*two_labels\\.unit_and_cli: 2 kind labels \\(unit, cli\\).*2 of 4 tests")
