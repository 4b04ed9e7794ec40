# Command-line tests (label cli): one program run with arguments, its exit status and its output checked.
# vpsc_cli_test: tests/CMakeLists.txt.
set(VPSC_BAGS ${VPSC_TEST_DATA_DIR}/bags)

# vpsc-kin is a user-facing tool: check its output and its errors from the command line.
vpsc_cli_test(vpsc_kin.fk_matches_fact_sheet
  COMMAND $<TARGET_FILE:vpsc-kin> fk ${VPSC_PARAMS_DIR}/robots/ur5.urdf base_link tool0 0.3 -1.2 1.1 -0.9 1.4 0.5
  PASS "position_m 0\\.601543 0\\.314974 0\\.541541\nquaternion_xyzw 0\\.165358 0\\.240921 0\\.894953 0\\.337155")
vpsc_cli_test(vpsc_kin.wrong_joint_count_is_an_error
  COMMAND $<TARGET_FILE:vpsc-kin> fk ${VPSC_PARAMS_DIR}/robots/ur5.urdf base_link tool0 0.1 0.2
  PASS "has 6 movable joints .*got 2 joint values")
vpsc_cli_test(vpsc_kin.unknown_link_is_an_error
  COMMAND $<TARGET_FILE:vpsc-kin> fk ${VPSC_PARAMS_DIR}/robots/ur5.urdf base_link no_such_link 0 0 0 0 0 0
  PASS "ur5\\.urdf: unknown link 'no_such_link'; the URDF has: .*tool0")
vpsc_cli_test(vpsc_kin.info_lists_chain_and_capsules
  COMMAND $<TARGET_FILE:vpsc-kin> info ${VPSC_PARAMS_DIR}/robots/jaco7.urdf
  PASS "chain root -> j2s7s300_end_effector, 7 movable joints, 9 capsules.*j2s7s300_joint_1 +continuous +-inf +inf +0\\.6283.*j2s7s300_hand +body 7")
# The shipped robot-pair files start collision-free in the shipped scene (vpsc-kin pair exits 1 otherwise).
foreach(pair ur5_sawyer jaco7_pair)
  vpsc_cli_test(vpsc_kin.${pair}_starts_collision_free
    COMMAND $<TARGET_FILE:vpsc-kin> pair ${VPSC_PARAMS_DIR}/pairs/${pair}.yaml ${VPSC_PARAMS_DIR}/scenes/tabletop_occluder.yaml
    PASS "checked: [0-9]+ arm-arm/self pairs, [0-9]+ arm-scene pairs.*start configuration: arm-arm 0\\.[0-9]+ m"
    FAIL "IN COLLISION")
endforeach()

# The solver benchmark is not a test, but its pipeline is: a short run must complete with no limit violation
# and no collision (--check), and its goal-file reader must refuse bad files clearly. Timings are not checked.
if(VPSC_BUILD_BENCHMARKS)
  vpsc_cli_test(bench_solver.short_sweep_is_safe
    COMMAND $<TARGET_FILE:vpsc-bench-solver> --duration 3 --no-scale --check
    PASS "safety: 0 updates with a limit violation or a collision")
  vpsc_cli_test(bench_solver.reads_goal_csv
    COMMAND $<TARGET_FILE:vpsc-bench-solver> --pair ${VPSC_PARAMS_DIR}/pairs/ur5_sawyer.yaml
            --goals ${VPSC_TEST_DATA_DIR}/goals_example.csv --no-scale --check
    PASS "goals_example.csv.*\nur5_sawyer .*safety: 0 updates")
  vpsc_cli_test(bench_solver.rejects_unnormalised_goal
    COMMAND $<TARGET_FILE:vpsc-bench-solver> --pair ${VPSC_PARAMS_DIR}/pairs/ur5_sawyer.yaml
            --goals ${VPSC_TEST_DATA_DIR}/bad/goals_unnormalised.csv
    PASS "goals_unnormalised.csv:3: quaternion .* unit norm within 1e-3, got norm 2")
  vpsc_cli_test(bench_solver.goals_need_a_pair
    COMMAND $<TARGET_FILE:vpsc-bench-solver> --goals ${VPSC_TEST_DATA_DIR}/goals_example.csv
    PASS "--goals needs --pair")
endif()

# The task scenes really demand their stated viewpoint: few free viewpoints see the end effector, and those
# that do are around the expected direction (vpsc-scene-check exits 3 otherwise).
vpsc_cli_test(scene_check.scenes_demand_their_viewpoint
  COMMAND $<TARGET_FILE:vpsc-scene-check> --samples 500 --max-fraction 0.35
  PASS "refrigerator +ur5_sawyer.*light_bulb +jaco7_pair.*box +jaco7_pair"
  FAIL "check failed")
vpsc_cli_test(scene_check.unknown_option_is_an_error
  COMMAND $<TARGET_FILE:vpsc-scene-check> --sample 5
  PASS "unknown option '--sample'")

# A small Table I evaluation: the closed loop produces clear views and never a collision (--check).
vpsc_cli_test(eval_occlusion.small_run_finds_views_without_collisions
  COMMAND $<TARGET_FILE:vpsc-eval-occlusion> --trials 6 --methods vsms,adc --check
  TIMEOUT 600 PASS "jaco7_pair / box.*vsms +[1-6]/6" FAIL "check failed")
# The closed loop through the camera: rendered frames, the ArUco marker backend's verdict to the arbiter.
vpsc_cli_test(eval_occlusion.marker_backend_on_rendered_images_finds_clear_views
  COMMAND $<TARGET_FILE:vpsc-eval-occlusion> --trials 3 --methods vsms --visibility marker
          --check --min-success 0.66
  TIMEOUT 600 PASS "jaco7_pair / box.*marker backend on [0-9]+ rendered frames" FAIL "check failed")
vpsc_cli_test(eval_occlusion.bad_method_is_an_error
  COMMAND $<TARGET_FILE:vpsc-eval-occlusion> --methods vsm
  PASS "--methods: unknown value 'vsm'; valid: vsms, adc, vsms-no-distance, vsms-paper")

# The evaluation is deterministic: the same seed gives the same CSV, whatever the thread count.
set(VPSC_EVAL_DET_DIR ${VPSC_TESTS_BINARY_DIR}/eval_determinism)
file(MAKE_DIRECTORY ${VPSC_EVAL_DET_DIR})
vpsc_cli_test(eval_occlusion.determinism_one_thread
  COMMAND $<TARGET_FILE:vpsc-eval-occlusion> --trials 4 --pairs jaco7_pair --scenes box --methods vsms,adc
          --seed 7 --threads 1 --out ${VPSC_EVAL_DET_DIR}/one_thread.csv
  PROPERTIES FIXTURES_SETUP eval_determinism)
vpsc_cli_test(eval_occlusion.determinism_two_threads
  COMMAND $<TARGET_FILE:vpsc-eval-occlusion> --trials 4 --pairs jaco7_pair --scenes box --methods vsms,adc
          --seed 7 --threads 2 --out ${VPSC_EVAL_DET_DIR}/two_threads.csv
  PROPERTIES FIXTURES_SETUP eval_determinism)
vpsc_cli_test(eval_occlusion.same_seed_same_results
  COMMAND ${CMAKE_COMMAND} -E compare_files ${VPSC_EVAL_DET_DIR}/one_thread.csv ${VPSC_EVAL_DET_DIR}/two_threads.csv
  PROPERTIES FIXTURES_REQUIRED eval_determinism)
# ... and a selection (--only, other scenes listed too) reruns exactly those trials, with the same starts.
vpsc_cli_test(eval_occlusion.selection_runs_the_same_trials
  COMMAND $<TARGET_FILE:vpsc-eval-occlusion> --trials 4 --pairs jaco7_pair --scenes light_bulb,box
          --methods vsms,adc --seed 7 --only 3,1 --out ${VPSC_EVAL_DET_DIR}/selection.csv
  PROPERTIES FIXTURES_SETUP eval_determinism)
vpsc_cli_test(eval_occlusion.selection_matches_the_full_run
  COMMAND ${CMAKE_COMMAND} -DFULL=${VPSC_EVAL_DET_DIR}/one_thread.csv
          -DSUBSET=${VPSC_EVAL_DET_DIR}/selection.csv -DFILTER=,box, -P ${VPSC_TESTS_DIR}/cmake/compare_csv_rows.cmake
  PROPERTIES FIXTURES_REQUIRED eval_determinism)
vpsc_cli_test(eval_occlusion.selection_beyond_trials_is_an_error
  COMMAND $<TARGET_FILE:vpsc-eval-occlusion> --trials 4 --only 4
  PASS "--only: trial 4 is not below --trials 4")

# Each program on an option table (solver/base/include/vpsc/cli.hpp): --help lists every option of it (exit 0),
# and a bad value is refused (exit 2) naming the option and what is valid. (FAIL: with a PASS regex ctest
# ignores the exit status, so expect_exit.cmake's own verdict on it is matched.)
#   vpsc_option_table_test(PREFIX TARGET HELP_REGEX BAD_REGEX BAD_ARGUMENT...)
function(vpsc_option_table_test prefix target help_regex bad_regex)
  vpsc_cli_test(${prefix}.help_lists_every_option COMMAND $<TARGET_FILE:${target}> --help EXPECT_EXIT 0
    PASS "${help_regex}" FAIL "exit status [0-9]+, expected")
  vpsc_cli_test(${prefix}.bad_value_is_refused COMMAND $<TARGET_FILE:${target}> ${ARGN} EXPECT_EXIT 2
    PASS "${bad_regex}" FAIL "exit status [0-9]+, expected")
endfunction()
vpsc_option_table_test(vpsc_bag vpsc-bag
  "^usage: vpsc-bag COMMAND .*\n  -o, --output FILE +the MCAP file.*\n  --topics T1,T2 .*\n  --all .*\n  --duration S .*\n  --flush-interval S .*\n  --batch-ms MS .*\n  --quiet .*usage: vpsc-bag info FILE.*\n  FILE .*usage: vpsc-bag play FILE .*\n  FILE .*\n  --rate R .*\n  --fast .*\n  --loop .*\n  --topics T1,T2 .*\n  --start S .*\n  --delay S .*\n  --lockstep COMPONENT .*\n  --step-timeout S .*usage: vpsc-bag export FILE .*\n  FILE .*\n  --topic T .*\n  --csv .*\n  -o, --output OUT .*usage: vpsc-bag compare EXPECTED ACTUAL .*\n  EXPECTED .*\n  ACTUAL .*\n  --topic T .*\n  --match F1,F2 .*\n  --ignore P1,P2 .*\n  --tolerance X .*\n  --allow-unmatched N "
  "play: --rate: expected a number in \\[0.01, 1000\\], got '0'" play ${VPSC_BAGS}/small.mcap --rate 0)
