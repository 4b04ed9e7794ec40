# Integration tests (label integration): the real executables on a private DDS domain (loopback config), and
# the scripts that start several processes or build the project again. Run one at a time unless PARALLEL:
# each starts a whole graph, and two at once would share the 2 cores of the CI machine.
# vpsc_integration_test, vpsc_integration_script: tests/CMakeLists.txt.
set(VPSC_BAGS ${VPSC_TEST_DATA_DIR}/bags)

foreach(name graph input_bridge safety_gate_node)
  vpsc_integration_test(${name} LIBS vpsc_node vpsc_input)
endforeach()
vpsc_integration_test(launch LIBS vpsc_node vpsc_input vpsc_camera)  # vpsc_camera: reads the demo's video
vpsc_integration_test(step_log LIBS vpsc_node vpsc_input TIMEOUT 120 PARALLEL)  # no child processes
# The shipped DDS config's receive buffers: their resident cost, and the largest image through them.
vpsc_integration_test(dds_receive_buffers LIBS vpsc_node TIMEOUT 180)
# Fault injection: every component killed in turn; the recording read back with vpsc_bag.
vpsc_integration_test(faults LIBS vpsc_node vpsc_bag TIMEOUT 400)
vpsc_integration_test(camera_sim LIBS vpsc_node vpsc_camera)
vpsc_integration_test(marker_backend LIBS vpsc_node vpsc_camera PARALLEL INCLUDES ${VPSC_TESTS_DIR}/unit)

# ---- Recording and replay ----
# Deterministic replay: the recorded session replayed in lockstep into a fresh solver / arbiter reproduces
# their recorded outputs exactly (tolerance 1e-9: bit-identical in practice); with one objective weight
# changed the same test reports a difference (it can fail). Each on its own domain, so they may run together.
set(VPSC_LOCKSTEP ${CMAKE_CURRENT_SOURCE_DIR}/lockstep_replay.sh --build ${CMAKE_BINARY_DIR}
    --fixture ${VPSC_BAGS}/box_session.mcap)
foreach(case "solver_reproduces_recorded_joint_commands;--component;vpsc-solver;--topic;vpsc/joint_commands;--match;cycle,arm;--domain;181"
             "arbiter_reproduces_recorded_viewpoint_goals;--component;vpsc-arbiter;--topic;vpsc/viewpoint_goal;--match;cycle;--domain;182"
             "changed_solver_weight_is_detected;--component;vpsc-solver;--topic;vpsc/joint_commands;--match;cycle,arm;--domain;183;--weight;ee_position=10.0;--expect;different")
  list(POP_FRONT case name)
  vpsc_integration_script(lockstep.${name} COMMAND ${VPSC_LOCKSTEP} ${case} PARALLEL
    TIMEOUT 120 PASS "lockstep replay reproduces|the replay test can fail")
endforeach()
# Timed play against a reader in the test (its own private domain, no graph).
vpsc_integration_test(bag_play LIBS vpsc_node vpsc_bag TIMEOUT 180)
# Round trip (live graph -> MCAP -> replay into a fresh domain -> MCAP: same messages, byte for byte) and a
# SIGKILLed recorder's file. (The reference reader on the fixtures: tests/cli.)
vpsc_integration_script(vpsc_bag.round_trip_and_killed_recorder
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bag_roundtrip.sh ${CMAKE_BINARY_DIR} 184 185
  TIMEOUT 180 PASS "round trip: every topic identical")

# ---- Security: DDS Security on the loopback (launch-scripts/security.sh) ----
vpsc_integration_script(security.authorised_graph_works_and_everything_else_is_refused
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/security.sh ${CMAKE_BINARY_DIR} 187
  TIMEOUT 240 PASS "security: every check passed")
# What each process and host is given (security_material.sh CASE).
set(VPSC_SECURITY_MATERIAL ${CMAKE_CURRENT_SOURCE_DIR}/security_material.sh ${CMAKE_BINARY_DIR})
set(VPSC_SECURITY_PASS "security material \\([a-z-]+\\): every check passed")
vpsc_integration_script(security.each_host_gets_only_its_own_keys_and_runs_without_the_ca_key
  COMMAND ${VPSC_SECURITY_MATERIAL} 188 host-bundles TIMEOUT 300 PASS "${VPSC_SECURITY_PASS}")
