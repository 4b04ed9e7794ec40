# ---- The input side: everything the input PC needs (VPSC_INPUT_ONLY builds just this) ----
# Portable: no POSIX-only call outside common/platform.cpp and input/udp.cpp; dependencies Cyclone DDS, Eigen,
# yaml-cpp (params and scenario files); OpenSSL's libcrypto if found (the DDS Security identity check).
add_library(vpsc_crc STATIC common/crc32.cpp)
target_include_directories(vpsc_crc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/common)

# The node runtime's core: RAII over the Cyclone C API, the topic table, params files, logs, the status
# heartbeat, shutdown signals, the start-up check of a DDS Security identity.
add_library(vpsc_node_core STATIC common/dds.cpp common/node.cpp common/platform.cpp common/security_identity.cpp)
target_include_directories(vpsc_node_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/common)
target_link_libraries(vpsc_node_core PUBLIC vpsc_msgs vpsc_yaml CycloneDDS::ddsc Threads::Threads)
if(OpenSSL_FOUND)
  target_link_libraries(vpsc_node_core PRIVATE OpenSSL::Crypto)
  target_compile_definitions(vpsc_node_core PRIVATE VPSC_HAVE_OPENSSL=1)
endif()

# The packet format and UDP, and the scripted operator (scenario files).
add_library(vpsc_input STATIC input/operator_packet.cpp input/udp.cpp)
target_include_directories(vpsc_input PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/input)
target_link_libraries(vpsc_input PUBLIC vpsc_crc)
if(WIN32)
  target_link_libraries(vpsc_input PUBLIC ws2_32)
endif()
add_library(vpsc_scenario STATIC input/scenario.cpp)
target_include_directories(vpsc_scenario PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/input)
target_link_libraries(vpsc_scenario PUBLIC vpsc_yaml vpsc_msgs)

foreach(component input-bridge input-send)
  add_executable(vpsc-${component} vpsc-${component}/main.cpp)
  target_link_libraries(vpsc-${component} PRIVATE vpsc_node_core vpsc_input vpsc_scenario)
endforeach()

if(VPSC_INPUT_ONLY)
  return()
endif()

# ---- Everything else ----
add_subdirectory(vpsc-kin)
add_subdirectory(vpsc-scene-check)

# The camera: marker-based visibility (ArUco) on camera images, DDS-free.
add_library(vpsc_camera STATIC camera/marker_visibility.cpp camera/image.cpp)
target_include_directories(vpsc_camera PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/camera)
target_include_directories(vpsc_camera SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(vpsc_camera PUBLIC vpsc_solver ${OpenCV_LIBS})

# The safety gate's core (joint limits, velocity, acceleration, exact collision, freshness), DDS-free.
add_library(vpsc_safety STATIC safety/safety_gate.cpp)
target_include_directories(vpsc_safety PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/safety)
target_link_libraries(vpsc_safety PUBLIC vpsc_solver)

# The simulated camera: OpenGL through EGL (headless), DDS-free.
add_library(vpsc_render STATIC camera/renderer.cpp)
target_link_libraries(vpsc_render PUBLIC vpsc_camera OpenGL::OpenGL OpenGL::EGL)

# The DDS graph: the runtime every node shares, then one executable per component.
add_library(vpsc_node STATIC common/arms.cpp common/process.cpp common/steps.cpp)
target_link_libraries(vpsc_node PUBLIC vpsc_node_core vpsc_solver)

foreach(component robot-sim solver arbiter visibility input-mapper operator-sim monitor)
  add_executable(vpsc-${component} vpsc-${component}/main.cpp)
  target_link_libraries(vpsc-${component} PRIVATE vpsc_node)
endforeach()
target_link_libraries(vpsc-operator-sim PRIVATE vpsc_scenario)
target_link_libraries(vpsc-visibility PRIVATE vpsc_camera)
add_executable(vpsc-safety-gate vpsc-safety-gate/main.cpp)
target_link_libraries(vpsc-safety-gate PRIVATE vpsc_node vpsc_safety)
add_executable(vpsc-camera-sim vpsc-camera-sim/main.cpp)
target_link_libraries(vpsc-camera-sim PRIVATE vpsc_node vpsc_render)
add_executable(vpsc-camera-capture vpsc-camera-capture/main.cpp)
target_link_libraries(vpsc-camera-capture PRIVATE vpsc_node vpsc_camera)

if(VPSC_BUILD_BENCHMARKS)
  add_executable(vpsc-bench-latency vpsc-bench-latency/main.cpp)
  target_link_libraries(vpsc-bench-latency PRIVATE vpsc_node)
  add_executable(vpsc-bench-camera vpsc-bench-camera/main.cpp)
  target_link_libraries(vpsc-bench-camera PRIVATE vpsc_node vpsc_render)
  target_compile_definitions(vpsc-bench-camera PRIVATE VPSC_PARAMS_DIR="${VPSC_PARAMS_DIR}")
  add_executable(vpsc-bench-record vpsc-bench-record/main.cpp)
  target_link_libraries(vpsc-bench-record PRIVATE vpsc_bag)
endif()

# Recording and replay: MCAP and the OMG IDL/CDR decoder are DDS-free (tests use them directly); the raw-CDR
# DDS layer and the compiled-in type table make vpsc_bag.
add_library(vpsc_mcap STATIC bag/mcap.cpp bag/omgidl.cpp bag/bag_file.cpp)
target_include_directories(vpsc_mcap PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/bag)
target_link_libraries(vpsc_mcap PUBLIC vpsc_crc)
add_library(vpsc_bag STATIC bag/dds_raw.cpp bag/known_types.cpp bag/recorder.cpp)
target_link_libraries(vpsc_bag PUBLIC vpsc_mcap vpsc_node vpsc_msgs_idl_text)
add_executable(vpsc-bag vpsc-bag/main.cpp)
target_link_libraries(vpsc-bag PRIVATE vpsc_bag)