vpsc_option_table_test(vpsc_input_send vpsc-input-send
  "^usage: vpsc-input-send --to HOST:PORT \\(--scenario FILE \\| --csv FILE\\) .*\n  --to HOST:PORT .*\n  --scenario FILE .*\n  --csv FILE .*\n  --speed X .*\n  --loop .*\n  --start-sequence N .*\\[0, 4294967295\\]"
  "--start-sequence: expected a whole number in \\[0, 4294967295\\], got '-1'"
  --to 127.0.0.1:9 --csv ${VPSC_TEST_DATA_DIR}/goals_example.csv --start-sequence -1)
vpsc_option_table_test(vpsc_input_device vpsc-input-device
  "^usage: vpsc-input-device --device KIND --to HOST:PORT .*\n  --device KIND .*spacemouse,.*\n  --to HOST:PORT .*\n  --params FILE .*\n  --virtual-gamepad FILE .*\n  --start-sequence N .*\n  --duration S .*\n  --stats .*\n  --check "
  "--device: unknown value 'joystick'; valid: spacemouse, gamepad" --device joystick --to 127.0.0.1:9)
vpsc_option_table_test(scene_check vpsc-scene-check
  "^usage: vpsc-scene-check \\[COMMAND\\] .*usage: vpsc-scene-check check .*\n  --scenes S1,S2 .*\n  --pairs P1,P2 .*\n  --samples N .*\n  --radii R1,R2 .*\n  --max-fraction F .*usage: vpsc-scene-check solve .*\n  --pair FILE .*\n  --scene FILE .*\n  --params FILE .*\n  --start Q1,Q2,... .*\n  --goal X,Y,Z,ROLL,PITCH,YAW "
  "solve: --goal: expected 6 comma-separated numbers \\(X,Y,Z,ROLL,PITCH,YAW\\), got 3: '1,2,3'"
  solve --pair p.yaml --scene s.yaml --goal 1,2,3)
vpsc_option_table_test(vpsc_kin vpsc-kin
  "^usage: vpsc-kin COMMAND .*usage: vpsc-kin fk URDF BASE_LINK TIP_LINK \\[Q...\\].*\n  URDF .*\n  BASE_LINK .*\n  TIP_LINK .*\n  Q... .*usage: vpsc-kin info URDF \\[BASE_LINK\\] \\[TIP_LINK\\].*usage: vpsc-kin pair PAIR \\[SCENE\\]"
  "fk: unknown option '--verbose' \\(valid: --help\\)" fk ur5.urdf base_link tool0 --verbose)
vpsc_option_table_test(safety_gate vpsc-safety-gate
  "^usage: vpsc-safety-gate .*\n  --params FILE .*\n  --pair FILE .*\n  --scene FILE .*\n  --send-reset .*\n  --by NAME .*\n  --timeout S .*\\[0.1, 600\\] s; default 5"
  "--timeout: expected a number in \\[0.1, 600\\] s, got '0'" --send-reset --timeout 0)
# The two modes' options do not mix (as before the table: exit 2, naming them).
vpsc_cli_test(safety_gate.reset_options_need_send_reset
  COMMAND $<TARGET_FILE:vpsc-safety-gate> --params gate.yaml --timeout 3 EXPECT_EXIT 2
  PASS "--by and --timeout go with --send-reset" FAIL "exit status [0-9]+, expected")
vpsc_cli_test(safety_gate.send_reset_refuses_gate_options
  COMMAND $<TARGET_FILE:vpsc-safety-gate> --send-reset --pair pair.yaml EXPECT_EXIT 2
  PASS "--pair and --scene are for the gate, not with --send-reset" FAIL "exit status [0-9]+, expected")
vpsc_cli_test(safety_gate.params_and_send_reset_exclude_each_other
  COMMAND $<TARGET_FILE:vpsc-safety-gate> --params gate.yaml --send-reset EXPECT_EXIT 2
  PASS "--params.*--send-reset" FAIL "exit status [0-9]+, expected")
vpsc_option_table_test(eval_occlusion vpsc-eval-occlusion
  "^usage: vpsc-eval-occlusion .*\n  --trials N .*default 500.*\n  --seed S .*\n  --scenes LIST .*\n  --pairs LIST .*\n  --methods LIST .*\n  --only LIST .*\n  --time-limit S .*\n  --threads N .*\n  --out FILE .*\n  --params-dir DIR .*\n  --check .*\n  --min-success F .*\n  --trace I .*\n  --visibility B "
  "--only: expected a whole number in \\[0, 99999\\], got 'x'" --trials 4 --only 1,x)
vpsc_option_table_test(vpsc_monitor vpsc-monitor
  "^usage: vpsc-monitor .*\n  --duration S .*\n  --until-done COMPONENT .*\n  --summary FILE .*\n  --quiet .*\n  --objectives .*\n  --deadline-ms D .*\n  --params FILE .*\n  --pair FILE .*\n  --scene FILE "
  "--deadline-ms: expected a number in \\[0.01, 10000\\] ms, got '0'" --params m.yaml --deadline-ms 0)
vpsc_option_table_test(vpsc_input_bridge vpsc-input-bridge
  "^usage: vpsc-input-bridge .*\n  --port N .*\[0, 65535\].*\n  --params FILE "
  "--port: expected a whole number in \\[0, 65535\\], got '70000'" --params b.yaml --port 70000)
vpsc_option_table_test(vpsc_operator_sim vpsc-operator-sim
  "^usage: vpsc-operator-sim .*\n  --start-timeout S .*\n  --wait-for-camera .*\n  --speed X .*\n  --loop .*\n  --params SCENARIO.yaml "
  "--speed: expected a number in \\[0.01, 100\\], got '0'" --params s.yaml --speed 0)
if(VPSC_BUILD_BENCHMARKS)
  vpsc_option_table_test(bench_solver vpsc-bench-solver
    "^usage: vpsc-bench-solver .*\n  --pair FILE .*\n  --scene FILE .*\n  --params FILE .*\n  --goals FILE .*\n  --duration S .*\\(0, 3600\\] s.*\n  --slowdown K .*\n  --out FILE .*\n  --no-scale .*\n  --check "
    "--duration: expected a number in \\(0, 3600\\] s, got '0'" --duration 0)
  vpsc_option_table_test(vpsc_bench_camera vpsc-bench-camera
    "^usage: vpsc-bench-camera .*\n  --frames N .*\n  --seconds S .*\n  --params-dir DIR .*\n  --bin-dir DIR "
    "--frames: expected a whole number in \\[10, 100000\\], got '5'" --frames 5)
  vpsc_option_table_test(vpsc_bench_latency vpsc-bench-latency
    "^usage: vpsc-bench-latency .*\n  --samples N .*\n  --rate HZ .*\n  --pings N .*\n  --domain N .*\n  --bridge-port N .*\n  --packets-csv FILE .*\n  --duration S .*\n  --params-dir DIR .*\n  --bin-dir DIR .*\n  --log-dir DIR .*\n  --record FILE .*\n  --record-batch-ms MS .*\n  --security DIR .*\n  --echo .*\n  SENDER\\.\\.\\. "
    "--record-batch-ms: expected a number in \\[0, 1000\\] ms, got '1e4'" --record-batch-ms 1e4)
  # The sender mode's options go together, and with nothing of the probe's (exit 2 before any process starts).
  vpsc_cli_test(vpsc_bench_latency.sender_needs_a_bridge_port
    COMMAND $<TARGET_FILE:vpsc-bench-latency> -- /bin/true EXPECT_EXIT 2
    PASS "SENDER needs --bridge-port N" FAIL "exit status [0-9]+, expected")
  vpsc_cli_test(vpsc_bench_latency.bridge_port_needs_a_sender
    COMMAND $<TARGET_FILE:vpsc-bench-latency> --bridge-port 18931 EXPECT_EXIT 2
    PASS "--bridge-port goes with a SENDER command after --" FAIL "exit status [0-9]+, expected")
  vpsc_cli_test(vpsc_bench_latency.sender_refuses_the_probes_samples
    COMMAND $<TARGET_FILE:vpsc-bench-latency> --bridge-port 18931 --samples 100 -- /bin/true EXPECT_EXIT 2
    PASS "--samples is for the probe's own input" FAIL "exit status [0-9]+, expected")
  vpsc_cli_test(vpsc_bench_latency.sender_must_be_a_program
    COMMAND $<TARGET_FILE:vpsc-bench-latency> --bridge-port 18931 -- no-such-sender-program EXPECT_EXIT 2
    PASS "SENDER: no program 'no-such-sender-program' in PATH" FAIL "exit status [0-9]+, expected")
  vpsc_option_table_test(vpsc_bench_record vpsc-bench-record
    "^usage: vpsc-bench-record .*\n  --seconds S .*\n  --size SIZE .*one of:[ \n]+small, large.*\n  --bin-dir DIR .*\n  --keep FILE "
    "--size: unknown value 'huge'; valid: small, large" --size huge)
  vpsc_option_table_test(vpsc_bench_foxglove vpsc-bench-foxglove
    "^usage: vpsc-bench-foxglove .*\n  --duration S .*\n  --settle S .*\n  --clients N .*\n  --subscribe WHAT .*\n  --layout FILE .*\n  --subprotocol NAME .*\n  --attach URL .*\n  --bridge-pid PID .*\n  --port PORT .*\n  --domain N .*\n  --params-dir DIR .*\n  --bin-dir DIR .*\n  --log-dir DIR .*\n  --yaml FILE "
    "--subscribe: unknown value 'some'; valid: all, layout" --subscribe some)
endif()

# Every executable of the graph answers --help with its usage (exit 0).
foreach(component robot-sim solver arbiter visibility input-mapper operator-sim monitor bench-latency bag
        input-bridge input-send input-device camera-capture camera-sim console)
  vpsc_cli_test(help.vpsc-${component}
    COMMAND $<TARGET_FILE:vpsc-${component}> --help
    PASS "usage: vpsc-${component} ")
endforeach()