vpsc_integration_script(security.mismatched_certificate_and_key_are_refused_at_start_up
  COMMAND ${VPSC_SECURITY_MATERIAL} 189 mismatched-key TIMEOUT 300 PASS "${VPSC_SECURITY_PASS}")
if(VPSC_BUILD_BENCHMARKS)
  # The benchmark's identity may publish operator input: it is made only on request (create --with-bench).
  vpsc_integration_script(security.default_material_has_no_benchmark_identity
    COMMAND ${VPSC_SECURITY_MATERIAL} 0 bench-default TIMEOUT 300 PASS "${VPSC_SECURITY_PASS}")
  vpsc_integration_script(security.benchmark_runs_with_its_own_material
    COMMAND ${VPSC_SECURITY_MATERIAL} 0 bench-runs TIMEOUT 300 PASS "${VPSC_SECURITY_PASS}")
endif()

# ---- Reliability: the soak run, short (the full 10 minutes: launch-scripts/soak.sh) ----
# (A test never fails on a timing: the deadline misses are reported here and bounded in the full soak, a
# benchmark. Beside two busy processes 0.24 % of the solves took longer than 8 ms.)
vpsc_integration_script(soak.short_run_holds_every_bound
  COMMAND ${CMAKE_SOURCE_DIR}/launch-scripts/soak.sh --duration 60 --domain 186
    --run-dir ${CMAKE_BINARY_DIR}/soak-short --max-deadline-miss-fraction 1
  TIMEOUT 180 PASS "verdict: pass" PROPERTIES ENVIRONMENT "VPSC_BIN_DIR=${CMAKE_BINARY_DIR}/components")

# ---- The input PC's link ----
# Two hosts on one machine: network namespaces joined by a veth pair, DDS across it with multicast off, the
# link cut and restored mid-motion (needs root; skipped with exit 77 and a message otherwise).
vpsc_integration_script(two_hosts.follows_holds_on_a_cut_link_and_resumes_without_a_jump
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/two_hosts_netns.sh ${CMAKE_BINARY_DIR}
  TIMEOUT 180 PASS "two hosts: the manipulator followed across the link" PROPERTIES SKIP_RETURN_CODE 77)
# vpsc-input-device with an SDL virtual gamepad (the real SDL path, headless), its packets decoded in the test.
# DDS-free; UDP ports 18900-18901.
if(TARGET vpsc_gamepad_sdl)
  vpsc_integration_test(input_device LIBS vpsc_input vpsc_base TIMEOUT 60 PARALLEL)
endif()
# The input side built alone (VPSC_INPUT_ONLY), and the DDS part's Windows code paths through MinGW's compiler
# (the DDS-free part is linked for Windows and run under Wine: below).
vpsc_integration_script(input_only_build.builds_the_input_side_alone
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/input_only_build.sh ${CMAKE_SOURCE_DIR}
  TIMEOUT 300 PASS "input-only build: vpsc-input-bridge, vpsc-input-send and vpsc-input-device")
vpsc_integration_script(input_only_build.windows_dds_side_compiles
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/windows_syntax_check.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR} PARALLEL
  TIMEOUT 600 PASS "DDS-side input sources compile for Windows" PROPERTIES SKIP_RETURN_CODE 77)
# The Windows programs (build/windows/*.exe, MinGW-w64) under Wine into the Linux bridge: the same
# vpsc/operator_input as the Linux programs' (DDS domain 210, UDP port 18920). Skipped (77) only without wine or
# MinGW-w64; with both, a missing .exe fails.
vpsc_integration_script(windows_wine.input_programs_match_the_linux_ones
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/windows_wine.sh ${CMAKE_BINARY_DIR} 210 18920
  TIMEOUT 300 PASS "windows-wine: every check passed" PROPERTIES SKIP_RETURN_CODE 77)

