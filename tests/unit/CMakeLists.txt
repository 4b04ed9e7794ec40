# Unit tests (label unit): one gtest executable per module under test, each test case its own ctest entry;
# in-process, no DDS participant, no child process. vpsc_unit_test: tests/CMakeLists.txt.

# The solver's modules.
foreach(name robot_model params objectives solver no_allocation visibility arbiter recovery input_mapping
        input_mapper_cycle view_search_worker arbiter_cycle)
  vpsc_unit_test(${name} LIBS vpsc_solver)
endforeach()
vpsc_unit_test(geometry LIBS vpsc_solver fcl)  # fcl: the reference distances

# Every params/nodes/*.yaml loads (the eight node params structs here; the other four nodes' in their tests).
vpsc_unit_test(node_params LIBS vpsc_robot_sim_params vpsc_camera_sim_params vpsc_camera_capture_params
  vpsc_visibility_params vpsc_monitor_params vpsc_input_bridge_params vpsc_foxglove_bridge_params
  vpsc_console_params vpsc_node_core)

# The DDS domain from VPSC_DOMAIN_ID (components/runtime/dds.cpp): no participant, no child process.
vpsc_unit_test(dds_domain LIBS vpsc_node_core TIMEOUT 60)

# The command-line option tables (solver/base/include/vpsc/cli.hpp) and the components' common options on them.
vpsc_unit_test(cli LIBS vpsc_node_core TIMEOUT 60)

# ---- Recording and replay (vpsc-bag, MCAP) ----
vpsc_unit_test(mcap LIBS vpsc_bag)
vpsc_unit_test(idl LIBS vpsc_bag)

# ---- The input PC's link (components/input, vpsc-input-bridge, vpsc-input-send) ----
# The DDS Security identity check every process makes at start-up (keys and certificates made in the test).
vpsc_unit_test(security_identity LIBS vpsc_node_core OpenSSL::Crypto TIMEOUT 120)
vpsc_unit_test(operator_packet LIBS vpsc_input)
# The sender's clock offset estimator (solver/formats/clock_offset.hpp, header-only) on made-up streams.
vpsc_unit_test(clock_offset LIBS vpsc_operator_packet)
# The packet -> vpsc/operator_input sample conversion (no participant: the IDL type only).
vpsc_unit_test(operator_input LIBS vpsc_operator_input)
# Scenarios through the real input mapper: the one the soak plays on loop must be a closed loop.
vpsc_unit_test(scenario LIBS vpsc_scenario vpsc_solver TIMEOUT 60)

# ---- The camera: marker-based visibility, the video pacer, the renderer ----
vpsc_unit_test(marker_visibility LIBS vpsc_camera INCLUDES ${CMAKE_CURRENT_SOURCE_DIR})
vpsc_unit_test(video_pacer LIBS vpsc_camera TIMEOUT 60)
foreach(name renderer marker_agreement)
  vpsc_unit_test(${name} LIBS vpsc_render TIMEOUT 600)
endforeach()

# ---- The safety gate's core ----
vpsc_unit_test(safety_gate LIBS vpsc_safety)
# vpsc-safety-gate's decisions around the core (safety_gate_cycle.hpp), on an injected clock.
vpsc_unit_test(safety_gate_cycle LIBS vpsc_safety)

# ---- Deterministic replay in-process: the recorded-session reader (DDS-free) and the node cycles on it ----
add_library(vpsc_test_support STATIC recorded_session.cpp)
target_include_directories(vpsc_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(vpsc_test_support PUBLIC vpsc_mcap)
vpsc_unit_test(recorded_session LIBS vpsc_test_support TIMEOUT 120)
# SolverCycle on an injected clock, with the solver node's message conversions.
vpsc_unit_test(solver_cycle LIBS vpsc_solver_node)
# The recorded session replayed through SolverCycle in-process: the recorded joint commands, bit for bit.
vpsc_unit_test(solver_replay LIBS vpsc_test_support vpsc_solver)
# The recorded session replayed through ArbiterCycle in-process: the recorded viewpoint goals, bit for bit.
vpsc_unit_test(arbiter_replay LIBS vpsc_test_support vpsc_solver)
# Foxglove's schemas (foxglove_schemas.idl) parse with the project's parser; every message encoder round-trips
# through decodeValue with them, field by field.
vpsc_unit_test(foxglove_messages LIBS vpsc_foxglove_messages vpsc_mcap)

# ---- Foxglove: the channels derived from the graph, fed the committed session and hand-made messages ----
vpsc_unit_test(derived_channels LIBS vpsc_foxglove ${urdfdom_LIBRARIES} opencv_core opencv_imgcodecs
  INCLUDES ${urdfdom_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS} TIMEOUT 120)
# The graph's IDL from the source tree: what the bridge compiles in.
target_compile_definitions(test_derived_channels PRIVATE VPSC_IDL_FILE="${PROJECT_SOURCE_DIR}/idl/vpsc_msgs.idl")

# ---- The Foxglove WebSocket protocol without a socket: frames, requests, the send queue ----
vpsc_unit_test(ws_protocol LIBS vpsc_foxglove_protocol nlohmann_json::nlohmann_json)

# ---- The web server (components/web) and its requests (vpsc/http_message.hpp) ----
# The request helpers on hostile targets and cookies.
vpsc_unit_test(http_message LIBS vpsc_base)
# The web server as the Foxglove bridge uses it, against raw TCP clients on the loopback (no DDS).
vpsc_unit_test(foxglove_websocket_server LIBS vpsc_web_server TIMEOUT 120)
# The web server over TLS (certificates made with the openssl command line in the test) and plain: HTTP
# through on_http, upgrades judged with the whole request, frames both ways, failed TLS handshakes, bad
# certificate and key files, keepalive pings; its clients are standalone asio (with asio's ssl).
vpsc_unit_test(web_server LIBS vpsc_web_server OpenSSL::SSL OpenSSL::Crypto TIMEOUT 120)
target_compile_definitions(test_web_server PRIVATE ASIO_STANDALONE)

# ---- The browser operator console without a socket: HTTP rules, handshake, protocol, status, latency ----
vpsc_unit_test(console_core LIBS vpsc_console nlohmann_json::nlohmann_json)
vpsc_unit_test(console_status LIBS vpsc_console nlohmann_json::nlohmann_json)

# ---- vpsc-input-device: the virtual hands a SpaceMouse or a gamepad drives, and their params files ----
vpsc_unit_test(device_hands LIBS vpsc_input_device TIMEOUT 60)
# The gamepad backend on an SDL virtual pad, in-process and headless (SDL2 found only).
if(TARGET vpsc_gamepad_sdl)
  # SDL2 itself too: one test attaches a second virtual pad of its own (SDL2::SDL2 is per directory).
  find_package(SDL2 REQUIRED)
  vpsc_unit_test(gamepad_sdl LIBS vpsc_gamepad_sdl vpsc_input_device SDL2::SDL2 TIMEOUT 60)
endif()
# The SpaceMouse backend's event rules without the socket (libspnav itself: tests/integration/spacemouse_device.py).
if(TARGET vpsc_spacemouse_spnav)
  vpsc_unit_test(spacemouse_state LIBS vpsc_spacemouse_spnav TIMEOUT 60)
endif()