# ---- Recording and replay (vpsc-bag, MCAP) ----
# Bad files: a clear error (exit 3) naming the offset, from every command that reads; play refuses before
# it creates any DDS entity.
foreach(case "not_mcap;offset 0: not an MCAP file" "truncated;truncated Chunk record"
             "bad_chunk_crc;Chunk CRC mismatch" "unknown_opcode;opcode 0x42"
             "channel_without_schema;refers to schema 99")
  list(GET case 0 file)
  list(GET case 1 expected)
  foreach(command info play)
    vpsc_cli_test(vpsc_bag.${command}_refuses_${file}
      COMMAND $<TARGET_FILE:vpsc-bag> ${command} ${VPSC_BAGS}/corrupt/${file}.mcap
      EXPECT_EXIT 3 PASS "${expected}")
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
  vpsc_cli_test(vpsc_bag.${name}_refuses_a_directory
    COMMAND $<TARGET_FILE:vpsc-bag> ${case}
    EXPECT_EXIT 3 PASS "bad recording: .*/bags/corrupt: a directory, not an MCAP file")
endforeach()
# A message that does not decode against its schema (corrupt/undecodable.mcap: every record and CRC right):
# info, a diagnostic, reports it per topic with the first error and exits 0; play refuses the whole file and
# export the topic (exit 3).
vpsc_cli_test(vpsc_bag.info_counts_the_messages_that_do_not_decode
  COMMAND $<TARGET_FILE:vpsc-bag> info ${VPSC_BAGS}/corrupt/undecodable.mcap
  EXPECT_EXIT 0 PASS
  "decoding: +1 of [0-9]+ messages do not decode against their schema.*\n    vpsc/joint_states: 1 of [0-9]+ do not decode; first: [^\n]*message [0-9]+ on 'vpsc/joint_states' .*field 'arm': string length of 4294967295 exceeds its bound")
vpsc_cli_test(vpsc_bag.info_says_every_message_decodes
  COMMAND $<TARGET_FILE:vpsc-bag> info ${VPSC_BAGS}/small.mcap
  PASS "decoding: +all [0-9]+ messages decode against their schemas")
foreach(case "play;play" "export;export;--topic;vpsc/joint_states;--csv")
  list(POP_FRONT case name)
  list(INSERT case 1 ${VPSC_BAGS}/corrupt/undecodable.mcap)
  vpsc_cli_test(vpsc_bag.${name}_refuses_a_message_that_does_not_decode
    COMMAND $<TARGET_FILE:vpsc-bag> ${case}
    EXPECT_EXIT 3 PASS "message [0-9]+ on 'vpsc/joint_states' .*does not decode as vpsc_msgs::JointState")
endforeach()
# --start past the last message: refused before any DDS entity (with --loop it used to spin a core forever).
vpsc_cli_test(vpsc_bag.play_start_past_the_end_is_refused
  COMMAND $<TARGET_FILE:vpsc-bag> play ${VPSC_BAGS}/small.mcap --loop --start 100
  EXPECT_EXIT 2 TIMEOUT 30
  PASS "--start 100.000 s is past the last message: the messages to play span 0.[0-9]+ s of .*small.mcap")
vpsc_cli_test(vpsc_bag.info_reads_an_interrupted_recording
  COMMAND $<TARGET_FILE:vpsc-bag> info ${VPSC_BAGS}/corrupt/interrupted.mcap
  PASS "summary: +none: the recording was interrupted.*vpsc/joint_states +[1-9]")
vpsc_cli_test(vpsc_bag.info_lists_topics_types_counts
  COMMAND $<TARGET_FILE:vpsc-bag> info ${VPSC_BAGS}/box_session.mcap
  PASS "summary: +yes.*vpsc/joint_states +[0-9]+ msgs +[0-9.]+ Hz +[0-9]+ B  vpsc_msgs::JointState  best_effort/volatile")
vpsc_cli_test(vpsc_bag.export_csv_has_decoded_columns
  COMMAND $<TARGET_FILE:vpsc-bag> export ${VPSC_BAGS}/box_session.mcap --topic vpsc/joint_commands --csv
  PASS "^log_time_ns,publish_time_ns,arm,header\\.stamp\\.sec,header\\.stamp\\.nanosec,header\\.frame_id,name\\[0\\],.*position\\[0\\].*\n[0-9]+,[0-9]+,(manipulator|camera_arm),")
vpsc_cli_test(vpsc_bag.export_unknown_topic_is_an_error
  COMMAND $<TARGET_FILE:vpsc-bag> export ${VPSC_BAGS}/box_session.mcap --topic vpsc/nope --csv
  PASS "'vpsc/nope' is not in .*box_session.mcap; it has: .*vpsc/joint_states")
vpsc_cli_test(vpsc_bag.export_into_a_directory_says_why_it_cannot
  COMMAND $<TARGET_FILE:vpsc-bag> export ${VPSC_BAGS}/small.mcap --topic vpsc/mode --csv -o ${VPSC_BAGS}/corrupt
  EXPECT_EXIT 1 PASS "export: cannot write .*/bags/corrupt: Is a directory")
vpsc_cli_test(vpsc_bag.compare_a_file_with_itself
  COMMAND $<TARGET_FILE:vpsc-bag> compare ${VPSC_BAGS}/box_session.mcap ${VPSC_BAGS}/box_session.mcap
          --topic vpsc/joint_states --match header.stamp.sec,header.stamp.nanosec,arm
  PASS "0 expected unmatched.*identical within tolerance")
# --allow-unmatched N (documented, but refused as an unknown option before the option table): the session's
# joint states matched to small.mcap's by arm and first joint (the two recordings share only their start
# configuration, at rest) leave exactly 674 expected samples unmatched -- allowed with N = 674, not with 673.
foreach(case "674;0;2 matched by 2 field.*, 674 expected unmatched.*identical within tolerance"
             "673;1;674 expected unmatched.*compare: DIFFERENT")
  list(GET case 0 allowed)
  list(GET case 1 rc)
  list(GET case 2 expected)
  vpsc_cli_test(vpsc_bag.compare_allows_${allowed}_unmatched_samples
    COMMAND $<TARGET_FILE:vpsc-bag> compare ${VPSC_BAGS}/box_session.mcap ${VPSC_BAGS}/small.mcap
            --topic vpsc/joint_states --match arm,position[0] --ignore header,name,position,velocity
            --allow-unmatched ${allowed}
    EXPECT_EXIT ${rc} PASS "${expected}" FAIL "exit status [0-9]+, expected")
endforeach()
# The reference TypeScript reader (tests/mcap-check) on the fixtures. box_session.mcap was recorded before the
# IDL's `component` members were renamed (its schemas say `component`); small.mcap after, and with it the
# project's IDL goes through Foxglove's parser whole.
vpsc_cli_test(vpsc_bag.reference_reader_decodes_the_session
  COMMAND ${VPSC_TESTS_DIR}/mcap-check/run.sh ${VPSC_BAGS}/box_session.mcap $<TARGET_FILE:vpsc-bag>
  PASS "mcap-check: OK" PROPERTIES SKIP_RETURN_CODE 77)
vpsc_cli_test(vpsc_bag.reference_reader_decodes_a_recording_and_the_project_idl
  COMMAND ${VPSC_TESTS_DIR}/mcap-check/run.sh ${VPSC_BAGS}/small.mcap $<TARGET_FILE:vpsc-bag>
          ${CMAKE_SOURCE_DIR}/idl/vpsc_msgs.idl
  PASS "mcap-check: OK" PROPERTIES SKIP_RETURN_CODE 77)

# ---- The launch scripts' arguments, refused before anything starts ----
# --domain: the same ranges as VPSC_DOMAIN_ID (0-232, 0-230 with --security). (--security takes a folder that
# exists; the check comes before its contents.)
foreach(case "graph;graph.sh;start;--run-dir;${VPSC_TESTS_BINARY_DIR}/domain-check"
             "solver_host;solver-host.sh;--self;127.0.0.1;--peer;127.0.0.2"
             "input_host;input-host.sh;--self;127.0.0.1;--peer;127.0.0.2")
  list(GET case 0 name)
  list(GET case 1 script)
  list(SUBLIST case 2 -1 args)
  vpsc_cli_test(launch_scripts.${name}_refuses_a_domain_beyond_232
    COMMAND ${CMAKE_SOURCE_DIR}/launch-scripts/${script} ${args} --domain 233
    TIMEOUT 60 PASS "--domain: expected a DDS domain id in \\[0, 232\\] \\(with --security \\[0, 230\\]\\), got '233'")
  vpsc_cli_test(launch_scripts.${name}_refuses_a_domain_beyond_230_with_security
    COMMAND ${CMAKE_SOURCE_DIR}/launch-scripts/${script} ${args} --domain 231 --security ${VPSC_TESTS_BINARY_DIR}
    TIMEOUT 60 PASS "--domain: expected a DDS domain id in \\[0, 230\\] with --security \\(DDS Security cannot use a higher domain, \\[0, 232\\] without\\), got '231'")
endforeach()
foreach(case "soak;--run-dir;${VPSC_TESTS_BINARY_DIR}/domain-check"
             "demo;--no-build;--run-dir;${VPSC_TESTS_BINARY_DIR}/domain-check")
  list(GET case 0 script)
  list(SUBLIST case 1 -1 args)
  vpsc_cli_test(launch_scripts.${script}_refuses_a_domain_beyond_232
    COMMAND ${CMAKE_SOURCE_DIR}/launch-scripts/${script}.sh ${args} --domain 233
    TIMEOUT 60 PASS "--domain: expected a DDS domain id in \\[0, 232\\] \\(with --security \\[0, 230\\]\\), got '233'")
endforeach()
# check_domain (launch-scripts/dds-domain.sh) itself: digits only, leading zeros in any number, the value in
# range (as VPSC_DOMAIN_ID in components/runtime/dds.cpp).
vpsc_cli_test(launch_scripts.check_domain_counts_the_value_not_the_digits
  COMMAND bash -c "die() { echo \"refused: $*\"; exit 1; }; source '${CMAKE_SOURCE_DIR}/launch-scripts/dds-domain.sh'; for d in 0 007 000 0000 0192 0000000232; do check_domain --domain \"$d\"; done; check_domain --domain 0230 on; for d in 0233 233 '' ' 7' +7 7x 0x10; do ( check_domain --domain \"$d\" ) >/dev/null && { echo \"accepted '$d'\"; exit 1; }; done; ( check_domain --domain 0231 on ) >/dev/null && exit 1; echo all-as-expected"
  TIMEOUT 60 PASS "^all-as-expected")
# The two-host scripts' --self check with an `ip` that writes line by line.
vpsc_cli_test(launch_scripts.own_address_accepted_even_when_ip_writes_line_by_line
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/two_hosts_address_check.sh
  PASS "two_hosts_address_check: the host's own address accepted, another refused")