# ---- Another vendor's DDS reads the graph: a Fast DDS 2.9 subscriber generated from idl/ by fastddsgen ----
find_package(fastcdr CONFIG QUIET)
find_package(fastrtps CONFIG QUIET)
find_program(VPSC_FASTDDSGEN fastddsgen)
set(fastdds_test interop.fastdds_subscriber_decodes_the_graphs_joint_commands_and_status)
set(fastdds_pass "fastdds_interop: a Fast DDS subscriber built from idl/ decoded the graph's values")
if(fastrtps_FOUND AND fastcdr_FOUND AND VPSC_FASTDDSGEN)
  set(fastdds_gen ${VPSC_TESTS_BINARY_DIR}/fastdds)
  set(fastdds_sources ${fastdds_gen}/vpsc_msgs.cxx ${fastdds_gen}/vpsc_msgsPubSubTypes.cxx)
  # fastddsgen is the check that matters to other vendors: it refuses IDL 4 keywords as identifiers.
  add_custom_command(OUTPUT ${fastdds_sources} ${fastdds_gen}/vpsc_msgs.h ${fastdds_gen}/vpsc_msgsPubSubTypes.h
    COMMAND ${CMAKE_COMMAND} -E make_directory ${fastdds_gen}
    COMMAND ${VPSC_FASTDDSGEN} -replace -d ${fastdds_gen} ${CMAKE_SOURCE_DIR}/idl/vpsc_msgs.idl
    DEPENDS ${CMAKE_SOURCE_DIR}/idl/vpsc_msgs.idl
    COMMENT "fastddsgen: Fast DDS types from idl/vpsc_msgs.idl")
  set_source_files_properties(${fastdds_sources} PROPERTIES COMPILE_OPTIONS "-w")  # generated code
  add_executable(vpsc-fastdds-listener ${VPSC_TESTS_DIR}/interop/fastdds_listener.cpp ${fastdds_sources})
  set_target_properties(vpsc-fastdds-listener PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${VPSC_TESTS_BINARY_DIR})
  target_include_directories(vpsc-fastdds-listener PRIVATE ${fastdds_gen})
  target_link_libraries(vpsc-fastdds-listener PRIVATE fastrtps fastcdr)
  vpsc_integration_script(${fastdds_test}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fastdds_interop.sh ${CMAKE_BINARY_DIR} $<TARGET_FILE:vpsc-fastdds-listener> 190
    TIMEOUT 240 PASS "${fastdds_pass}" PROPERTIES SKIP_RETURN_CODE 77)
else()
  # Not silently absent: a skip that launch-scripts/test.sh reports and fails on (setup.sh installs these).
  vpsc_integration_script(${fastdds_test}
    COMMAND sh -c "echo 'fastdds_interop: skipped: Fast DDS not found at configure time (Debian: fastddsgen libfastrtps-dev libfastcdr-dev; launch-scripts/setup.sh installs them, then re-run cmake)'; exit 77"
    TIMEOUT 240 PASS "${fastdds_pass}" PROPERTIES SKIP_RETURN_CODE 77)
endif()

# ---- vpsc-bag record --foxglove: a short graph with the rendered camera recorded with the derived channels ----
vpsc_integration_script(vpsc_bag.record_foxglove_has_the_jpeg_camera_and_transforms
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bag_record_foxglove.sh ${CMAKE_BINARY_DIR} 197
  TIMEOUT 180 PASS "record --foxglove: the recording has the JPEG camera channel")

# ---- Foxglove: the bridge and the --foxglove recordings as Foxglove's own clients and readers see them ----
# (tests/foxglove-check: @foxglove/ws-protocol, Foxglove's OMG IDL decoders, @mcap/core, jpeg-js, yaml, pinned;
# exit 77, skipped, without node or the packages -- test.sh installs them.) The content is checked against
# `vpsc-kin links` (the project's FK), the scene and pair files, never against the bridge's own code.
# Live: both subprotocols and a refused one, serverInfo, every graph topic and derived channel advertised and
# decoded with its schema alone, transforms = FK (1e-9), scene, JPEG, calibration, logs, the URDF parameter,
# bad requests answered with status errors, 8 clients with their own subscriptions.
vpsc_integration_script(foxglove.live_bridge_every_channel_decoded_by_foxglove_clients_and_its_content_checked
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/foxglove_live.sh ${CMAKE_BINARY_DIR} 193 18893
  TIMEOUT 600 PASS "foxglove_live: the bridge served every check and still runs" FAIL "FAILED"
  PROPERTIES SKIP_RETURN_CODE 77)
