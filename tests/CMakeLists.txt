find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per module under test; each test case is its own ctest entry.
set(VPSC_UNIT_TESTS geometry robot_model params objectives solver no_allocation visibility arbiter
    recovery input_mapping view_search_worker)
foreach(name ${VPSC_UNIT_TESTS})
  add_executable(test_${name} unit/test_${name}.cpp)
  target_link_libraries(test_${name} PRIVATE vpsc_solver GTest::gtest GTest::gtest_main)
  target_compile_definitions(test_${name} PRIVATE VPSC_TEST_DATA_DIR="${VPSC_TEST_DATA_DIR}")
  gtest_discover_tests(test_${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endforeach()
target_link_libraries(test_geometry PRIVATE fcl)

# vpsc-kin is a user-facing tool: check its output and its errors from the command line.
add_test(NAME vpsc_kin.fk_matches_fact_sheet
  COMMAND $<TARGET_FILE:vpsc-kin> fk ${VPSC_PARAMS_DIR}/robots/ur5.urdf base_link tool0 0.3 -1.2 1.1 -0.9 1.4 0.5)
set_tests_properties(vpsc_kin.fk_matches_fact_sheet PROPERTIES
  PASS_REGULAR_EXPRESSION "position_m 0\\.601543 0\\.314974 0\\.541541\nquaternion_xyzw 0\\.165358 0\\.240921 0\\.894953 0\\.337155")
add_test(NAME vpsc_kin.wrong_joint_count_is_an_error
  COMMAND $<TARGET_FILE:vpsc-kin> fk ${VPSC_PARAMS_DIR}/robots/ur5.urdf base_link tool0 0.1 0.2)
set_tests_properties(vpsc_kin.wrong_joint_count_is_an_error PROPERTIES
  PASS_REGULAR_EXPRESSION "has 6 movable joints .*got 2 joint values")
add_test(NAME vpsc_kin.unknown_link_is_an_error
  COMMAND $<TARGET_FILE:vpsc-kin> fk ${VPSC_PARAMS_DIR}/robots/ur5.urdf base_link no_such_link 0 0 0 0 0 0)
set_tests_properties(vpsc_kin.unknown_link_is_an_error PROPERTIES
  PASS_REGULAR_EXPRESSION "ur5\\.urdf: unknown link 'no_such_link'; the URDF has: .*tool0")
add_test(NAME vpsc_kin.info_lists_chain_and_capsules
  COMMAND $<TARGET_FILE:vpsc-kin> info ${VPSC_PARAMS_DIR}/robots/jaco7.urdf)
set_tests_properties(vpsc_kin.info_lists_chain_and_capsules PROPERTIES
  PASS_REGULAR_EXPRESSION "chain root -> j2s7s300_end_effector, 7 movable joints, 9 capsules.*j2s7s300_joint_1 +continuous +-inf +inf +0\\.6283.*j2s7s300_hand +body 7")

# The solver benchmark is not a test, but its pipeline is: a short run must complete with no limit violation
# and no collision (--check), and its goal-file reader must refuse bad files clearly. Timings are not checked.
if(VPSC_BUILD_BENCHMARKS)
  add_test(NAME bench_solver.short_sweep_is_safe
    COMMAND $<TARGET_FILE:vpsc-bench-solver> --duration 3 --no-scale --check)
  set_tests_properties(bench_solver.short_sweep_is_safe PROPERTIES
    PASS_REGULAR_EXPRESSION "safety: 0 updates with a limit violation or a collision")
  add_test(NAME bench_solver.reads_goal_csv
    COMMAND $<TARGET_FILE:vpsc-bench-solver> --pair ${VPSC_PARAMS_DIR}/pairs/ur5_sawyer.yaml
            --goals ${VPSC_TEST_DATA_DIR}/goals_example.csv --no-scale --check)
  set_tests_properties(bench_solver.reads_goal_csv PROPERTIES
    PASS_REGULAR_EXPRESSION "goals_example.csv.*\nur5_sawyer .*safety: 0 updates")
  add_test(NAME bench_solver.rejects_unnormalised_goal
    COMMAND $<TARGET_FILE:vpsc-bench-solver> --pair ${VPSC_PARAMS_DIR}/pairs/ur5_sawyer.yaml
            --goals ${VPSC_TEST_DATA_DIR}/bad/goals_unnormalised.csv)
  set_tests_properties(bench_solver.rejects_unnormalised_goal PROPERTIES
    PASS_REGULAR_EXPRESSION "goals_unnormalised.csv:3: quaternion .* unit norm within 1e-3, got norm 2")
  add_test(NAME bench_solver.goals_need_a_pair
    COMMAND $<TARGET_FILE:vpsc-bench-solver> --goals ${VPSC_TEST_DATA_DIR}/goals_example.csv)
  set_tests_properties(bench_solver.goals_need_a_pair PROPERTIES PASS_REGULAR_EXPRESSION "--goals needs --pair")
endif()

# The shipped robot-pair files start collision-free in the shipped scene (vpsc-kin pair exits 1 otherwise).
foreach(pair ur5_sawyer jaco7_pair)
  add_test(NAME vpsc_kin.${pair}_starts_collision_free
    COMMAND $<TARGET_FILE:vpsc-kin> pair ${VPSC_PARAMS_DIR}/pairs/${pair}.yaml ${VPSC_PARAMS_DIR}/scenes/tabletop_occluder.yaml)
  set_tests_properties(vpsc_kin.${pair}_starts_collision_free PROPERTIES
    PASS_REGULAR_EXPRESSION "checked: [0-9]+ arm-arm/self pairs, [0-9]+ arm-scene pairs.*start configuration: arm-arm 0\\.[0-9]+ m"
    FAIL_REGULAR_EXPRESSION "IN COLLISION")
endforeach()

# The task scenes really demand their stated viewpoint: few free viewpoints see the end effector, and those
# that do are around the expected direction (vpsc-scene-check exits 3 otherwise).
add_test(NAME scene_check.scenes_demand_their_viewpoint
  COMMAND $<TARGET_FILE:vpsc-scene-check> --samples 500 --max-fraction 0.35)
set_tests_properties(scene_check.scenes_demand_their_viewpoint PROPERTIES
  PASS_REGULAR_EXPRESSION "refrigerator +ur5_sawyer.*light_bulb +jaco7_pair.*box +jaco7_pair"
  FAIL_REGULAR_EXPRESSION "check failed")
add_test(NAME scene_check.unknown_option_is_an_error COMMAND $<TARGET_FILE:vpsc-scene-check> --sample 5)
set_tests_properties(scene_check.unknown_option_is_an_error PROPERTIES
  PASS_REGULAR_EXPRESSION "unknown option '--sample'")

# A small Table I evaluation: the closed loop produces clear views and never a collision (--check).
add_test(NAME eval_occlusion.small_run_finds_views_without_collisions
  COMMAND $<TARGET_FILE:vpsc-eval-occlusion> --trials 6 --methods vsms,adc --check)
set_tests_properties(eval_occlusion.small_run_finds_views_without_collisions PROPERTIES TIMEOUT 600
  PASS_REGULAR_EXPRESSION "jaco7_pair / box.*vsms +[1-6]/6"
  FAIL_REGULAR_EXPRESSION "check failed")
# The closed loop through the camera: rendered frames, the ArUco marker backend's verdict to the arbiter.
add_test(NAME eval_occlusion.marker_backend_on_rendered_images_finds_clear_views
  COMMAND $<TARGET_FILE:vpsc-eval-occlusion> --trials 3 --methods vsms --visibility marker
          --check --min-success 0.66)
set_tests_properties(eval_occlusion.marker_backend_on_rendered_images_finds_clear_views PROPERTIES TIMEOUT 600
  PASS_REGULAR_EXPRESSION "jaco7_pair / box.*marker backend on [0-9]+ rendered frames"
  FAIL_REGULAR_EXPRESSION "check failed")
add_test(NAME eval_occlusion.bad_method_is_an_error COMMAND $<TARGET_FILE:vpsc-eval-occlusion> --methods vsm)
set_tests_properties(eval_occlusion.bad_method_is_an_error PROPERTIES
  PASS_REGULAR_EXPRESSION "--methods: unknown value 'vsm'; valid: vsms, adc, vsms-no-distance, vsms-paper")

# The evaluation is deterministic: the same seed gives the same CSV, whatever the thread count.
set(VPSC_EVAL_DET_DIR ${CMAKE_CURRENT_BINARY_DIR}/eval_determinism)
file(MAKE_DIRECTORY ${VPSC_EVAL_DET_DIR})
add_test(NAME eval_occlusion.determinism_one_thread
  COMMAND $<TARGET_FILE:vpsc-eval-occlusion> --trials 4 --pairs jaco7_pair --scenes box --methods vsms,adc
          --seed 7 --threads 1 --out ${VPSC_EVAL_DET_DIR}/one_thread.csv)
add_test(NAME eval_occlusion.determinism_two_threads
  COMMAND $<TARGET_FILE:vpsc-eval-occlusion> --trials 4 --pairs jaco7_pair --scenes box --methods vsms,adc
          --seed 7 --threads 2 --out ${VPSC_EVAL_DET_DIR}/two_threads.csv)
add_test(NAME eval_occlusion.same_seed_same_results
  COMMAND ${CMAKE_COMMAND} -E compare_files ${VPSC_EVAL_DET_DIR}/one_thread.csv ${VPSC_EVAL_DET_DIR}/two_threads.csv)
# ... and a selection (--only, other scenes listed too) reruns exactly those trials, with the same starts.
add_test(NAME eval_occlusion.selection_runs_the_same_trials
  COMMAND $<TARGET_FILE:vpsc-eval-occlusion> --trials 4 --pairs jaco7_pair --scenes light_bulb,box
          --methods vsms,adc --seed 7 --only 3,1 --out ${VPSC_EVAL_DET_DIR}/selection.csv)
add_test(NAME eval_occlusion.selection_matches_the_full_run
  COMMAND ${CMAKE_COMMAND} -DFULL=${VPSC_EVAL_DET_DIR}/one_thread.csv
          -DSUBSET=${VPSC_EVAL_DET_DIR}/selection.csv -DFILTER=,box, -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/compare_csv_rows.cmake)
set_tests_properties(eval_occlusion.determinism_one_thread eval_occlusion.determinism_two_threads
  eval_occlusion.selection_runs_the_same_trials PROPERTIES FIXTURES_SETUP eval_determinism)
set_tests_properties(eval_occlusion.same_seed_same_results eval_occlusion.selection_matches_the_full_run
  PROPERTIES FIXTURES_REQUIRED eval_determinism)
add_test(NAME eval_occlusion.selection_beyond_trials_is_an_error
  COMMAND $<TARGET_FILE:vpsc-eval-occlusion> --trials 4 --only 4)
set_tests_properties(eval_occlusion.selection_beyond_trials_is_an_error PROPERTIES
  PASS_REGULAR_EXPRESSION "--only: trial 4 is not below --trials 4")

# Integration: the real executables on a private DDS domain (loopback config). Run one at a time: each starts
# a whole graph, and two at once would share the 2 cores of the CI machine.
# vpsc_integration_test(NAME LIBS lib... [TIMEOUT s] [PARALLEL] [INCLUDES dir...]): test_NAME from
# integration/test_NAME.cpp with the harness's paths; one at a time (RUN_SERIAL) unless PARALLEL.
function(vpsc_integration_test name)
  cmake_parse_arguments(ARG "PARALLEL" "TIMEOUT" "LIBS;INCLUDES" ${ARGN})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  add_executable(test_${name} integration/test_${name}.cpp)
  target_link_libraries(test_${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(test_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/integration ${ARG_INCLUDES})
  target_compile_definitions(test_${name} PRIVATE VPSC_TEST_DATA_DIR="${VPSC_TEST_DATA_DIR}"
    VPSC_BIN_DIR="${CMAKE_BINARY_DIR}/components" VPSC_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  set(serial TRUE)
  if(ARG_PARALLEL)
    set(serial FALSE)
  endif()
  gtest_discover_tests(test_${name} DISCOVERY_TIMEOUT 60
    PROPERTIES TIMEOUT ${ARG_TIMEOUT} RUN_SERIAL ${serial} LABELS integration)
endfunction()

foreach(name graph input_bridge safety_gate_node)
  vpsc_integration_test(${name} LIBS vpsc_node vpsc_input)
endforeach()
vpsc_integration_test(launch LIBS vpsc_node vpsc_input vpsc_camera)  # vpsc_camera: reads the demo's video
vpsc_integration_test(step_log LIBS vpsc_node vpsc_input TIMEOUT 120 PARALLEL)  # no child processes
# The shipped DDS config's receive buffers: their resident cost, and the largest image through them.
vpsc_integration_test(dds_receive_buffers LIBS vpsc_node TIMEOUT 180)

# The DDS domain from VPSC_DOMAIN_ID (components/runtime/dds.cpp): no participant, no child process.
add_executable(test_dds_domain unit/test_dds_domain.cpp)
target_link_libraries(test_dds_domain PRIVATE vpsc_node_core GTest::gtest GTest::gtest_main)
target_compile_definitions(test_dds_domain PRIVATE VPSC_PARAMS_DIR="${VPSC_PARAMS_DIR}")
gtest_discover_tests(test_dds_domain DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60)

# Every executable of the graph answers --help with its usage (exit 0).
foreach(component robot-sim solver arbiter visibility input-mapper operator-sim monitor bench-latency bag
        input-bridge input-send camera-capture camera-sim)
  add_test(NAME help.vpsc-${component} COMMAND $<TARGET_FILE:vpsc-${component}> --help)
  set_tests_properties(help.vpsc-${component} PROPERTIES PASS_REGULAR_EXPRESSION "usage: vpsc-${component} ")
endforeach()

# ---- Recording and replay (vpsc-bag, MCAP) ----
add_executable(test_mcap unit/test_mcap.cpp)
target_link_libraries(test_mcap PRIVATE vpsc_bag GTest::gtest GTest::gtest_main)
target_compile_definitions(test_mcap PRIVATE VPSC_TEST_DATA_DIR="${VPSC_TEST_DATA_DIR}")
gtest_discover_tests(test_mcap DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
add_executable(test_idl unit/test_idl.cpp)
target_link_libraries(test_idl PRIVATE vpsc_bag GTest::gtest GTest::gtest_main)
gtest_discover_tests(test_idl DISCOVERY_TIMEOUT 60)

set(VPSC_BAGS ${VPSC_TEST_DATA_DIR}/bags)
# Bad files: a clear error (exit 3) naming the offset, from every command that reads; play refuses before
# it creates any DDS entity.
foreach(case "not_mcap;offset 0: not an MCAP file" "truncated;truncated Chunk record"
             "bad_chunk_crc;Chunk CRC mismatch" "unknown_opcode;opcode 0x42"
             "channel_without_schema;refers to schema 99")
  list(GET case 0 file)
  list(GET case 1 expected)
  foreach(command info play)
    add_test(NAME vpsc_bag.${command}_refuses_${file}
      COMMAND ${CMAKE_COMMAND} -DCOMMAND=$<TARGET_FILE:vpsc-bag>\;${command}\;${VPSC_BAGS}/corrupt/${file}.mcap
              -DEXPECT_RC=3 -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/expect_exit.cmake)
    set_tests_properties(vpsc_bag.${command}_refuses_${file} PROPERTIES PASS_REGULAR_EXPRESSION "${expected}")
  endforeach()
endforeach()
# A directory given as a recording (DIR): every command that reads one names it and says why, as for a bad
# file.
foreach(case "info;info;DIR" "play;play;DIR" "export;export;DIR;--topic;vpsc/mode;--csv"
             "compare_expected;compare;DIR;${VPSC_BAGS}/small.mcap;--topic;vpsc/mode;--match;mode"
             "compare_actual;compare;${VPSC_BAGS}/small.mcap;DIR;--topic;vpsc/mode;--match;mode"
             "lockstep;play;DIR;--lockstep;vpsc-solver")
  list(POP_FRONT case name)
  list(TRANSFORM case REPLACE "^DIR$" "${VPSC_BAGS}/corrupt")
  add_test(NAME vpsc_bag.${name}_refuses_a_directory
    COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:vpsc-bag>;${case}" -DEXPECT_RC=3
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/expect_exit.cmake)
  set_tests_properties(vpsc_bag.${name}_refuses_a_directory PROPERTIES
    PASS_REGULAR_EXPRESSION "bad recording: .*/bags/corrupt: a directory, not an MCAP file")
endforeach()
# A message that does not decode against its schema (corrupt/undecodable.mcap: every record and CRC right):
# info, a diagnostic, reports it per topic with the first error and exits 0; play refuses the whole file and
# export the topic (exit 3).
add_test(NAME vpsc_bag.info_counts_the_messages_that_do_not_decode
  COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:vpsc-bag>;info;${VPSC_BAGS}/corrupt/undecodable.mcap"
          -DEXPECT_RC=0 -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/expect_exit.cmake)
set_tests_properties(vpsc_bag.info_counts_the_messages_that_do_not_decode PROPERTIES PASS_REGULAR_EXPRESSION
  "decoding: +1 of [0-9]+ messages do not decode against their schema.*\n    vpsc/joint_states: 1 of [0-9]+ do not decode; first: [^\n]*message [0-9]+ on 'vpsc/joint_states' .*field 'arm': string length of 4294967295 exceeds its bound")
add_test(NAME vpsc_bag.info_says_every_message_decodes
  COMMAND $<TARGET_FILE:vpsc-bag> info ${VPSC_BAGS}/small.mcap)
set_tests_properties(vpsc_bag.info_says_every_message_decodes PROPERTIES
  PASS_REGULAR_EXPRESSION "decoding: +all [0-9]+ messages decode against their schemas")
foreach(case "play;play" "export;export;--topic;vpsc/joint_states;--csv")
  list(POP_FRONT case name)
  list(INSERT case 1 ${VPSC_BAGS}/corrupt/undecodable.mcap)
  add_test(NAME vpsc_bag.${name}_refuses_a_message_that_does_not_decode
    COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:vpsc-bag>;${case}" -DEXPECT_RC=3
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/expect_exit.cmake)
  set_tests_properties(vpsc_bag.${name}_refuses_a_message_that_does_not_decode PROPERTIES
    PASS_REGULAR_EXPRESSION "message [0-9]+ on 'vpsc/joint_states' .*does not decode as vpsc_msgs::JointState")
endforeach()
# --start past the last message: refused before any DDS entity (with --loop it used to spin a core forever).
add_test(NAME vpsc_bag.play_start_past_the_end_is_refused
  COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:vpsc-bag>;play;${VPSC_BAGS}/small.mcap;--loop;--start;100"
          -DEXPECT_RC=2 -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/expect_exit.cmake)
set_tests_properties(vpsc_bag.play_start_past_the_end_is_refused PROPERTIES TIMEOUT 30
  PASS_REGULAR_EXPRESSION "--start 100.000 s is past the last message: the messages to play span 0.[0-9]+ s of .*small.mcap")
add_test(NAME vpsc_bag.info_reads_an_interrupted_recording
  COMMAND $<TARGET_FILE:vpsc-bag> info ${VPSC_BAGS}/corrupt/interrupted.mcap)
set_tests_properties(vpsc_bag.info_reads_an_interrupted_recording PROPERTIES
  PASS_REGULAR_EXPRESSION "summary: +none: the recording was interrupted.*vpsc/joint_states +[1-9]")
add_test(NAME vpsc_bag.info_lists_topics_types_counts
  COMMAND $<TARGET_FILE:vpsc-bag> info ${VPSC_BAGS}/box_session.mcap)
set_tests_properties(vpsc_bag.info_lists_topics_types_counts PROPERTIES
  PASS_REGULAR_EXPRESSION "summary: +yes.*vpsc/joint_states +[0-9]+ msgs +[0-9.]+ Hz +[0-9]+ B  vpsc_msgs::JointState  best_effort/volatile")
add_test(NAME vpsc_bag.export_csv_has_decoded_columns
  COMMAND $<TARGET_FILE:vpsc-bag> export ${VPSC_BAGS}/box_session.mcap --topic vpsc/joint_commands --csv)
set_tests_properties(vpsc_bag.export_csv_has_decoded_columns PROPERTIES
  PASS_REGULAR_EXPRESSION "^log_time_ns,publish_time_ns,arm,header\\.stamp\\.sec,header\\.stamp\\.nanosec,header\\.frame_id,name\\[0\\],.*position\\[0\\].*\n[0-9]+,[0-9]+,(manipulator|camera_arm),")
add_test(NAME vpsc_bag.export_unknown_topic_is_an_error
  COMMAND $<TARGET_FILE:vpsc-bag> export ${VPSC_BAGS}/box_session.mcap --topic vpsc/nope --csv)
set_tests_properties(vpsc_bag.export_unknown_topic_is_an_error PROPERTIES
  PASS_REGULAR_EXPRESSION "'vpsc/nope' is not in .*box_session.mcap; it has: .*vpsc/joint_states")
add_test(NAME vpsc_bag.export_into_a_directory_says_why_it_cannot
  COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:vpsc-bag>;export;${VPSC_BAGS}/small.mcap;--topic;vpsc/mode;--csv;-o;${VPSC_BAGS}/corrupt"
          -DEXPECT_RC=1 -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/expect_exit.cmake)
set_tests_properties(vpsc_bag.export_into_a_directory_says_why_it_cannot PROPERTIES
  PASS_REGULAR_EXPRESSION "export: cannot write .*/bags/corrupt: Is a directory")
add_test(NAME vpsc_bag.compare_a_file_with_itself
  COMMAND $<TARGET_FILE:vpsc-bag> compare ${VPSC_BAGS}/box_session.mcap ${VPSC_BAGS}/box_session.mcap
          --topic vpsc/joint_states --match header.stamp.sec,header.stamp.nanosec,arm)
set_tests_properties(vpsc_bag.compare_a_file_with_itself PROPERTIES
  PASS_REGULAR_EXPRESSION "0 expected unmatched.*identical within tolerance")

# Deterministic replay: the recorded session replayed in lockstep into a fresh solver / arbiter reproduces
# their recorded outputs exactly (tolerance 1e-9: bit-identical in practice); with one objective weight
# changed the same test reports a difference (it can fail).
set(VPSC_LOCKSTEP ${CMAKE_CURRENT_SOURCE_DIR}/integration/lockstep_replay.sh --build ${CMAKE_BINARY_DIR}
    --fixture ${VPSC_BAGS}/box_session.mcap)
add_test(NAME lockstep.solver_reproduces_recorded_joint_commands
  COMMAND ${VPSC_LOCKSTEP} --component vpsc-solver --topic vpsc/joint_commands --match cycle,arm --domain 181)
add_test(NAME lockstep.arbiter_reproduces_recorded_viewpoint_goals
  COMMAND ${VPSC_LOCKSTEP} --component vpsc-arbiter --topic vpsc/viewpoint_goal --match cycle --domain 182)
add_test(NAME lockstep.changed_solver_weight_is_detected
  COMMAND ${VPSC_LOCKSTEP} --component vpsc-solver --topic vpsc/joint_commands --match cycle,arm --domain 183
          --weight ee_position=10.0 --expect different)
set_tests_properties(lockstep.solver_reproduces_recorded_joint_commands
  lockstep.arbiter_reproduces_recorded_viewpoint_goals lockstep.changed_solver_weight_is_detected
  PROPERTIES TIMEOUT 120 LABELS integration PASS_REGULAR_EXPRESSION "lockstep replay reproduces|the replay test can fail")

# Timed play against a reader in the test (its own private domain, no graph).
vpsc_integration_test(bag_play LIBS vpsc_node vpsc_bag TIMEOUT 180)
# Round trip (live graph -> MCAP -> replay into a fresh domain -> MCAP: same messages, byte for byte) and a
# SIGKILLed recorder's file; then the reference TypeScript reader on the files (tests/mcap-check).
add_test(NAME vpsc_bag.round_trip_and_killed_recorder
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/bag_roundtrip.sh ${CMAKE_BINARY_DIR} 184 185)
set_tests_properties(vpsc_bag.round_trip_and_killed_recorder PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE
  LABELS integration PASS_REGULAR_EXPRESSION "round trip: every topic identical")
add_test(NAME vpsc_bag.reference_reader_decodes_the_session
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mcap-check/run.sh ${VPSC_BAGS}/box_session.mcap $<TARGET_FILE:vpsc-bag>)
# box_session.mcap was recorded before the IDL's `component` members were renamed (its schemas say
# `component`); small.mcap after, and with it the project's IDL goes through Foxglove's parser whole.
add_test(NAME vpsc_bag.reference_reader_decodes_a_recording_and_the_project_idl
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mcap-check/run.sh ${VPSC_BAGS}/small.mcap $<TARGET_FILE:vpsc-bag>
          ${CMAKE_SOURCE_DIR}/idl/vpsc_msgs.idl)
set_tests_properties(vpsc_bag.reference_reader_decodes_the_session
  vpsc_bag.reference_reader_decodes_a_recording_and_the_project_idl PROPERTIES
  PASS_REGULAR_EXPRESSION "mcap-check: OK" SKIP_RETURN_CODE 77)

# ---- Security: DDS Security on the loopback (launch-scripts/security.sh) ----
add_test(NAME security.authorised_graph_works_and_everything_else_is_refused
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/security.sh ${CMAKE_BINARY_DIR} 187)
set_tests_properties(security.authorised_graph_works_and_everything_else_is_refused PROPERTIES TIMEOUT 240
  RUN_SERIAL TRUE LABELS integration PASS_REGULAR_EXPRESSION "security: every check passed")
# What each process and host is given (integration/security_material.sh CASE).
set(VPSC_SECURITY_MATERIAL ${CMAKE_CURRENT_SOURCE_DIR}/integration/security_material.sh ${CMAKE_BINARY_DIR})
add_test(NAME security.each_host_gets_only_its_own_keys_and_runs_without_the_ca_key
  COMMAND ${VPSC_SECURITY_MATERIAL} 188 host-bundles)
add_test(NAME security.mismatched_certificate_and_key_are_refused_at_start_up
  COMMAND ${VPSC_SECURITY_MATERIAL} 189 mismatched-key)
set_tests_properties(security.each_host_gets_only_its_own_keys_and_runs_without_the_ca_key
  security.mismatched_certificate_and_key_are_refused_at_start_up PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE
  LABELS integration PASS_REGULAR_EXPRESSION "security material \\([a-z-]+\\): every check passed")
if(VPSC_BUILD_BENCHMARKS)
  # The benchmark's identity may publish operator input: it is made only on request (create --with-bench).
  add_test(NAME security.default_material_has_no_benchmark_identity COMMAND ${VPSC_SECURITY_MATERIAL} 0 bench-default)
  add_test(NAME security.benchmark_runs_with_its_own_material COMMAND ${VPSC_SECURITY_MATERIAL} 0 bench-runs)
  set_tests_properties(security.default_material_has_no_benchmark_identity
    security.benchmark_runs_with_its_own_material PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE LABELS integration
    PASS_REGULAR_EXPRESSION "security material \\([a-z-]+\\): every check passed")
endif()

# The launch scripts' --domain: the same ranges as VPSC_DOMAIN_ID (0-232, 0-230 with --security), refused
# before anything starts. (--security takes a folder that exists; the check comes before its contents.)
foreach(case "graph;graph.sh;start;--run-dir;${CMAKE_CURRENT_BINARY_DIR}/domain-check"
             "solver_host;solver-host.sh;--self;127.0.0.1;--peer;127.0.0.2"
             "input_host;input-host.sh;--self;127.0.0.1;--peer;127.0.0.2")
  list(GET case 0 name)
  list(GET case 1 script)
  list(SUBLIST case 2 -1 args)
  add_test(NAME launch_scripts.${name}_refuses_a_domain_beyond_232
    COMMAND ${CMAKE_SOURCE_DIR}/launch-scripts/${script} ${args} --domain 233)
  set_tests_properties(launch_scripts.${name}_refuses_a_domain_beyond_232 PROPERTIES TIMEOUT 60 PASS_REGULAR_EXPRESSION
    "--domain: expected a DDS domain id in \\[0, 232\\] \\(with --security \\[0, 230\\]\\), got '233'")
  add_test(NAME launch_scripts.${name}_refuses_a_domain_beyond_230_with_security
    COMMAND ${CMAKE_SOURCE_DIR}/launch-scripts/${script} ${args} --domain 231 --security ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(launch_scripts.${name}_refuses_a_domain_beyond_230_with_security PROPERTIES TIMEOUT 60
    PASS_REGULAR_EXPRESSION "--domain: expected a DDS domain id in \\[0, 230\\] with --security \\(DDS Security cannot use a higher domain, \\[0, 232\\] without\\), got '231'")
endforeach()
foreach(case "soak;--run-dir;${CMAKE_CURRENT_BINARY_DIR}/domain-check"
             "demo;--no-build;--run-dir;${CMAKE_CURRENT_BINARY_DIR}/domain-check")
  list(GET case 0 script)
  list(SUBLIST case 1 -1 args)
  add_test(NAME launch_scripts.${script}_refuses_a_domain_beyond_232
    COMMAND ${CMAKE_SOURCE_DIR}/launch-scripts/${script}.sh ${args} --domain 233)
  set_tests_properties(launch_scripts.${script}_refuses_a_domain_beyond_232 PROPERTIES TIMEOUT 60
    PASS_REGULAR_EXPRESSION "--domain: expected a DDS domain id in \\[0, 232\\] \\(with --security \\[0, 230\\]\\), got '233'")
endforeach()

# check_domain (launch-scripts/dds-domain.sh) itself: digits only, leading zeros in any number, the value in
# range (as VPSC_DOMAIN_ID in components/runtime/dds.cpp).
add_test(NAME launch_scripts.check_domain_counts_the_value_not_the_digits
  COMMAND bash -c "die() { echo \"refused: $*\"; exit 1; }; source '${CMAKE_SOURCE_DIR}/launch-scripts/dds-domain.sh'; for d in 0 007 000 0000 0192 0000000232; do check_domain --domain \"$d\"; done; check_domain --domain 0230 on; for d in 0233 233 '' ' 7' +7 7x 0x10; do ( check_domain --domain \"$d\" ) >/dev/null && { echo \"accepted '$d'\"; exit 1; }; done; ( check_domain --domain 0231 on ) >/dev/null && exit 1; echo all-as-expected")
set_tests_properties(launch_scripts.check_domain_counts_the_value_not_the_digits PROPERTIES TIMEOUT 60
  PASS_REGULAR_EXPRESSION "^all-as-expected")

# ---- Reliability: the soak run, short (the full 10 minutes: launch-scripts/soak.sh) ----
add_test(NAME soak.short_run_holds_every_bound
  COMMAND ${CMAKE_SOURCE_DIR}/launch-scripts/soak.sh --duration 60 --domain 186
    --run-dir ${CMAKE_BINARY_DIR}/soak-short --max-deadline-miss-fraction 1)
# (A test never fails on a timing: the deadline misses are reported here and bounded in the full soak, a
# benchmark. Beside two busy processes 0.24 % of the solves took longer than 8 ms.)
set_tests_properties(soak.short_run_holds_every_bound PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE
  LABELS integration ENVIRONMENT "VPSC_BIN_DIR=${CMAKE_BINARY_DIR}/components"
  PASS_REGULAR_EXPRESSION "verdict: pass")
add_test(NAME soak.bad_arguments_are_refused
  COMMAND ${CMAKE_SOURCE_DIR}/launch-scripts/soak.sh --duration 5)
set_tests_properties(soak.bad_arguments_are_refused PROPERTIES
  PASS_REGULAR_EXPRESSION "--duration: at least 10 s, got 5")
add_test(NAME soak.bad_ee_error_bound_is_refused
  COMMAND ${CMAKE_SOURCE_DIR}/launch-scripts/soak.sh --max-ee-error-mm-p95 20mm)
set_tests_properties(soak.bad_ee_error_bound_is_refused PROPERTIES
  PASS_REGULAR_EXPRESSION "--max-ee-error-mm-p95: expected a non-negative number, got '20mm'")

# ---- The input PC's link (components/input, vpsc-input-bridge, vpsc-input-send) ----
# The DDS Security identity check every process makes at start-up (keys and certificates made in the test).
add_executable(test_security_identity unit/test_security_identity.cpp)
target_link_libraries(test_security_identity PRIVATE vpsc_node_core OpenSSL::Crypto GTest::gtest GTest::gtest_main)
gtest_discover_tests(test_security_identity DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)

add_executable(test_operator_packet unit/test_operator_packet.cpp)
target_link_libraries(test_operator_packet PRIVATE vpsc_input GTest::gtest GTest::gtest_main)
gtest_discover_tests(test_operator_packet DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
# Scenarios through the real input mapper: the one the soak plays on loop must be a closed loop.
add_executable(test_scenario unit/test_scenario.cpp)
target_link_libraries(test_scenario PRIVATE vpsc_scenario vpsc_solver GTest::gtest GTest::gtest_main)
target_compile_definitions(test_scenario PRIVATE VPSC_PARAMS_DIR="${VPSC_PARAMS_DIR}"
  VPSC_TEST_DATA_DIR="${VPSC_TEST_DATA_DIR}")
gtest_discover_tests(test_scenario DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60)
add_test(NAME vpsc_input_send.bad_csv_names_line_and_column
  COMMAND $<TARGET_FILE:vpsc-input-send> --to 127.0.0.1:9 --csv ${VPSC_TEST_DATA_DIR}/bad/input_bad_row.csv)
set_tests_properties(vpsc_input_send.bad_csv_names_line_and_column PROPERTIES
  PASS_REGULAR_EXPRESSION "input_bad_row.csv:3: column right_qw: not a finite number: 'x'")
# Button bits 3-31 are reserved (the bridge refuses such packets): refused in the CSV, before anything is sent.
add_test(NAME vpsc_input_send.reserved_button_bits_name_line_and_column
  COMMAND $<TARGET_FILE:vpsc-input-send> --to 127.0.0.1:9 --csv ${VPSC_TEST_DATA_DIR}/bad/input_reserved_buttons.csv)
set_tests_properties(vpsc_input_send.reserved_button_bits_name_line_and_column PROPERTIES
  PASS_REGULAR_EXPRESSION "input_reserved_buttons.csv:3: left_buttons must be a whole number 0-7: bits 3-31 are reserved \\(bit 0 clutch, 1 nudge, 2 exploration\\), got '8'")
add_test(NAME vpsc_input_send.bad_address_is_a_usage_error
  COMMAND $<TARGET_FILE:vpsc-input-send> --to 127.0.0.1 --scenario ${VPSC_TEST_DATA_DIR}/scenarios/reach_right.yaml)
set_tests_properties(vpsc_input_send.bad_address_is_a_usage_error PROPERTIES
  PASS_REGULAR_EXPRESSION "--to: expected HOST:PORT, got '127.0.0.1'")
add_test(NAME vpsc_input_bridge.bad_listen_address_names_the_file
  COMMAND $<TARGET_FILE:vpsc-input-bridge> --params ${VPSC_TEST_DATA_DIR}/bad/input_bridge_bad_address.yaml)
set_tests_properties(vpsc_input_bridge.bad_listen_address_names_the_file PROPERTIES
  PASS_REGULAR_EXPRESSION "input_bridge_bad_address.yaml: listen address '10.0.0.300' is not an IPv4 address")
# Two hosts on one machine: network namespaces joined by a veth pair, DDS across it with multicast off, the
# link cut and restored mid-motion (needs root; skipped with exit 77 and a message otherwise).
add_test(NAME two_hosts.follows_holds_on_a_cut_link_and_resumes_without_a_jump
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/two_hosts_netns.sh ${CMAKE_BINARY_DIR})
set_tests_properties(two_hosts.follows_holds_on_a_cut_link_and_resumes_without_a_jump PROPERTIES
  TIMEOUT 180 RUN_SERIAL TRUE LABELS integration SKIP_RETURN_CODE 77
  PASS_REGULAR_EXPRESSION "two hosts: the manipulator followed across the link")
add_test(NAME launch_scripts.own_address_accepted_even_when_ip_writes_line_by_line
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/two_hosts_address_check.sh)
set_tests_properties(launch_scripts.own_address_accepted_even_when_ip_writes_line_by_line PROPERTIES
  PASS_REGULAR_EXPRESSION "two_hosts_address_check: the host's own address accepted, another refused")
add_test(NAME input_only_build.builds_the_input_side_alone
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/input_only_build.sh ${CMAKE_SOURCE_DIR})
set_tests_properties(input_only_build.builds_the_input_side_alone PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE
  PASS_REGULAR_EXPRESSION "input-only build: vpsc-input-bridge and vpsc-input-send")
add_test(NAME input_only_build.windows_code_paths_compile
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/windows_syntax_check.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(input_only_build.windows_code_paths_compile PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77
  PASS_REGULAR_EXPRESSION "input-side sources compile for Windows")

# ---- The camera: marker-based visibility ----
add_executable(test_marker_visibility unit/test_marker_visibility.cpp)
target_link_libraries(test_marker_visibility PRIVATE vpsc_camera GTest::gtest GTest::gtest_main)
target_include_directories(test_marker_visibility PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/unit)
gtest_discover_tests(test_marker_visibility DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
add_executable(test_video_pacer unit/test_video_pacer.cpp)
target_link_libraries(test_video_pacer PRIVATE vpsc_camera GTest::gtest GTest::gtest_main)
gtest_discover_tests(test_video_pacer DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60)
add_executable(test_safety_gate unit/test_safety_gate.cpp)
target_link_libraries(test_safety_gate PRIVATE vpsc_safety GTest::gtest GTest::gtest_main)
gtest_discover_tests(test_safety_gate DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

foreach(name renderer marker_agreement)
  add_executable(test_${name} unit/test_${name}.cpp)
  target_link_libraries(test_${name} PRIVATE vpsc_render GTest::gtest GTest::gtest_main)
  target_compile_definitions(test_${name} PRIVATE VPSC_PARAMS_DIR="${VPSC_PARAMS_DIR}"
    VPSC_TEST_DATA_DIR="${VPSC_TEST_DATA_DIR}")
  gtest_discover_tests(test_${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()
# Fault injection: every component killed in turn; the recording read back with vpsc_bag.
vpsc_integration_test(faults LIBS vpsc_node vpsc_bag TIMEOUT 400)
vpsc_integration_test(camera_sim LIBS vpsc_node vpsc_camera)
vpsc_integration_test(marker_backend LIBS vpsc_node vpsc_camera PARALLEL INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}/unit)
add_test(NAME vpsc_camera_capture.absent_device_is_a_clear_error
  COMMAND ${CMAKE_COMMAND} -DCOMMAND=$<TARGET_FILE:vpsc-camera-capture>\;--params\;${VPSC_TEST_DATA_DIR}/bad/camera_absent.yaml
          -DEXPECT_RC=1 -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/expect_exit.cmake)
set_tests_properties(vpsc_camera_capture.absent_device_is_a_clear_error PROPERTIES
  PASS_REGULAR_EXPRESSION "camera device '/dev/video_vpsc_absent' .*camera_absent.yaml.* cannot be opened: absent, busy or not permitted")
add_test(NAME vpsc_camera_sim.wrong_aspect_ratio_names_the_key
  COMMAND ${CMAKE_COMMAND} -DCOMMAND=$<TARGET_FILE:vpsc-camera-sim>\;--params\;${VPSC_TEST_DATA_DIR}/bad/camera_sim_bad_size.yaml
          -DEXPECT_RC=2 -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/expect_exit.cmake)
set_tests_properties(vpsc_camera_sim.wrong_aspect_ratio_names_the_key PROPERTIES
  PASS_REGULAR_EXPRESSION "camera_sim_bad_size.yaml: image_size: renderer image size: 640x480 is not the camera's 1280x720 scaled .*for width 640 the height would be 360")
add_test(NAME vpsc_camera_sim.bad_video_file_is_a_usage_error
  COMMAND ${CMAKE_COMMAND} -DCOMMAND=$<TARGET_FILE:vpsc-camera-sim>\;--params\;${VPSC_PARAMS_DIR}/nodes/camera-sim.yaml\;--video\;/tmp/vpsc-view.mkv
          -DEXPECT_RC=2 -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/expect_exit.cmake)
set_tests_properties(vpsc_camera_sim.bad_video_file_is_a_usage_error PROPERTIES
  PASS_REGULAR_EXPRESSION "--video: '/tmp/vpsc-view.mkv' must end in .mp4 or .avi")
add_test(NAME vpsc_camera_sim.video_folder_must_exist
  COMMAND ${CMAKE_COMMAND} -DCOMMAND=$<TARGET_FILE:vpsc-camera-sim>\;--params\;${VPSC_PARAMS_DIR}/nodes/camera-sim.yaml\;--video\;/nonexistent-vpsc/view.mp4
          -DEXPECT_RC=2 -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/expect_exit.cmake)
set_tests_properties(vpsc_camera_sim.video_folder_must_exist PROPERTIES
  PASS_REGULAR_EXPRESSION "--video: the folder '/nonexistent-vpsc' of '/nonexistent-vpsc/view.mp4' does not exist")
add_test(NAME vpsc_visibility.unknown_backend_names_the_key
  COMMAND ${CMAKE_COMMAND} -DCOMMAND=$<TARGET_FILE:vpsc-visibility>\;--params\;${VPSC_TEST_DATA_DIR}/bad/visibility_bad_backend.yaml
          -DEXPECT_RC=2 -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/expect_exit.cmake)
set_tests_properties(vpsc_visibility.unknown_backend_names_the_key PROPERTIES
  PASS_REGULAR_EXPRESSION "visibility_bad_backend.yaml: backend: expected 'ray_cast' .* or 'marker' .*, got 'lidar'")

# ---- Fuzzing: every parser of outside input, a bounded libFuzzer run each (a separate clang build) ----
add_test(NAME fuzz.bounded_run_of_every_parser
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run.sh --build-dir ${CMAKE_BINARY_DIR}/fuzz --seconds 30)
set_tests_properties(fuzz.bounded_run_of_every_parser PROPERTIES TIMEOUT 900 RUN_SERIAL TRUE SKIP_RETURN_CODE 77
  PASS_REGULAR_EXPRESSION "fuzz_mcap: 30 s, .* nothing found" FAIL_REGULAR_EXPRESSION "FOUND a problem|fails again")

# ---- The layers: the DDS-free cores (solver/) include and link nothing of the graph (components/) ----
add_test(NAME layers.solver_cores_do_not_depend_on_the_graph
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/check_layers.py ${CMAKE_SOURCE_DIR})
set_tests_properties(layers.solver_cores_do_not_depend_on_the_graph PROPERTIES LABELS unit
  PASS_REGULAR_EXPRESSION "depends on nothing of components/")

# ---- The fresh machine: the README's package list, and the skip check of launch-scripts/test.sh ----
add_test(NAME readme.package_list_is_what_setup_installs
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/check_readme_packages.py ${CMAKE_SOURCE_DIR}/README.md
          ${CMAKE_SOURCE_DIR}/launch-scripts/setup.sh)
set_tests_properties(readme.package_list_is_what_setup_installs PROPERTIES
  PASS_REGULAR_EXPRESSION "readme packages: [0-9]+ listed, as setup.sh installs")
# A skip that tests/allowed-skips.txt allows passes; any other fails the run (exit 1, naming the test).
add_test(NAME test_sh.a_skip_the_machine_does_not_forbid_fails_the_run
  COMMAND ${CMAKE_COMMAND} -DCOMMAND=python3\;${CMAKE_CURRENT_SOURCE_DIR}/tools/ctest_skips.py\;${VPSC_TEST_DATA_DIR}/junit/skips.xml\;--allow-file\;${CMAKE_CURRENT_SOURCE_DIR}/allowed-skips.txt
          -DEXPECT_RC=1 -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/expect_exit.cmake)
# (Exit 1 with only the MCAP reader's skip named as not allowed; the two-host skip allowed.)
set_tests_properties(test_sh.a_skip_the_machine_does_not_forbid_fails_the_run PROPERTIES
  PASS_REGULAR_EXPRESSION "FAILED: vpsc_bag.reference_reader_decodes_the_session should have run"
  FAIL_REGULAR_EXPRESSION "veth pair  \\[NOT ALLOWED|FAILED: two_hosts")

# ---- Another vendor's DDS reads the graph: a Fast DDS 2.9 subscriber generated from idl/ by fastddsgen ----
find_package(fastcdr CONFIG QUIET)
find_package(fastrtps CONFIG QUIET)
find_program(VPSC_FASTDDSGEN fastddsgen)
if(fastrtps_FOUND AND fastcdr_FOUND AND VPSC_FASTDDSGEN)
  set(fastdds_gen ${CMAKE_CURRENT_BINARY_DIR}/fastdds)
  set(fastdds_sources ${fastdds_gen}/vpsc_msgs.cxx ${fastdds_gen}/vpsc_msgsPubSubTypes.cxx)
  # fastddsgen is the check that matters to other vendors: it refuses IDL 4 keywords as identifiers.
  add_custom_command(OUTPUT ${fastdds_sources} ${fastdds_gen}/vpsc_msgs.h ${fastdds_gen}/vpsc_msgsPubSubTypes.h
    COMMAND ${CMAKE_COMMAND} -E make_directory ${fastdds_gen}
    COMMAND ${VPSC_FASTDDSGEN} -replace -d ${fastdds_gen} ${CMAKE_SOURCE_DIR}/idl/vpsc_msgs.idl
    DEPENDS ${CMAKE_SOURCE_DIR}/idl/vpsc_msgs.idl
    COMMENT "fastddsgen: Fast DDS types from idl/vpsc_msgs.idl")
  set_source_files_properties(${fastdds_sources} PROPERTIES COMPILE_OPTIONS "-w")  # generated code
  add_executable(vpsc-fastdds-listener interop/fastdds_listener.cpp ${fastdds_sources})
  target_include_directories(vpsc-fastdds-listener PRIVATE ${fastdds_gen})
  target_link_libraries(vpsc-fastdds-listener PRIVATE fastrtps fastcdr)
  add_test(NAME interop.fastdds_subscriber_decodes_the_graphs_joint_commands_and_status
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/fastdds_interop.sh ${CMAKE_BINARY_DIR}
            $<TARGET_FILE:vpsc-fastdds-listener> 190)
else()
  # Not silently absent: a skip that launch-scripts/test.sh reports and fails on (setup.sh installs these).
  add_test(NAME interop.fastdds_subscriber_decodes_the_graphs_joint_commands_and_status
    COMMAND sh -c "echo 'fastdds_interop: skipped: Fast DDS not found at configure time (Debian: fastddsgen libfastrtps-dev libfastcdr-dev; launch-scripts/setup.sh installs them, then re-run cmake)'; exit 77")
endif()
set_tests_properties(interop.fastdds_subscriber_decodes_the_graphs_joint_commands_and_status PROPERTIES
  TIMEOUT 240 RUN_SERIAL TRUE LABELS integration SKIP_RETURN_CODE 77
  PASS_REGULAR_EXPRESSION "fastdds_interop: a Fast DDS subscriber built from idl/ decoded the graph's values")