# The soak's bounds (the run itself: tests/integration).
vpsc_cli_test(soak.bad_arguments_are_refused
  COMMAND ${CMAKE_SOURCE_DIR}/launch-scripts/soak.sh --duration 5
  PASS "--duration: at least 10 s, got 5")
vpsc_cli_test(soak.bad_ee_error_bound_is_refused
  COMMAND ${CMAKE_SOURCE_DIR}/launch-scripts/soak.sh --max-ee-error-mm-p95 20mm
  PASS "--max-ee-error-mm-p95: expected a non-negative number, got '20mm'")

# ---- The input PC's link (vpsc-input-send, vpsc-input-bridge) ----
vpsc_cli_test(vpsc_input_send.bad_csv_names_line_and_column
  COMMAND $<TARGET_FILE:vpsc-input-send> --to 127.0.0.1:9 --csv ${VPSC_TEST_DATA_DIR}/bad/input_bad_row.csv
  PASS "input_bad_row.csv:3: column right_qw: not a finite number: 'x'")
# Button bits 3-31 are reserved (the bridge refuses such packets): refused in the CSV, before anything is sent.
vpsc_cli_test(vpsc_input_send.reserved_button_bits_name_line_and_column
  COMMAND $<TARGET_FILE:vpsc-input-send> --to 127.0.0.1:9 --csv ${VPSC_TEST_DATA_DIR}/bad/input_reserved_buttons.csv
  PASS "input_reserved_buttons.csv:3: left_buttons must be a whole number 0-7: bits 3-31 are reserved \\(bit 0 clutch, 1 nudge, 2 exploration\\), got '8'")
vpsc_cli_test(vpsc_input_send.bad_address_is_a_usage_error
  COMMAND $<TARGET_FILE:vpsc-input-send> --to 127.0.0.1 --scenario ${VPSC_TEST_DATA_DIR}/scenarios/reach_right.yaml
  PASS "--to: expected HOST:PORT, got '127.0.0.1'")
# vpsc-input-device: its params and the virtual gamepad's script refused naming the file, the key or line and
# column, and what is valid; before any packet is sent.
set(VPSC_INPUT_DEVICE_DATA ${VPSC_TEST_DATA_DIR}/input-device)
vpsc_cli_test(vpsc_input_device.bad_button_names_the_file_and_key
  COMMAND $<TARGET_FILE:vpsc-input-device> --device gamepad --to 127.0.0.1:9
          --params ${VPSC_INPUT_DEVICE_DATA}/gamepad_bad_clutch.yaml EXPECT_EXIT 2
  PASS "gamepad_bad_clutch.yaml: buttons.clutch: unknown button 'rb'; valid: a, b, x, y, .*rightshoulder")
vpsc_cli_test(vpsc_input_device.params_of_another_device_are_refused
  COMMAND $<TARGET_FILE:vpsc-input-device> --device spacemouse --to 127.0.0.1:9
          --params ${CMAKE_SOURCE_DIR}/params/input-devices/gamepad.yaml EXPECT_EXIT 2
  PASS "gamepad.yaml: device: 'gamepad', but --device is 'spacemouse'")
vpsc_cli_test(vpsc_input_device.virtual_gamepad_needs_the_gamepad
  COMMAND $<TARGET_FILE:vpsc-input-device> --device spacemouse --to 127.0.0.1:9
          --virtual-gamepad ${VPSC_INPUT_DEVICE_DATA}/gamepad_drive.csv EXPECT_EXIT 2
  PASS "--virtual-gamepad goes with --device gamepad")
if(TARGET vpsc_gamepad_sdl)
  vpsc_cli_test(vpsc_input_device.bad_script_button_names_line_and_column
    COMMAND $<TARGET_FILE:vpsc-input-device> --device gamepad --to 127.0.0.1:9
            --virtual-gamepad ${VPSC_INPUT_DEVICE_DATA}/gamepad_bad_button.csv EXPECT_EXIT 2
    PASS "gamepad_bad_button.csv:3: column buttons: unknown button 'rb' \\(names joined by '\\+'\\); valid: a, b,")
  vpsc_cli_test(vpsc_input_device.bad_script_axis_names_line_and_column
    COMMAND $<TARGET_FILE:vpsc-input-device> --device gamepad --to 127.0.0.1:9
            --virtual-gamepad ${VPSC_INPUT_DEVICE_DATA}/gamepad_bad_axis.csv EXPECT_EXIT 2
    PASS "gamepad_bad_axis.csv:3: column lefttrigger: expected a number in \\[0, 1\\], got '-0.5'")
endif()
vpsc_cli_test(vpsc_input_bridge.bad_listen_address_names_the_file
  COMMAND $<TARGET_FILE:vpsc-input-bridge> --params ${VPSC_TEST_DATA_DIR}/bad/input_bridge_bad_address.yaml
  PASS "input_bridge_bad_address.yaml: listen address '10.0.0.300' is not an IPv4 address")

# ---- The camera and visibility nodes' params ----
vpsc_cli_test(vpsc_camera_capture.absent_device_is_a_clear_error
  COMMAND $<TARGET_FILE:vpsc-camera-capture> --params ${VPSC_TEST_DATA_DIR}/bad/camera_absent.yaml
  EXPECT_EXIT 1
  PASS "camera device '/dev/video_vpsc_absent' .*camera_absent.yaml.* cannot be opened: absent, busy or not permitted")
vpsc_cli_test(vpsc_camera_sim.wrong_aspect_ratio_names_the_key
  COMMAND $<TARGET_FILE:vpsc-camera-sim> --params ${VPSC_TEST_DATA_DIR}/bad/camera_sim_bad_size.yaml
  EXPECT_EXIT 2
  PASS "camera_sim_bad_size.yaml: image_size: renderer image size: 640x480 is not the camera's 1280x720 scaled .*for width 640 the height would be 360")
vpsc_cli_test(vpsc_camera_sim.bad_video_file_is_a_usage_error
  COMMAND $<TARGET_FILE:vpsc-camera-sim> --params ${VPSC_PARAMS_DIR}/nodes/camera-sim.yaml --video /tmp/vpsc-view.mkv
  EXPECT_EXIT 2 PASS "--video: '/tmp/vpsc-view.mkv' must end in .mp4 or .avi")
vpsc_cli_test(vpsc_camera_sim.video_folder_must_exist
  COMMAND $<TARGET_FILE:vpsc-camera-sim> --params ${VPSC_PARAMS_DIR}/nodes/camera-sim.yaml --video /nonexistent-vpsc/view.mp4
  EXPECT_EXIT 2 PASS "--video: the folder '/nonexistent-vpsc' of '/nonexistent-vpsc/view.mp4' does not exist")
vpsc_cli_test(vpsc_visibility.unknown_backend_names_the_key
  COMMAND $<TARGET_FILE:vpsc-visibility> --params ${VPSC_TEST_DATA_DIR}/bad/visibility_bad_backend.yaml
  EXPECT_EXIT 2 PASS "visibility_bad_backend.yaml: backend: expected 'ray_cast' .* or 'marker' .*, got 'lidar'")

# ---- The layers: the DDS-free cores (solver/) include and link nothing of the graph (components/) ----
vpsc_cli_test(layers.solver_cores_do_not_depend_on_the_graph
  COMMAND python3 ${VPSC_TESTS_DIR}/tools/check_layers.py ${CMAKE_SOURCE_DIR}
  PASS "depends on nothing of components/")

# ---- The fresh machine: the README's package list, and the skip check of launch-scripts/test.sh ----
vpsc_cli_test(readme.package_list_is_what_setup_installs
  COMMAND python3 ${VPSC_TESTS_DIR}/tools/check_readme_packages.py ${CMAKE_SOURCE_DIR}/README.md
          ${CMAKE_SOURCE_DIR}/launch-scripts/setup.sh
  PASS "readme packages: [0-9]+ listed, as setup.sh installs")

# ---- The docs: every relative link and #anchor resolves, no test counts; the README's and getting-started's
# commands are run (or, where a test cannot run them, checked) against this build ----
vpsc_cli_test(docs.links_resolve
  COMMAND python3 ${VPSC_TESTS_DIR}/tools/check_doc_links.py ${CMAKE_SOURCE_DIR}
  PASS "doc links: [0-9]+ links in [0-9]+ pages resolve; no test counts")
vpsc_cli_test(docs.links_check_refuses_rotted_links
  COMMAND python3 ${VPSC_TESTS_DIR}/tools/check_doc_links.py ${VPSC_TEST_DATA_DIR}/docs/broken_links
  EXPECT_EXIT 1
  PASS "test count \\('17 integration tests'\\).*link 'docs/missing.md': no file.*no heading with anchor '#no-such-heading' in README.md.*no heading with anchor '#gone' in docs/page.md.*doc links: 4 problem")
vpsc_integration_script(docs.commands_run PARALLEL
  COMMAND python3 ${VPSC_TESTS_DIR}/tools/check_doc_commands.py --source ${CMAKE_SOURCE_DIR} --build ${CMAKE_BINARY_DIR}
  TIMEOUT 900
  PASS "doc commands: [0-9]+ run, [0-9]+ checked in [0-9]+ pages")
vpsc_cli_test(docs.commands_check_refuses_rotted_commands
  COMMAND python3 ${VPSC_TESTS_DIR}/tools/check_doc_commands.py --source ${CMAKE_SOURCE_DIR} --build ${CMAKE_BINARY_DIR}
          --pages ${VPSC_TEST_DATA_DIR}/docs/broken_commands.md --required ${VPSC_TEST_DATA_DIR}/docs/broken_commands.md
  EXPECT_EXIT 1
  PASS "false\n  exit status 1.*did not print 'goodbye'.*without a doc-test mark.*is not what .ci/run runs.*does not offer --no-such-option.*no executable 'launch-scripts/no-such-script.sh'.*doc-test: rnu.*doc commands: 7 problem")
# A skip that tests/allowed-skips.txt allows passes; any other fails the run (exit 1, naming the test): exit 1
# with only the MCAP reader's skip named as not allowed, the two-host skip allowed.
vpsc_cli_test(test_sh.a_skip_the_machine_does_not_forbid_fails_the_run
  COMMAND python3 ${VPSC_TESTS_DIR}/tools/ctest_skips.py ${VPSC_TEST_DATA_DIR}/junit/skips.xml
          --allow-file ${VPSC_TESTS_DIR}/allowed-skips.txt
  EXPECT_EXIT 1
  PASS "FAILED: vpsc_bag.reference_reader_decodes_the_session should have run"
  FAIL "veth pair  \\[NOT ALLOWED|FAILED: two_hosts")