# A client that stops reading for 10 s: the other client keeps receiving every second, the solver keeps
# publishing, the bridge drops or expires frames for the stalled one and its memory stays below baseline +
# 2 x queue cap + 32 MiB (slow_client_check.mjs says why).
vpsc_integration_script(foxglove.a_stalled_client_loses_frames_and_costs_the_others_nothing
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/foxglove_slow_client.sh ${CMAKE_BINARY_DIR} 194 18894
  TIMEOUT 400 PASS "foxglove_slow_client: the bridge and every graph component still run" FAIL "FAILED"
  PROPERTIES SKIP_RETURN_CODE 77)
# `vpsc-bag export --foxglove` of the committed session and a live `vpsc-bag record --foxglove`, read with
# @mcap/core: every channel decoded with its stored schema, the same content checks as live.
vpsc_integration_script(foxglove.recordings_with_the_derived_channels_read_as_foxglove_reads_them
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/foxglove_recording.sh ${CMAKE_BINARY_DIR} 195
  TIMEOUT 400 PASS "foxglove_recording: the exported session and a live recording made with --foxglove" FAIL "FAILED"
  PROPERTIES SKIP_RETURN_CODE 77)

# ---- vpsc-console: a WebSocket client's packets become vpsc/operator_input once it holds control, and only
# then (tests/integration/vpsc_console_input.sh; DDS domain 170, TCP port 18870; skipped, exit 77, without node
# or tests/foxglove-check's ws) ----
vpsc_integration_script(vpsc_console.publishes_operator_input_only_from_the_controlling_client
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/vpsc_console_input.sh ${CMAKE_BINARY_DIR} 170 18870
  TIMEOUT 180 PASS "console-input: every check passed" PROPERTIES SKIP_RETURN_CODE 77)

# ---- The operator console in a real browser: Debian's Chromium driven headless by playwright-core ----
# (tests/console-check: playwright-core and ws, pinned by package-lock.json; exit 77, skipped, without node,
# the packages or /usr/bin/chromium -- test.sh installs the packages, setup.sh chromium.) Each starts the box
# graph with the rendered camera and vpsc-console over HTTPS with a certificate made in its temp dir
# (console_graph.sh); the EE goals are recorded with vpsc-bag and judged against vpsc/camera_pose.
set(VPSC_CONSOLE_CHECK ${CMAKE_CURRENT_SOURCE_DIR}/console_check.sh ${CMAKE_BINARY_DIR})
set(VPSC_CONSOLE_PASS "every check passed and the console still runs")
# The token (401 without it), frames, the keyboard's camera-relative directions, the holds on release /
# blur / hidden / close, a second operator refused control.
vpsc_integration_script(console.page_token_frames_keyboard_directions_holds_and_a_second_operator
  COMMAND ${VPSC_CONSOLE_CHECK} 172 18874 page_check.mjs
  TIMEOUT 300 PASS "${VPSC_CONSOLE_PASS}" FAIL "FAILED" PROPERTIES SKIP_RETURN_CODE 77)
# The stubbed gamepad (RB + stick, LB nudge, Y exploration) and WebXR session (squeeze + motion, A/X, end).
vpsc_integration_script(console.gamepad_and_webxr_stubs_drive_the_same_directions_and_hold
  COMMAND ${VPSC_CONSOLE_CHECK} 173 18875 devices_check.mjs
  TIMEOUT 300 PASS "${VPSC_CONSOLE_PASS}" FAIL "FAILED" PROPERTIES SKIP_RETURN_CODE 77)
