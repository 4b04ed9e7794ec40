# The DDS-free cores: libraries only, no DDS, no IDL types, no clock read inside (callers pass their time).
# Nothing here includes anything from components/ (the graph) -- dependencies run one way, from the graph's
# nodes and tools down to these.

# ---- base: strict YAML, geometry, errors, statistics, CRC-32, the command-line option table ----
# Also part of the input-side build (VPSC_INPUT_ONLY): portable, Eigen and yaml-cpp only.
add_library(vpsc_base STATIC base/src/yaml_util.cpp base/src/geometry.cpp base/src/crc32.cpp base/src/cli.cpp
  base/src/ipv4_address.cpp)
target_include_directories(vpsc_base PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/base/include)
target_link_libraries(vpsc_base PUBLIC Eigen3::Eigen yaml-cpp)
target_compile_definitions(vpsc_base PUBLIC VPSC_PARAMS_DIR="${VPSC_PARAMS_DIR}")

# ---- formats: the operator's UDP packet (input PC too), MCAP and the OMG IDL / CDR decoder ----
add_library(vpsc_operator_packet STATIC formats/operator_packet.cpp)
target_include_directories(vpsc_operator_packet PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/formats)
target_link_libraries(vpsc_operator_packet PUBLIC vpsc_base)
if(VPSC_INPUT_ONLY)
  return()
endif()
add_library(vpsc_mcap STATIC formats/mcap.cpp formats/omgidl.cpp formats/bag_file.cpp formats/recorded_steps.cpp)
target_include_directories(vpsc_mcap PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/formats)
target_link_libraries(vpsc_mcap PUBLIC vpsc_base)

# ---- the robots, the dual-arm solver, viewpoint adaptation, input mapping, the node cycles ----
add_library(vpsc_solver STATIC
  src/arbiter_cycle.cpp
  src/collision.cpp
  src/dual_arm.cpp
  src/input_mapping.cpp
  src/input_mapper_cycle.cpp
  src/objectives.cpp
  src/recovery.cpp
  src/robot_model.cpp
  src/robot_pair.cpp
  src/scene.cpp
  src/simulated_arms.cpp
  src/solver.cpp
  src/solver_cycle.cpp
  src/solver_params.cpp
  src/viewpoint_arbiter.cpp
  src/view_search_worker.cpp
  src/visibility.cpp
)
target_include_directories(vpsc_solver PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(vpsc_solver SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS})
target_link_libraries(vpsc_solver PUBLIC vpsc_base Eigen3::Eigen yaml-cpp Threads::Threads PRIVATE NLopt::nlopt ${urdfdom_LIBRARIES})

# ---- the safety gate's core: joint limits, velocity, acceleration, exact collision, freshness ----
add_library(vpsc_safety STATIC safety/safety_gate.cpp safety/safety_gate_cycle.cpp)
target_include_directories(vpsc_safety PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/safety)
target_link_libraries(vpsc_safety PUBLIC vpsc_solver)

# ---- the camera: ArUco visibility on images (OpenCV), and the simulated camera (OpenGL 3.3 through EGL) ----
add_library(vpsc_camera STATIC camera/marker_visibility.cpp camera/image.cpp)
target_include_directories(vpsc_camera PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/camera)
target_include_directories(vpsc_camera SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(vpsc_camera PUBLIC vpsc_solver ${OpenCV_LIBS})
add_library(vpsc_render STATIC camera/renderer.cpp)
target_link_libraries(vpsc_render PUBLIC vpsc_camera OpenGL::OpenGL OpenGL::EGL)

# ---- foxglove: Foxglove's message schemas (foxglove_schemas.idl, compiled in) and their CDR encoder ----
# What the Foxglove bridge and `vpsc-bag --foxglove` publish the derived channels with; DDS-free.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/foxglove/foxglove_schemas.idl VPSC_FOXGLOVE_IDL_TEXT)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/foxglove/schema_text.cpp.in
  ${CMAKE_CURRENT_BINARY_DIR}/foxglove_schema_text.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/foxglove/foxglove_schemas.idl)
add_library(vpsc_foxglove_messages STATIC
  foxglove/foxglove_messages.cpp ${CMAKE_CURRENT_BINARY_DIR}/foxglove_schema_text.cpp)
target_include_directories(vpsc_foxglove_messages PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/foxglove)
target_link_libraries(vpsc_foxglove_messages PUBLIC vpsc_base)

# ---- Foxglove: the channels derived from the graph's topics (live bridge and vpsc-bag --foxglove share them) ----
# DDS-free: graph messages come in as CDR bytes and are decoded with the IDL (vpsc_mcap's omgidl.hpp).
add_library(vpsc_foxglove STATIC foxglove/derived_channels.cpp foxglove/derived_frames.cpp)
target_include_directories(vpsc_foxglove PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/foxglove)
target_include_directories(vpsc_foxglove SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
# urdfdom's exportURDF hands back a TinyXML document: printing it needs TinyXML itself.
target_link_libraries(vpsc_foxglove PUBLIC vpsc_foxglove_messages vpsc_mcap vpsc_solver
  PRIVATE ${urdfdom_LIBRARIES} tinyxml opencv_core opencv_imgproc opencv_imgcodecs)

# ---- the Foxglove WebSocket protocol without a socket: subprotocol, channels, frames, client sessions ----
# The live bridge's websocket server only moves frames through it; DDS-free and websocketpp-free, so it is
# unit-tested and fuzzed in-process.
add_library(vpsc_foxglove_protocol STATIC foxglove/ws_protocol.cpp)
target_include_directories(vpsc_foxglove_protocol PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/foxglove)
target_link_libraries(vpsc_foxglove_protocol PUBLIC vpsc_base PRIVATE nlohmann_json::nlohmann_json)

# ---- the browser operator console without a socket: HTTP rules, handshake, protocol, status, latency ----
# vpsc-console (components/vpsc-console) only moves bytes between its web server and DDS through it;
# DDS-free and socket-free, so it is unit-tested and fuzzed in-process.
add_library(vpsc_console STATIC console/console_core.cpp console/console_status.cpp console/latency.cpp
  console/camera_frame.cpp)
target_include_directories(vpsc_console PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/console)
target_link_libraries(vpsc_console PUBLIC vpsc_base vpsc_operator_packet PRIVATE nlohmann_json::nlohmann_json)