# ---- The test helpers themselves: EXPECT_EXIT fails a test on a wrong exit status even when PASS matches ----
# (WILL_FAIL: `true` exits 0, not 3; the output matches PASS; the test must still fail.)
vpsc_cli_test(expect_exit.a_wrong_exit_status_fails_even_when_the_output_matches
  COMMAND true EXPECT_EXIT 3 PASS "." PROPERTIES WILL_FAIL TRUE)

# ---- vpsc-kin links: every link's world pose, the independent FK the Foxglove checks compare transforms with ----
# The UR5's tool0 at the fact sheet's configuration (vpsc_kin.fk_matches_fact_sheet) is that pose raised by the
# pair's 5 cm mounting plate, in full precision (17 significant digits: a check at 1e-9 needs more than 6).
set(kin_links $<TARGET_FILE:vpsc-kin> links ${VPSC_PARAMS_DIR}/pairs/ur5_sawyer.yaml)
set(seven_more "[0-9][0-9][0-9][0-9][0-9][0-9][0-9]+")  # (ctest regexes have no {n,m})
vpsc_cli_test(vpsc_kin.links_tool0_is_the_fact_sheet_pose_on_the_pair_base
  COMMAND ${kin_links} manipulator 0.3 -1.2 1.1 -0.9 1.4 0.5 EXPECT_EXIT 0
  PASS "\\{\"frame\":\"manipulator/tool0\",\"position_m\":\\[0\\.60154328${seven_more},0\\.31497435${seven_more},0\\.59154106${seven_more}\\],\"orientation_xyzw\":\\[0\\.16535849${seven_more},0\\.24092092${seven_more},0\\.89495267${seven_more},0\\.33715483${seven_more}\\]\\}")
# Every link of the Sawyer's chain, the base at the pair's base pose, then the camera's optical frame.
vpsc_cli_test(vpsc_kin.links_lists_every_link_of_the_arm_and_the_camera_optical_frame
  COMMAND ${kin_links} camera_arm 0 0 0 0 0 0 0 EXPECT_EXIT 0
  PASS "\\{\"frame\":\"camera_arm/base\",\"position_m\":\\[0,-1,0\\.05[0-9]*\\],\"orientation_xyzw\":\\[0,0,0,1\\]\\}\n.*\"camera_arm/right_l0\".*\"camera_arm/right_l6\".*\"camera_arm/right_hand\".*\n\\{\"frame\":\"camera_optical\",[^\n]*\\}\n")
# --stdin: one configuration per line (blank lines skipped), each object with its index; the same numbers as Q.
vpsc_cli_test(vpsc_kin.links_reads_configurations_from_stdin
  COMMAND sh -c "printf '0 0 0 0 0 0\\n\\n0.3 -1.2 1.1 -0.9 1.4 0.5\\n' | \"$0\" \"$@\" --stdin" ${kin_links} manipulator
  EXPECT_EXIT 0
  PASS "\\{\"configuration\":0,\"frame\":\"manipulator/base_link\".*\\{\"configuration\":1,\"frame\":\"manipulator/tool0\",\"position_m\":\\[0\\.60154328${seven_more},")
vpsc_cli_test(vpsc_kin.links_wrong_joint_count_is_an_error
  COMMAND ${kin_links} manipulator 0.1 0.2 EXPECT_EXIT 1
  PASS "the manipulator \\(ur5\\) has 6 movable joints \\(shoulder_pan_joint .* wrist_3_joint\\), got 2 joint values")
vpsc_cli_test(vpsc_kin.links_non_finite_value_is_an_error
  COMMAND ${kin_links} manipulator 0 0 0 0 0 nan EXPECT_EXIT 1
  PASS "joint value 6 'nan' is not a finite number \\(rad\\)")
vpsc_cli_test(vpsc_kin.links_bad_stdin_line_is_named
  COMMAND sh -c "printf '0 0 0 0 0 0\\n0 0 0 0 0 x\\n' | \"$0\" \"$@\" --stdin" ${kin_links} manipulator
  EXPECT_EXIT 1 PASS "standard input line 2: joint value 6 'x' is not a finite number \\(rad\\)")
vpsc_cli_test(vpsc_kin.links_unknown_arm_is_refused
  COMMAND ${kin_links} gripper 0 EXPECT_EXIT 2 PASS "links: ARM: unknown value 'gripper'; valid: manipulator, camera_arm")
vpsc_cli_test(vpsc_kin.links_needs_q_or_stdin_not_both
  COMMAND ${kin_links} manipulator 0 0 0 0 0 0 --stdin EXPECT_EXIT 2
  PASS "links: give the joint values Q or --stdin, not both and not neither")
vpsc_cli_test(vpsc_kin.links_help_lists_its_arguments
  COMMAND $<TARGET_FILE:vpsc-kin> links --help EXPECT_EXIT 0
  PASS "usage: vpsc-kin links PAIR ARM \\[Q...\\] \\[--stdin\\]\n.*\n  PAIR .*\n  ARM .*one of: manipulator, camera_arm.*\n  Q... .*\n  --stdin ")