# The latched gate (robot-sim restarted elsewhere) impossible to miss, and the page's two-step reset.
vpsc_integration_script(console.latched_gate_shown_and_reset_in_two_steps
  COMMAND ${VPSC_CONSOLE_CHECK} 174 18876 gate_check.mjs
  TIMEOUT 300 PASS "${VPSC_CONSOLE_PASS}" FAIL "FAILED" PROPERTIES SKIP_RETURN_CODE 77)
# Bad input over the socket from Node: refused by kind, counted, nothing on vpsc/operator_input.
vpsc_integration_script(console.hostile_socket_input_refused_counted_and_kept_off_dds
  COMMAND ${VPSC_CONSOLE_CHECK} 175 18877 hostile_check.mjs
  TIMEOUT 300 PASS "${VPSC_CONSOLE_PASS}" FAIL "FAILED" PROPERTIES SKIP_RETURN_CODE 77)

# ---- The SpaceMouse backend: libspnav driven by a fake spacenavd (tests/tools/fake_spacenavd.cpp) ----
# The fake daemon is a protocol peer on a UNIX socket, as spacenavd 1.1 is for libspnav 1.0: the real client
# library is exercised, not a mock of vpsc's code. Built wherever libspnav is (the backend's own condition).
if(TARGET vpsc_spacemouse_spnav)
  add_executable(fake_spacenavd ${VPSC_TESTS_DIR}/tools/fake_spacenavd.cpp)
  set_target_properties(fake_spacenavd PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${VPSC_TESTS_BINARY_DIR})
  # vpsc-input-device --device spacemouse against the fake daemon, driven step by step; packets decoded on
  # UDP 18910-18913 (DDS-free; spacemouse_device.py BUILD PORT CASE).
  set(port 18910)
  foreach(case "drive;clutch_direction_speed_dead_zone_and_device_or_daemon_loss_releasing_the_clutch"
               "limit;no_hand_faster_than_the_speed_limit"
               "no-device;a_daemon_without_a_device_engages_nothing_until_one_is_added"
               "huge;raw_values_past_int16_are_clamped_to_full_scale")
    list(GET case 0 kind)
    list(GET case 1 name)
    vpsc_integration_script(spacemouse.${name}
      COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/spacemouse_device.py ${CMAKE_BINARY_DIR} ${port} ${kind}
      TIMEOUT 240 PARALLEL PASS "spacemouse: every check passed" FAIL "FAILED")
    math(EXPR port "${port} + 1")
  endforeach()
  # A daemon going wrong inside an event or an answer (a Python peer, raw bytes): the clutch released, the
  # packets never silenced. UDP 18914-18916.
  foreach(case "close;18914;the_daemon_closing_mid_event_releases_the_clutch"
               "stall;18915;the_daemon_stalling_mid_event_is_dropped_and_releases_the_clutch")
    list(GET case 0 mode)
    list(GET case 1 port)
    list(GET case 2 name)
    vpsc_integration_script(spacemouse.${name}
      COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/spacemouse_partial_event.py ${CMAKE_BINARY_DIR} ${port} ${mode}
      TIMEOUT 60 PARALLEL PASS "spacemouse: the clutch was released" FAIL "FAILED")
  endforeach()
  vpsc_integration_script(spacemouse.half_an_answer_from_the_daemon_never_silences_the_sender
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/spacemouse_half_answer.py ${CMAKE_BINARY_DIR} 18916
    TIMEOUT 60 PARALLEL PASS "spacemouse: packets kept coming" FAIL "FAILED")
  # The fake daemon's script is checked whole before anything is served.
  vpsc_cli_test(fake_spacenavd.bad_script_line_is_refused_naming_file_and_line
    COMMAND $<TARGET_FILE:fake_spacenavd> --socket ${VPSC_TESTS_BINARY_DIR}/fake_spacenavd_bad.sock
            --script ${VPSC_TEST_DATA_DIR}/input-device/spacenavd_bad_motion.txt
    EXPECT_EXIT 2 PASS "spacenavd_bad_motion.txt:4: motion takes 6 argument\\(s\\), not 3")
endif()

# A SpaceMouse (the fake spacenavd) or the SDL virtual gamepad drives the simulated arms: input-host.sh
# --device in one network namespace, solver-host.sh --record in another (root, else skipped); the EE goal
# judged against vpsc/camera_pose. Domains 207, 208.
set(domain 207)
foreach(kind spacemouse gamepad)
  if((kind STREQUAL "spacemouse" AND TARGET fake_spacenavd) OR (kind STREQUAL "gamepad" AND TARGET vpsc_gamepad_sdl))
    vpsc_integration_script(input_device.${kind}_drives_the_simulated_arms
      COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/device_drives_arms.sh ${CMAKE_BINARY_DIR} ${domain} ${kind}
      TIMEOUT 240 PASS "device drives arms: the ${kind} moved the manipulator" PROPERTIES SKIP_RETURN_CODE 77)
  endif()
  math(EXPR domain "${domain} + 1")
endforeach()

# input-host.sh --device's values, refused before anything starts.
foreach(case "unknown_device;--device;joystick;--device: 'joystick' is not a device \\(valid: spacemouse, gamepad\\)"
             "device_and_scenario;--device;gamepad;--scenario;${CMAKE_SOURCE_DIR}/tests/data/scenarios/circle.yaml;--device and --scenario are two operators"
             "virtual_gamepad_without_the_gamepad;--device;spacemouse;--virtual-gamepad;${VPSC_TEST_DATA_DIR}/input-device/gamepad_e2e.csv;--virtual-gamepad goes with --device gamepad"
             "device_params_without_a_device;--device-params;${CMAKE_SOURCE_DIR}/params/input-devices/gamepad.yaml;--device-params goes with --device"
             "until_done_with_a_device;--device;gamepad;--until-done;--until-done goes with --scenario/--csv"
             # vpsc-input-device --check, before the bridge starts (it used to start, and stay up with no operator):
             "params_of_another_device;--device;gamepad;--device-params;${CMAKE_SOURCE_DIR}/params/input-devices/spacemouse.yaml;the device's params or script are refused: .*spacemouse.yaml: device: 'spacemouse', but --device is 'gamepad'"
             "bad_virtual_gamepad_script;--device;gamepad;--virtual-gamepad;${VPSC_TEST_DATA_DIR}/input-device/gamepad_bad_axis.csv;the device's params or script are refused: .*gamepad_bad_axis.csv:3: column lefttrigger")
  list(GET case 0 name)
  list(POP_BACK case message)
  list(SUBLIST case 1 -1 args)
  vpsc_cli_test(launch_scripts.input_host_refuses_${name}
    COMMAND ${CMAKE_SOURCE_DIR}/launch-scripts/input-host.sh --self 127.0.0.1 --peer 127.0.0.2 ${args}
    EXPECT_EXIT 2 TIMEOUT 60 PASS "${message}")
endforeach()

# The Wine test's comparison (compare_operator_input.py device) accepts a genuine Linux/Wine pair and refuses
# doctored Wine and Linux recordings: hands off throughout, a leap, a turn, a different nudge peak, a
# sender_stamp that is not the send time (tests/data/wine-compare). No processes, no ports.
vpsc_cli_test(windows_wine.compare_refuses_doctored_recordings
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/compare_operator_input_refusals.py ${PROJECT_SOURCE_DIR}/tests/data/wine-compare
  TIMEOUT 60 PASS "the genuine pair accepted, every doctored recording refused")

# launch-scripts/windows-deps.sh offline (apt pointed at a dead proxy on the discard port; no network used):
# it must say the archive is unreachable and exit 1, not blame versions or deb-src URIs (apt-get update only
# warned and exited 0). A fresh build directory each run, removed after.
vpsc_cli_test(windows_deps.offline_says_the_archive_is_unreachable
  COMMAND bash -c "d=$(mktemp -d) && printf 'Acquire::http::Proxy \"http://127.0.0.1:9\";\\nAcquire::Retries \"0\";\\n' > $d/apt.conf && APT_CONFIG=$d/apt.conf ${CMAKE_SOURCE_DIR}/launch-scripts/windows-deps.sh --build-dir $d/build; rc=$?; rm -rf $d; exit $rc"
  EXPECT_EXIT 1 TIMEOUT 60 PASS "windows-deps.sh: could not reach the Debian archive")