# ---- vpsc-bag --foxglove: recordings with the derived Foxglove channels (docs/recording-and-replay.md) ----
# Files are written under foxglove-bag/ in the tests' build folder, one name per test (they may run together).
set(VPSC_FOX_DIR ${VPSC_TESTS_BINARY_DIR}/foxglove-bag)
set(VPSC_FOX_PAIR ${CMAKE_SOURCE_DIR}/params/pairs/ur5_sawyer.yaml)
set(VPSC_FOX_SCENE ${CMAKE_SOURCE_DIR}/params/scenes/box.yaml)
set(VPSC_FOX_SESSION ${VPSC_BAGS}/box_session.mcap)
# The committed session exported: info lists the derived channels with messages (all but the camera image and
# the logs: the session has neither camera images nor component status), every message decodes against its
# schema, the metadata names the pair and the scene; and every topic of the session is in the export
# unchanged (the same count and bytes per topic, and the joint states and steps equal field by field).
vpsc_cli_test(vpsc_bag.export_foxglove_adds_the_derived_channels_and_keeps_every_message
  COMMAND bash -c "set -e; mkdir -p '${VPSC_FOX_DIR}'; out='${VPSC_FOX_DIR}/session_fox.mcap'; rm -f \"$out\"
    bag='$<TARGET_FILE:vpsc-bag>'
    \"$bag\" export --foxglove '${VPSC_FOX_SESSION}' \"$out\" --pair '${VPSC_FOX_PAIR}' --scene '${VPSC_FOX_SCENE}'
    \"$bag\" info '${VPSC_FOX_SESSION}' > \"$out.in.txt\"; \"$bag\" info \"$out\" > \"$out.out.txt\"
    per_topic() { awk '/^  vpsc\\// && $1 !~ /^vpsc\\/foxglove\\// {print $1, $2, $6}' \"$1\"; }
    diff <(per_topic \"$out.in.txt\") <(per_topic \"$out.out.txt\") || { echo 'a topic of the session changed'; exit 1; }
    for t in 'vpsc/joint_states arm' 'vpsc/steps component'; do set -- $t
      \"$bag\" compare '${VPSC_FOX_SESSION}' \"$out\" --topic $1 --match header.stamp.sec,header.stamp.nanosec,$2 | tail -1
    done
    cat \"$out.out.txt\""
  PASS "identical within tolerance\ncompare: identical within tolerance\n.*vpsc/foxglove/transforms +[1-9][0-9]* msgs.*  vpsc/foxglove/scene +1 msgs.*  vpsc/foxglove/arms +[1-9][0-9]* msgs.*  vpsc/foxglove/camera_frustum +1 msgs.*  vpsc/foxglove/visibility +[1-9][0-9]* msgs.*  vpsc/foxglove/viewpoint +[1-9][0-9]* msgs.*  vpsc/foxglove/camera/calibration +1 msgs.*  /robot_description +1 msgs +[0-9.]+ Hz +[0-9]+ B  std_msgs::msg::String\ndecoding: +all [0-9]+ messages decode against their schemas\nmetadata: +vpsc: pair=[^\n]*/params/pairs/ur5_sawyer.yaml, pair_name=ur5_sawyer, scene=[^\n]*/params/scenes/box.yaml, scene_name=box\n")
# A file exported (or recorded) with --foxglove names its pair and scene: exporting it again needs neither flag,
# and makes the derived channels again instead of adding a second set.
vpsc_cli_test(vpsc_bag.export_foxglove_again_takes_pair_and_scene_from_the_metadata
  COMMAND bash -c "set -e; mkdir -p '${VPSC_FOX_DIR}'; a='${VPSC_FOX_DIR}/again_a.mcap' b='${VPSC_FOX_DIR}/again_b.mcap'
    rm -f \"$a\" \"$b\"; bag='$<TARGET_FILE:vpsc-bag>'
    \"$bag\" export --foxglove '${VPSC_FOX_SESSION}' \"$a\" --pair '${VPSC_FOX_PAIR}' --scene '${VPSC_FOX_SCENE}' 2>/dev/null
    \"$bag\" export --foxglove \"$a\" \"$b\"
    \"$bag\" info \"$b\" > \"$b.txt\"
    [ \"$(grep -c '^  /robot_description ' \"$b.txt\")\" = 1 ] || { echo 'the derived channels twice'; exit 1; }
    diff <(\"$bag\" info \"$a\" | grep -v '^file:' | sort) <(grep -v '^file:' \"$b.txt\" | sort) && echo 'the same channels and counts'"
  PASS "derived channels of the input made again.*with pair 'ur5_sawyer' \\([^)]*/params/pairs/ur5_sawyer.yaml\\), scene 'box'.*the same channels and counts")
vpsc_cli_test(vpsc_bag.export_foxglove_force_replaces_an_existing_file
  COMMAND bash -c "set -e; mkdir -p '${VPSC_FOX_DIR}'; out='${VPSC_FOX_DIR}/force.mcap'; echo old > \"$out\"
    bag='$<TARGET_FILE:vpsc-bag>'
    \"$bag\" export --foxglove '${VPSC_BAGS}/small.mcap' \"$out\" --pair '${VPSC_FOX_PAIR}' --scene '${VPSC_FOX_SCENE}' --force
    \"$bag\" info \"$out\""
  PASS "summary: +yes.*  /robot_description +1 msgs")
# Refused, each naming the flag or the file (exit 2 before anything is written; a bad recording exit 3).
foreach(case
    "export_foxglove_needs_out;2;export: --foxglove needs OUT, the MCAP file to write;export;--foxglove;${VPSC_FOX_SESSION}"
    "export_foxglove_refuses_out_that_is_the_input;2;OUT '[^']*/bags/\\.\\./bags/small.mcap' is FILE '[^']*/small.mcap' itself;export;--foxglove;${VPSC_BAGS}/small.mcap;${VPSC_BAGS}/../bags/small.mcap;--force"
    "export_foxglove_refuses_an_existing_out;2;OUT '[^']*/small.mcap' exists. give --force to replace it;export;--foxglove;${VPSC_FOX_SESSION};${VPSC_BAGS}/small.mcap"
    "export_foxglove_refuses_a_directory_as_out;2;OUT '[^']*/bags/corrupt' is a directory;export;--foxglove;${VPSC_FOX_SESSION};${VPSC_BAGS}/corrupt;--force"
    "export_foxglove_force_never_replaces_a_device;2;OUT '/dev/null' exists and is not a regular file \\(a device, FIFO or socket\\);export;--foxglove;${VPSC_FOX_SESSION};/dev/null;--force"
    "export_foxglove_refuses_a_device_as_input;3;bad recording: /dev/zero: not a regular file \\(a FIFO, socket or device\\);export;--foxglove;/dev/zero;${VPSC_FOX_DIR}/not_written/never.mcap;--pair;${VPSC_FOX_PAIR};--scene;${VPSC_FOX_SCENE}"
    "export_foxglove_needs_pair_and_scene_without_metadata;2;--foxglove needs --pair FILE and --scene FILE: [^\n]*box_session.mcap has no 'vpsc' metadata to take them from \\(it was not recorded with --foxglove\\);export;--foxglove;${VPSC_FOX_SESSION};${VPSC_FOX_DIR}/not_written/never.mcap"
    "export_foxglove_needs_the_scene_too;2;--foxglove needs --scene FILE:;export;--foxglove;${VPSC_FOX_SESSION};${VPSC_FOX_DIR}/not_written/never.mcap;--pair;${VPSC_FOX_PAIR}"
    "export_foxglove_names_a_missing_pair_file;2;the robot-pair file \\(--pair\\): [^\n]*no_such_pair.yaml;export;--foxglove;${VPSC_FOX_SESSION};${VPSC_FOX_DIR}/not_written/never.mcap;--pair;${VPSC_FOX_DIR}/no_such_pair.yaml;--scene;${VPSC_FOX_SCENE}"
    "export_foxglove_names_a_bad_scene_file;2;the scene file \\(--scene\\): [^\n]*ur5_sawyer.yaml;export;--foxglove;${VPSC_FOX_SESSION};${VPSC_FOX_DIR}/not_written/never.mcap;--pair;${VPSC_FOX_PAIR};--scene;${VPSC_FOX_PAIR}"
    "export_foxglove_refuses_topic;2;export: --topic is for --csv. --foxglove writes the whole recording to OUT;export;--foxglove;${VPSC_FOX_SESSION};${VPSC_FOX_DIR}/not_written/never.mcap;--topic;vpsc/mode"
    "export_foxglove_refuses_csv_too;2;export: --csv and --foxglove exclude each other;export;--foxglove;--csv;${VPSC_FOX_SESSION};${VPSC_FOX_DIR}/not_written/never.mcap"
    "export_foxglove_refuses_a_file_that_is_not_mcap;3;bad recording: [^\n]*not_mcap.mcap: offset 0: not an MCAP file;export;--foxglove;${VPSC_BAGS}/corrupt/not_mcap.mcap;${VPSC_FOX_DIR}/not_written/never.mcap;--pair;${VPSC_FOX_PAIR};--scene;${VPSC_FOX_SCENE}"
    "export_foxglove_refuses_a_truncated_recording;3;bad recording: [^\n]*truncated.mcap: .*truncated Chunk record;export;--foxglove;${VPSC_BAGS}/corrupt/truncated.mcap;${VPSC_FOX_DIR}/not_written/never.mcap;--pair;${VPSC_FOX_PAIR};--scene;${VPSC_FOX_SCENE}"
    "export_foxglove_refuses_a_missing_recording;3;bad recording: [^\n]*no_such.mcap: cannot open;export;--foxglove;${VPSC_FOX_DIR}/no_such.mcap;${VPSC_FOX_DIR}/not_written/never.mcap;--pair;${VPSC_FOX_PAIR};--scene;${VPSC_FOX_SCENE}"
    "export_csv_refuses_a_second_argument;2;export: a second argument \\('[^']*never.mcap'\\) is the output of --foxglove. a CSV export writes to -o OUT;export;--csv;${VPSC_FOX_SESSION};${VPSC_FOX_DIR}/not_written/never.mcap;--topic;vpsc/mode"
    "export_csv_still_needs_a_topic;2;export: --csv needs --topic T;export;--csv;${VPSC_FOX_SESSION}"
    "export_csv_refuses_foxglove_flags;2;export: --pair, --scene and --force are for --foxglove, not --csv;export;--csv;${VPSC_FOX_SESSION};--topic;vpsc/mode;--pair;${VPSC_FOX_PAIR}"
    "record_foxglove_needs_the_pair;2;record: --foxglove needs --pair FILE: the graph's robot-pair file;record;--foxglove;--scene;${VPSC_FOX_SCENE};--duration;1;-o;${VPSC_FOX_DIR}/not_written/never.mcap"
    "record_foxglove_needs_the_scene;2;record: --foxglove needs --scene FILE: the graph's scene file;record;--foxglove;--pair;${VPSC_FOX_PAIR};--duration;1;-o;${VPSC_FOX_DIR}/not_written/never.mcap"
    "record_pair_without_foxglove_is_refused;2;record: --pair is for --foxglove;record;--pair;${VPSC_FOX_PAIR};--duration;1;-o;${VPSC_FOX_DIR}/not_written/never.mcap"
    "record_foxglove_names_a_missing_pair_file;2;the robot-pair file \\(--pair\\): [^\n]*no_such_pair.yaml;record;--foxglove;--pair;${VPSC_FOX_DIR}/no_such_pair.yaml;--scene;${VPSC_FOX_SCENE};--duration;1;-o;${VPSC_FOX_DIR}/not_written/never.mcap")
  list(POP_FRONT case name rc expected)
  vpsc_cli_test(vpsc_bag.${name}
    COMMAND $<TARGET_FILE:vpsc-bag> ${case}
    EXPECT_EXIT ${rc} PASS "${expected}" TIMEOUT 30
    PROPERTIES ENVIRONMENT "VPSC_DOMAIN_ID=198;CYCLONEDDS_URI=file://${CMAKE_SOURCE_DIR}/params/dds/loopback.xml")
endforeach()
# The metadata's pair and scene are files on this machine: when the pair file is gone, or now holds another
# pair, exporting without --pair says so and names the file (a copy of params/ made, exported, then changed).
vpsc_cli_test(vpsc_bag.export_foxglove_names_a_stored_pair_that_is_gone_or_changed
  COMMAND bash -c "mkdir -p '${VPSC_FOX_DIR}'; d='${VPSC_FOX_DIR}/stored'; rm -rf \"$d\" \"$d-moved\"; mkdir -p \"$d\"
    cp -r '${CMAKE_SOURCE_DIR}/params/pairs' '${CMAKE_SOURCE_DIR}/params/robots' '${CMAKE_SOURCE_DIR}/params/scenes' \"$d/\"
    bag='$<TARGET_FILE:vpsc-bag>'; rec=\"${VPSC_FOX_DIR}/stored.mcap\"; rm -f \"$rec\"
    \"$bag\" export --foxglove '${VPSC_BAGS}/small.mcap' \"$rec\" --pair \"$d/pairs/ur5_sawyer.yaml\" --scene \"$d/scenes/box.yaml\" 2>/dev/null || exit 1
    sed -i 's/^name: ur5_sawyer/name: renamed_pair/' \"$d/pairs/ur5_sawyer.yaml\"
    \"$bag\" export --foxglove \"$rec\" \"${VPSC_FOX_DIR}/not_written/never.mcap\" 2>&1 | grep ERROR; echo \"status \${PIPESTATUS[0]}\"
    mv \"$d\" \"$d-moved\"
    \"$bag\" export --foxglove \"$rec\" \"${VPSC_FOX_DIR}/not_written/never.mcap\" 2>&1 | grep ERROR; echo \"status \${PIPESTATUS[0]}\"
    \"$bag\" export --foxglove \"$rec\" \"${VPSC_FOX_DIR}/stored_again.mcap\" --pair '${VPSC_FOX_PAIR}' --scene '${VPSC_FOX_SCENE}' --force 2>&1 | grep -o 'foxglove: [0-9]* derived messages'; echo \"status \${PIPESTATUS[0]}\""
  PASS "the pair file [^\n]*stored.mcap's metadata names \\([^\n]*/stored/pairs/ur5_sawyer.yaml, pair 'ur5_sawyer'\\) now holds pair 'renamed_pair'; give --pair FILE\nstatus 2\n[^\n]*the robot-pair file \\(--pair\\): [^\n]*stored/pairs/ur5_sawyer.yaml[^\n]* -- the pair and scene come from [^\n]*stored.mcap's metadata; give --pair FILE / --scene FILE\nstatus 2\nfoxglove: [0-9]+ derived messages\nstatus 0")
# play sends graph topics only: a derived channel named with --topics is refused (before any DDS entity), and
# a --foxglove file plays its graph topics, saying the derived ones are not published.
vpsc_cli_test(vpsc_bag.play_refuses_a_derived_foxglove_channel
  COMMAND bash -c "mkdir -p '${VPSC_FOX_DIR}'; out='${VPSC_FOX_DIR}/play.mcap'; bag='$<TARGET_FILE:vpsc-bag>'
    \"$bag\" export --foxglove '${VPSC_BAGS}/small.mcap' \"$out\" --pair '${VPSC_FOX_PAIR}' --scene '${VPSC_FOX_SCENE}' --force 2>/dev/null || exit 1
    \"$bag\" play \"$out\" --topics vpsc/foxglove/scene 2>&1 | grep ERROR; echo \"status \${PIPESTATUS[0]}\"
    \"$bag\" play \"$out\" --fast --delay 0 2>&1 | grep 'play:'; echo \"status \${PIPESTATUS[0]}\""
  PASS "'vpsc/foxglove/scene' is a derived Foxglove channel \\(record/export --foxglove\\), not a graph topic: play publishes graph topics only\nstatus 2\n[^\n]*play: the 10 derived Foxglove channels are not published\n.*play: sent [0-9]+ messages\nstatus 0"
  TIMEOUT 60
  PROPERTIES ENVIRONMENT "VPSC_DOMAIN_ID=196;CYCLONEDDS_URI=file://${CMAKE_SOURCE_DIR}/params/dds/loopback.xml")
# The reference TypeScript reader (tests/mcap-check: @mcap/core as a stream and through its indexes, every
# topic's first message decoded by @foxglove/omgidl-serialization with the stored schema) on an export.
vpsc_cli_test(vpsc_bag.reference_reader_decodes_a_foxglove_export
  COMMAND bash -c "mkdir -p '${VPSC_FOX_DIR}'; out='${VPSC_FOX_DIR}/reference.mcap'
    '$<TARGET_FILE:vpsc-bag>' export --foxglove '${VPSC_FOX_SESSION}' \"$out\" --pair '${VPSC_FOX_PAIR}' --scene '${VPSC_FOX_SCENE}' --force 2>/dev/null || exit 1
    exec '${VPSC_TESTS_DIR}/mcap-check/run.sh' \"$out\" '$<TARGET_FILE:vpsc-bag>'"
  PASS "vpsc/foxglove/transforms \\(foxglove::FrameTransforms\\): [0-9]+ fields of the first message agree.*/robot_description \\(std_msgs::msg::String\\): 1 fields of the first message agree.*mcap-check: OK"
  PROPERTIES SKIP_RETURN_CODE 77)

# ---- vpsc-foxglove-bridge: its command line, its params, a port in use, its DDS Security identity ----
vpsc_option_table_test(vpsc_foxglove_bridge vpsc-foxglove-bridge
  "^usage: vpsc-foxglove-bridge .*\n  --address IPV4 .*\n  --port N .*\\[1, 65535\\].*\n  --params FILE .*\n  --pair FILE .*\n  --scene FILE "
  "--port: expected a whole number in \\[1, 65535\\], got '70000'"
  --params ${VPSC_PARAMS_DIR}/nodes/foxglove-bridge.yaml --port 70000)
foreach(case "zero;0" "letters;abc")
  list(GET case 0 name)
  list(GET case 1 value)
  vpsc_cli_test(vpsc_foxglove_bridge.port_${name}_is_refused
    COMMAND $<TARGET_FILE:vpsc-foxglove-bridge> --params ${VPSC_PARAMS_DIR}/nodes/foxglove-bridge.yaml --port ${value}
    EXPECT_EXIT 2 PASS "--port: expected a whole number in \\[1, 65535\\], got '${value}'")
endforeach()
vpsc_cli_test(vpsc_foxglove_bridge.bad_address_is_refused
  COMMAND $<TARGET_FILE:vpsc-foxglove-bridge> --params ${VPSC_PARAMS_DIR}/nodes/foxglove-bridge.yaml --address 10.0.0.300
  EXPECT_EXIT 2 PASS "--address: expected an IPv4 address in dotted decimal \\(127.0.0.1, 0.0.0.0\\), got '10.0.0.300'")
# A bad field of the params file: exit 2 naming the file, the key, the value and what is valid (the shipped
# file with one line changed, its relative paths made absolute).
set(VPSC_FOX_BRIDGE_VARIANTS ${VPSC_TESTS_BINARY_DIR}/foxglove-bridge-params)
file(MAKE_DIRECTORY ${VPSC_FOX_BRIDGE_VARIANTS})
foreach(case "max_clients_below_eight;^max_clients: 16;max_clients: 4;max_clients: value 4 is out of range\\; valid: \\[8, 256\\]"
             "hostname_address;^address: 127.0.0.1;address: localhost;address: expected an IPv4 address in dotted decimal .*got 'localhost'"
             "queue_too_small;^client_queue_mib: 8;client_queue_mib: 1;client_queue_mib: value 1 is out of range\\; valid: \\[4, 1024\\]"
             "jpeg_quality_zero;jpeg_quality: 80;jpeg_quality: 0;derived.jpeg_quality: value 0 is out of range\\; valid: \\[1, 100\\]"
             "unknown_key;^port: 8765;prot: 8765;prot: unknown key\\; valid keys here: ")
  list(GET case 0 name)
  list(GET case 1 from)
  list(GET case 2 to)
  list(GET case 3 expected)
  set(variant ${VPSC_FOX_BRIDGE_VARIANTS}/${name}.yaml)
  vpsc_cli_test(vpsc_foxglove_bridge.params_${name}_is_refused
    COMMAND bash -c "sed -e 's|${from}|${to}|' -e 's|: \\.\\./|: ${VPSC_PARAMS_DIR}/|' '${VPSC_PARAMS_DIR}/nodes/foxglove-bridge.yaml' > '${variant}' && exec '$<TARGET_FILE:vpsc-foxglove-bridge>' --params '${variant}'"
    EXPECT_EXIT 2 PASS "${name}\\.yaml: ${expected}")
endforeach()
# A port another bridge listens on: the second exits 2 naming the address, before it makes any DDS entity
# (DDS domain 191, loopback).
vpsc_cli_test(vpsc_foxglove_bridge.port_in_use_exits_2_naming_the_address
  COMMAND bash -c "export VPSC_DOMAIN_ID=191 CYCLONEDDS_URI='file://${CMAKE_SOURCE_DIR}/params/dds/loopback.xml'; log='${VPSC_TESTS_BINARY_DIR}/foxglove-bridge-first.log'; '$<TARGET_FILE:vpsc-foxglove-bridge>' --params '${VPSC_PARAMS_DIR}/nodes/foxglove-bridge.yaml' --port 28791 2> \"$log\" & first=$!; for i in $(seq 200); do grep -q 'serving the Foxglove WebSocket protocol on ws://127.0.0.1:28791' \"$log\" && break; kill -0 $first 2>/dev/null || break; sleep 0.1; done; grep -q 'serving' \"$log\" || { cat \"$log\"; echo 'the first bridge did not start'; kill $first; exit 1; }; '$<TARGET_FILE:vpsc-foxglove-bridge>' --params '${VPSC_PARAMS_DIR}/nodes/foxglove-bridge.yaml' --port 28791; rc=$?; kill -TERM $first; wait $first; echo \"second bridge: exit status $rc; first bridge: exit status $?\""
  TIMEOUT 60 PASS "address 127.0.0.1:28791: in use\n.*second bridge: exit status 2; first bridge: exit status 0")
# Its DDS Security identity is a reader's: every vpsc topic to subscribe, only its own status to publish.
vpsc_cli_test(security.foxglove_bridge_identity_reads_everything_and_publishes_only_its_status
  COMMAND bash -c "dir='${VPSC_TESTS_BINARY_DIR}/foxglove-bridge-security'; rm -rf \"$dir\" && '${CMAKE_SOURCE_DIR}/launch-scripts/security.sh' create --dir \"$dir\" --days 1 > /dev/null && sed -n '/<grant name=\"vpsc-foxglove-bridge\">/,/<\\/grant>/p' \"$dir/permissions.xml\" | tr -d ' \\n'; echo; test -f \"$dir/config/vpsc-foxglove-bridge.xml\" && echo config-present"
  TIMEOUT 120 PASS "<subject_name>CN=vpsc-foxglove-bridge,O=vpsc</subject_name>.*<allow_rule>.*<publish><topics><topic>vpsc/component_status</topic></topics></publish><subscribe><topics><topic>vpsc/\\*</topic></topics></subscribe></allow_rule><default>DENY</default></grant>\nconfig-present")
# A WebSocket handshake offering neither Foxglove subprotocol is refused with HTTP 400 and a body saying which
# ones it speaks (DDS domain 192, loopback).
vpsc_cli_test(vpsc_foxglove_bridge.handshake_without_a_foxglove_subprotocol_gets_http_400
  COMMAND bash -c "export VPSC_DOMAIN_ID=192 CYCLONEDDS_URI='file://${CMAKE_SOURCE_DIR}/params/dds/loopback.xml'; log='${VPSC_TESTS_BINARY_DIR}/foxglove-bridge-handshake.log'; '$<TARGET_FILE:vpsc-foxglove-bridge>' --params '${VPSC_PARAMS_DIR}/nodes/foxglove-bridge.yaml' --port 28795 2> \"$log\" & bridge=$!; for i in $(seq 200); do grep -q 'serving the Foxglove' \"$log\" && break; kill -0 $bridge 2>/dev/null || break; sleep 0.1; done; exec 3<>/dev/tcp/127.0.0.1/28795 && printf 'GET / HTTP/1.1\\r\\nHost: 127.0.0.1:28795\\r\\nConnection: Upgrade\\r\\nUpgrade: websocket\\r\\nSec-WebSocket-Version: 13\\r\\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\\r\\nSec-WebSocket-Protocol: chat, superchat\\r\\n\\r\\n' >&3 && timeout 10 cat <&3; exec 3<&-; kill -TERM $bridge; wait $bridge; echo \"bridge: exit status $?\"; grep 'refused client' \"$log\""
  TIMEOUT 60 PASS "^HTTP/1.1 400 Bad Request\r\n.*vpsc-foxglove-bridge speaks the WebSocket subprotocols foxglove.sdk.v1 and foxglove.websocket.v1; the client offered chat, superchat\n.*bridge: exit status 0\n.*WARN  refused client 127.0.0.1:[0-9]+: HTTP 400: ")

# ---- vpsc-console: its command line, its params, its certificate (security.sh tls), HTTPS with the token ----
# (tests/cli/console_check.sh; DDS domains 170-171 on the loopback, TCP ports 18871-18873 and 18886, which the certificate case never binds.)
vpsc_option_table_test(vpsc_console vpsc-console
  "^usage: vpsc-console .*\n  --address IPV4 .*\n  --port N .*\\[1, 65535\\].*\n  --tls-cert FILE .*\n  --tls-key FILE .*\n  --token-file FILE .*\n  --params FILE .*\n  --pair FILE "
  "--port: expected a whole number in \\[1, 65535\\], got '70000'"
  --params ${VPSC_PARAMS_DIR}/nodes/console.yaml --port 70000)
vpsc_cli_test(vpsc_console.bad_address_is_refused
  COMMAND $<TARGET_FILE:vpsc-console> --params ${VPSC_PARAMS_DIR}/nodes/console.yaml --address 127.0.0.01
  EXPECT_EXIT 2 PASS "--address: expected an IPv4 address in dotted decimal \\(127.0.0.1, 0.0.0.0\\), got '127.0.0.01'")
# A bad field of the params file: exit 2 naming the file, the key, the value and what is valid.
set(VPSC_CONSOLE_VARIANTS ${VPSC_TESTS_BINARY_DIR}/console-params)
file(MAKE_DIRECTORY ${VPSC_CONSOLE_VARIANTS})
foreach(case "max_clients_zero;^max_clients: 8;max_clients: 0;max_clients: value 0 is out of range\\; valid: \\[1, 64\\]"
             "hostname_address;^address: 127.0.0.1;address: localhost;address: expected an IPv4 address in dotted decimal .*got 'localhost'"
             "status_rate_zero;^status_rate_hz: 10;status_rate_hz: 0;status_rate_hz: value 0Hz is out of range\\; valid: \\[0.5, 60\\]Hz"
             "jpeg_quality_zero;^jpeg_quality: 80;jpeg_quality: 0;jpeg_quality: value 0 is out of range\\; valid: \\[1, 100\\]"
             "unknown_key;^port: 8443;prot: 8443;prot: unknown key\\; valid keys here: ")
  list(GET case 0 name)
  list(GET case 1 from)
  list(GET case 2 to)
  list(GET case 3 expected)
  set(variant ${VPSC_CONSOLE_VARIANTS}/${name}.yaml)
  vpsc_cli_test(vpsc_console.params_${name}_is_refused
    COMMAND bash -c "sed -e 's|${from}|${to}|' -e 's|: \\.\\./|: ${VPSC_PARAMS_DIR}/|' '${VPSC_PARAMS_DIR}/nodes/console.yaml' > '${variant}' && exec '$<TARGET_FILE:vpsc-console>' --params '${variant}'"
    EXPECT_EXIT 2 PASS "${name}\\.yaml: ${expected}")
endforeach()
set(VPSC_CONSOLE_CHECK ${CMAKE_CURRENT_SOURCE_DIR}/console_check.sh $<TARGET_FILE_DIR:vpsc-console>)
set(VPSC_CONSOLE_ENV "VPSC_DOMAIN_ID=170")
vpsc_cli_test(security.tls_validates_hosts_and_gives_each_a_subject_alt_name
  COMMAND ${VPSC_CONSOLE_CHECK} tls-hosts TIMEOUT 120
  PASS "hosts '127.0.0.1,10.0.0.256': exit 2: .*'10.0.0.256' is neither an IPv4 address.*'01.2.3.4' is neither.*'bad_name' is neither.*'\\*.lan' is neither.*'-lead.example' is neither.*hosts '127.0.0.1,': exit 2: .*an empty name.*days 826: exit 2: .*at most 825.*Extended Key Usage: *\nTLS Web Server Authentication\n.*Subject Alternative Name: *\nIP Address:127.0.0.1, DNS:localhost, IP Address:192.168.10.2, DNS:solver-laptop.lan, IP Address:0:0:0:0:0:0:0:1\necdsa-with-SHA256\nNIST CURVE: P-256\ncertificates in console.pem: 2\n[^\n]*console.pem: OK\nkey mode: 600\nagain without --force: exit 2: .*--force replaces it.*issuer beside create's CA: issuer=O = vpsc, CN = vpsc console CA \\(local names only\\)\n[^\n]*/tls/console.pem: OK\nthe DDS CA does not verify it\nthe DDS CA untouched")
# The console's own CA: critical nameConstraints for the local ranges and names only, 3 years, its key 0600;
# what it signs for a public name fails verification; public hosts refused by security.sh itself.
vpsc_cli_test(security.tls_console_ca_is_name_constrained_to_local_names
  COMMAND ${VPSC_CONSOLE_CHECK} tls-ca TIMEOUT 120
  PASS "X509v3 Basic Constraints: critical\nCA:TRUE, pathlen:0\nX509v3 Name Constraints: critical\nPermitted:\nIP:127.0.0.0/255.0.0.0\nIP:10.0.0.0/255.0.0.0\nIP:172.16.0.0/255.240.0.0\nIP:192.168.0.0/255.255.0.0\nIP:169.254.0.0/255.255.0.0\nIP:0:0:0:0:0:0:0:1/FFFF:FFFF:FFFF:FFFF:FFFF:FFFF:FFFF:FFFF\nIP:FC00:0:0:0:0:0:0:0/FE00:0:0:0:0:0:0:0\nIP:FE80:0:0:0:0:0:0:0/FFC0:0:0:0:0:0:0:0\nDNS:localhost\nDNS:local\nDNS:lan\nDNS:home.arpa\nDNS:internal\nDNS:solver-laptop\nCA valid 109[0-5] days\nCA key mode: 600\n[^\n]*/tls/console.pem: OK\na public name signed by the CA: verify exit 2: permitted subtree violation\nhost 8.8.8.8: exit 2: [^\n]*'8.8.8.8' is a public address[^\n]*\nhost 172.32.0.1: exit 2: [^\n]*is a public address[^\n]*\nhost 2001:db8::1: exit 2: [^\n]*is a public address[^\n]*\nhost bank.example: exit 2: [^\n]*'bank.example' is not a local name[^\n]*\n--force kept the CA\n")
vpsc_cli_test(vpsc_console.refuses_a_ca_or_non_server_certificate
  COMMAND ${VPSC_CONSOLE_CHECK} server-cert 18886 TIMEOUT 60
  PASS "TLS certificate chain [^ ]*/tls/ca.pem: its first certificate is a CA certificate \\(basicConstraints CA:TRUE\\)[^\n]*\nca: exit status 2\n.*TLS certificate chain [^ ]*/client.pem: its first certificate lacks the serverAuth extended key usage[^\n]*\nno-server-auth: exit status 2"
  PROPERTIES ENVIRONMENT "${VPSC_CONSOLE_ENV}")
vpsc_cli_test(vpsc_console.no_certificate_exits_2_saying_how_to_make_one
  COMMAND ${VPSC_CONSOLE_CHECK} no-certificate
  PASS "no TLS certificate: give --tls-cert FILE and --tls-key FILE .*launch-scripts/security.sh tls --dir DIR --hosts .*\nexit status 2")
vpsc_cli_test(vpsc_console.missing_certificate_exits_2_naming_it
  COMMAND ${VPSC_CONSOLE_CHECK} missing-certificate TIMEOUT 60
  PASS "TLS certificate chain [^ ]*/no-such.pem: .*\nexit status 2")
vpsc_cli_test(vpsc_console.port_in_use_exits_2_naming_the_address
  COMMAND ${VPSC_CONSOLE_CHECK} port-in-use 18871 TIMEOUT 120
  PASS "address 127.0.0.1:18871: in use\nsecond console: exit status 2\nconsole: exit status 0"
  PROPERTIES ENVIRONMENT "${VPSC_CONSOLE_ENV}")
vpsc_cli_test(vpsc_console.https_needs_the_token
  COMMAND ${VPSC_CONSOLE_CHECK} https-token 18872 TIMEOUT 120
  PASS "printed: https://127.0.0.1:18872/\\?token=[0-9a-f]+\nwithout token: 401\n.*wrong token: 401\nwith token: 200\nSet-Cookie: vpsc_console_token=[0-9a-f]+; Path=/; Secure; HttpOnly; SameSite=Strict\nthe page is HTML\nasset with the cookie: 200\nasset without: 401\nserved index.html as committed\nserved console.js as committed\nserved packet.js as committed\nserved console.css as committed\nserved favicon.svg as committed\nPOST: 405\nplain http: (000|none)\nconsole: exit status 0"
  PROPERTIES ENVIRONMENT "VPSC_DOMAIN_ID=171")
vpsc_cli_test(vpsc_console.token_file_survives_restarts_and_must_be_private
  COMMAND ${VPSC_CONSOLE_CHECK} token-file 18873 TIMEOUT 120
  PASS "token file mode: 600\n.*the same token after a restart\n.*token file [^ ]*/token: group or others may read it \\(mode 644\\).*chmod 600.*\nreadable by others: exit status 2\n.*token file [^ ]*/token2: expected 32 lowercase hex characters.*\nnot a token: exit status 2"
  PROPERTIES ENVIRONMENT "${VPSC_CONSOLE_ENV}")

# ---- Foxglove's schemas: foxglove_schemas.idl read by Foxglove's own parser and compared, field by field, with
# @foxglove/schemas' definitions (tests/foxglove-check; skipped, exit 77, without its npm packages) ----
vpsc_cli_test(foxglove_schemas.match_foxglove_definitions_and_parse_with_foxglove_parser
  COMMAND ${VPSC_TESTS_DIR}/foxglove-check/schemas_check.sh
          ${CMAKE_SOURCE_DIR}/solver/foxglove/foxglove_schemas.idl
  PASS "schemas-check: OK" PROPERTIES SKIP_RETURN_CODE 77)

# ---- The Foxglove checks' own content checks can fail (tests/foxglove-check/selftest.mjs): right content from
# an export of the committed session passes, each one-detail-wrong variant (a frame 2e-9 m or rad off, a lost
# transforms message, a scene box 1 um off, a URDF without a link, a JPEG of another size, a log per heartbeat
# ...) is refused naming what is wrong. Exit 77 (skipped) without node or the npm packages.
vpsc_cli_test(foxglove_check.content_checks_refuse_wrong_content
  COMMAND sh -c "\"$0\" export --foxglove \"$1\" \"$2\" --pair \"$3\" --scene \"$4\" --force && \"$5\" selftest.mjs --mcap \"$2\" --pair \"$3\" --scene \"$4\" --kin \"$6\""
          $<TARGET_FILE:vpsc-bag> ${VPSC_BAGS}/box_session.mcap ${VPSC_TESTS_BINARY_DIR}/foxglove_selftest_session.mcap
          ${VPSC_PARAMS_DIR}/pairs/ur5_sawyer.yaml ${VPSC_PARAMS_DIR}/scenes/box.yaml
          ${VPSC_TESTS_DIR}/foxglove-check/run.sh $<TARGET_FILE:vpsc-kin>
  TIMEOUT 120 PASS "foxglove-selftest: OK" FAIL "FAILED" PROPERTIES SKIP_RETURN_CODE 77)

# ---- The console page's pure modules (components/vpsc-console/web: the operator packet against the C++
# encoder's golden bytes, the virtual hands, the overlay, the WebXR conversions) under Node's own test runner
# (tests/console-check/unit; no npm packages; skipped, exit 77, without node) ----
vpsc_cli_test(console_page.unit_tests_of_the_pure_modules
  COMMAND sh -c "command -v node >/dev/null || { echo 'console-page: skipped: node is not installed'; exit 77; }; exec node --test --test-reporter=tap \"$0\"/*.test.mjs"
          ${VPSC_TESTS_DIR}/console-check/unit
  TIMEOUT 120 FAIL "not ok [0-9]+ - |# tests 0\n" PROPERTIES SKIP_RETURN_CODE 77)
