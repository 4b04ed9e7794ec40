# The DDS graph: the runtime every node shares, one executable per node (vpsc-<node>/), the DDS-side libraries
# (bag/, input/) and, in tools/, the offline tools and benchmarks. Every executable is built into
# build/components/ (the launch scripts, tests and docs run them from there).
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})

# ---- The input side: everything the input PC needs (VPSC_INPUT_ONLY builds just this) ----
# Portable: no POSIX-only call outside runtime/platform.cpp and input/udp.cpp; dependencies Cyclone DDS, Eigen,
# yaml-cpp (params and scenario files); OpenSSL's libcrypto if found (the DDS Security identity check).

# What every executable shares, DDS or not (the log lines, the shutdown request, main()'s exit codes): the
# input PC's DDS-free programs link only this.
add_library(vpsc_program STATIC runtime/program.cpp runtime/platform.cpp)
target_include_directories(vpsc_program PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/runtime)
target_link_libraries(vpsc_program PUBLIC vpsc_base Threads::Threads)
if(WIN32)
  target_link_libraries(vpsc_program PUBLIC ws2_32)  # platform.cpp's gethostname
endif()

# UDP (the operator's packets, solver/formats/operator_packet), and the scripted operator (scenario files).
add_library(vpsc_input STATIC input/udp.cpp)
target_include_directories(vpsc_input PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/input)
target_link_libraries(vpsc_input PUBLIC vpsc_operator_packet)
if(WIN32)
  target_link_libraries(vpsc_input PUBLIC ws2_32)
endif()
add_library(vpsc_scenario STATIC input/scenario.cpp)
target_include_directories(vpsc_scenario PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/input)
target_link_libraries(vpsc_scenario PUBLIC vpsc_base vpsc_operator_packet)

# A program's params struct (vpsc-NAME/NAME_params.{hpp,cpp} beside the caller; DDS-free): the library
# vpsc_NAME_params, linked by the executable vpsc-NAME (made first) and by tests/unit/test_node_params.cpp.
function(vpsc_node_params component)
  string(REPLACE "-" "_" name ${component})
  add_library(vpsc_${name}_params STATIC vpsc-${component}/${name}_params.cpp)
  target_include_directories(vpsc_${name}_params PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/vpsc-${component})
  target_link_libraries(vpsc_${name}_params PUBLIC vpsc_base)
  target_link_libraries(vpsc-${component} PRIVATE vpsc_${name}_params)
endfunction()

# DDS-free: what the input PC runs on Windows too (docs/deployment.md#the-input-pc-on-windows).
add_executable(vpsc-input-send vpsc-input-send/main.cpp)
target_link_libraries(vpsc-input-send PRIVATE vpsc_program vpsc_input vpsc_scenario)
# vpsc-input-device: a SpaceMouse or a gamepad as operator-input packets (docs/components/input-device.md).
# DDS-free like vpsc-input-send. The virtual hands and their params in a library of their own (the unit
# tests link it); each device backend only when its library is found: without one, that --device is a clear
# error at run time.
add_library(vpsc_input_device STATIC vpsc-input-device/device_hands.cpp vpsc-input-device/input_device_params.cpp)
target_include_directories(vpsc_input_device PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/vpsc-input-device)
target_link_libraries(vpsc_input_device PUBLIC vpsc_base vpsc_operator_packet)
add_executable(vpsc-input-device vpsc-input-device/main.cpp)
target_link_libraries(vpsc-input-device PRIVATE vpsc_program vpsc_input vpsc_input_device vpsc_base)
find_package(SDL2 QUIET)
if(SDL2_FOUND)
  # The gamepad (SDL2's game-controller API; Linux, and Windows with a MinGW build of SDL2).
  add_library(vpsc_gamepad_sdl STATIC vpsc-input-device/gamepad_sdl.cpp)
  target_include_directories(vpsc_gamepad_sdl PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/vpsc-input-device)
  target_link_libraries(vpsc_gamepad_sdl PUBLIC vpsc_base PRIVATE SDL2::SDL2)
  target_link_libraries(vpsc-input-device PRIVATE vpsc_gamepad_sdl)
  target_compile_definitions(vpsc-input-device PRIVATE VPSC_HAVE_SDL2=1)
else()
  message(STATUS "SDL2 not found (libsdl2-dev): vpsc-input-device is built without the gamepad backend")
endif()

# The Windows build of the DDS-free programs (VPSC_WINDOWS_INPUT_PROGRAMS, made by components/windows): these
# executables installed into one folder, build/windows/, and nothing with DDS.
if(VPSC_WINDOWS_INPUT_PROGRAMS)
  install(TARGETS vpsc-input-send vpsc-input-device RUNTIME DESTINATION .)
  return()
endif()

# The node runtime's core: RAII over the Cyclone C API, the topic table, params files, logs, the status
# heartbeat, shutdown signals, the start-up check of a DDS Security identity.
add_library(vpsc_node_core STATIC runtime/dds.cpp runtime/node.cpp runtime/security_identity.cpp)
target_include_directories(vpsc_node_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/runtime)
target_link_libraries(vpsc_node_core PUBLIC vpsc_program vpsc_msgs vpsc_base CycloneDDS::ddsc Threads::Threads)
if(OpenSSL_FOUND)
  target_link_libraries(vpsc_node_core PRIVATE OpenSSL::Crypto)
  target_compile_definitions(vpsc_node_core PRIVATE VPSC_HAVE_OPENSSL=1)
endif()

# An accepted packet as the vpsc/operator_input sample (vpsc-input-bridge's and vpsc-console's).
add_library(vpsc_operator_input STATIC input/operator_input.cpp)
target_include_directories(vpsc_operator_input PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/input)
target_link_libraries(vpsc_operator_input PUBLIC vpsc_node_core vpsc_operator_packet)

add_executable(vpsc-input-bridge vpsc-input-bridge/main.cpp)
target_link_libraries(vpsc-input-bridge PRIVATE vpsc_node_core vpsc_input vpsc_operator_input)
vpsc_node_params(input-bridge)
# The SpaceMouse backend of vpsc-input-device (libspnav and spacenavd's socket; Linux). Debian's libspnav-dev has
# no CMake or pkg-config file: the header and the library are looked for directly. Without them, --device
# spacemouse is a clear error at run time (main.cpp).
find_path(SPNAV_INCLUDE_DIR spnav.h)
find_library(SPNAV_LIBRARY spnav)
if(SPNAV_INCLUDE_DIR AND SPNAV_LIBRARY AND NOT WIN32)
  add_library(vpsc_spacemouse_spnav STATIC vpsc-input-device/spacemouse_spnav.cpp)
  target_include_directories(vpsc_spacemouse_spnav PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/vpsc-input-device
    PRIVATE ${SPNAV_INCLUDE_DIR})
  target_link_libraries(vpsc_spacemouse_spnav PUBLIC vpsc_program PRIVATE ${SPNAV_LIBRARY})
  if(TARGET vpsc-input-device)
    target_link_libraries(vpsc-input-device PRIVATE vpsc_spacemouse_spnav)
    target_compile_definitions(vpsc-input-device PRIVATE VPSC_HAVE_SPNAV=1)
  endif()
else()
  message(STATUS "libspnav not found (libspnav-dev): vpsc-input-device is built without the SpaceMouse backend")
endif()

if(VPSC_INPUT_ONLY)
  return()
endif()

# The input PC's DDS-free programs for Windows, cross-built with MinGW-w64 (when it and the Windows libraries
# of launch-scripts/windows-deps.sh are there): build/windows/*.exe.
add_subdirectory(windows)

# ---- The graph's nodes: the runtime every node shares, then one executable per node ----
add_library(vpsc_node STATIC runtime/arms.cpp runtime/process.cpp runtime/steps.cpp)
target_link_libraries(vpsc_node PUBLIC vpsc_node_core vpsc_solver)

foreach(component robot-sim solver arbiter visibility input-mapper operator-sim)
  add_executable(vpsc-${component} vpsc-${component}/main.cpp)
  target_link_libraries(vpsc-${component} PRIVATE vpsc_node)
endforeach()
# The solver node's DDS side (SolverNode and its message conversions): a library so that the unit tests
# check the conversions the executable uses.
add_library(vpsc_solver_node STATIC vpsc-solver/solver_node.cpp)
target_include_directories(vpsc_solver_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/vpsc-solver)
target_link_libraries(vpsc_solver_node PUBLIC vpsc_node)
target_link_libraries(vpsc-solver PRIVATE vpsc_solver_node)
target_link_libraries(vpsc-operator-sim PRIVATE vpsc_scenario)
target_sources(vpsc-input-mapper PRIVATE vpsc-input-mapper/input_mapper_node.cpp)
target_sources(vpsc-arbiter PRIVATE vpsc-arbiter/arbiter_node.cpp)
target_link_libraries(vpsc-visibility PRIVATE vpsc_camera)
add_executable(vpsc-safety-gate vpsc-safety-gate/main.cpp vpsc-safety-gate/safety_gate_node.cpp)
target_link_libraries(vpsc-safety-gate PRIVATE vpsc_node vpsc_safety)
add_executable(vpsc-camera-sim vpsc-camera-sim/main.cpp)
target_link_libraries(vpsc-camera-sim PRIVATE vpsc_node vpsc_render)
add_executable(vpsc-camera-capture vpsc-camera-capture/main.cpp)
target_link_libraries(vpsc-camera-capture PRIVATE vpsc_node vpsc_camera)
foreach(component robot-sim camera-sim camera-capture visibility)
  vpsc_node_params(${component})
endforeach()

# Recording and replay over DDS: the raw-CDR layer and the compiled-in type table (the file format itself is
# DDS-free: solver/formats).
add_library(vpsc_bag STATIC bag/dds_raw.cpp bag/known_types.cpp bag/recorder.cpp)
target_include_directories(vpsc_bag PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/bag)
target_link_libraries(vpsc_bag PUBLIC vpsc_mcap vpsc_node vpsc_msgs_idl_text)

# ---- Offline tools and benchmarks ----
add_subdirectory(tools)

# ---- The web server (components/web): HTTP(S) and WebSocket for the Foxglove bridge and vpsc-console ----
# web_server.cpp is the only translation unit with websocketpp (0.8.2, with standalone asio from libasio-dev;
# both header-only): its own library, pinned to C++17 (websocketpp does not compile under C++20). TLS through
# asio's ssl (OpenSSL's libssl, found with libcrypto at the top level).
if(NOT TARGET OpenSSL::SSL)
  message(FATAL_ERROR "OpenSSL's libssl was not found (the web server's TLS): apt-get install libssl-dev")
endif()
add_library(vpsc_web_server STATIC web/web_server.cpp)
set_target_properties(vpsc_web_server PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON)
target_compile_definitions(vpsc_web_server PRIVATE ASIO_STANDALONE)
target_include_directories(vpsc_web_server PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/web)
target_link_libraries(vpsc_web_server PUBLIC vpsc_base Threads::Threads PRIVATE OpenSSL::SSL OpenSSL::Crypto)

# ---- vpsc-foxglove-bridge: the Foxglove WebSocket protocol for live viewing (docs/foxglove.md) ----
add_executable(vpsc-foxglove-bridge vpsc-foxglove-bridge/main.cpp vpsc-foxglove-bridge/foxglove_bridge_node.cpp)
target_link_libraries(vpsc-foxglove-bridge PRIVATE vpsc_bag vpsc_web_server vpsc_foxglove vpsc_foxglove_protocol)
vpsc_node_params(foxglove-bridge)
# The params struct holds foxglove::DerivedChannelsOptions (solver/foxglove/derived_channels.hpp).
target_include_directories(vpsc_foxglove_bridge_params PUBLIC ${PROJECT_SOURCE_DIR}/solver/foxglove)

# ---- vpsc-console: the operator console in a browser over HTTPS (docs/components/console.md) ----
# The page (web/: HTML, CSS, ES modules, the icon) is compiled into the executable: embed_web.cmake writes a
# .cpp holding each file's bytes, again whenever one changes (the glob is re-checked at every build, so an
# added or removed file is seen too). Only the extensions ConsoleCore serves (contentTypeFor) are taken.
set(VPSC_CONSOLE_WEB_DIR ${CMAKE_CURRENT_SOURCE_DIR}/vpsc-console/web)
file(GLOB_RECURSE VPSC_CONSOLE_WEB_FILES CONFIGURE_DEPENDS RELATIVE ${VPSC_CONSOLE_WEB_DIR}
  ${VPSC_CONSOLE_WEB_DIR}/*.html ${VPSC_CONSOLE_WEB_DIR}/*.js ${VPSC_CONSOLE_WEB_DIR}/*.mjs
  ${VPSC_CONSOLE_WEB_DIR}/*.css ${VPSC_CONSOLE_WEB_DIR}/*.svg ${VPSC_CONSOLE_WEB_DIR}/*.png
  ${VPSC_CONSOLE_WEB_DIR}/*.ico ${VPSC_CONSOLE_WEB_DIR}/*.json)
list(TRANSFORM VPSC_CONSOLE_WEB_FILES PREPEND ${VPSC_CONSOLE_WEB_DIR}/ OUTPUT_VARIABLE VPSC_CONSOLE_WEB_PATHS)
set(VPSC_CONSOLE_WEB_CPP ${CMAKE_CURRENT_BINARY_DIR}/console_web_assets.cpp)
add_custom_command(OUTPUT ${VPSC_CONSOLE_WEB_CPP}
  COMMAND ${CMAKE_COMMAND} -DWEB_DIR=${VPSC_CONSOLE_WEB_DIR} -DOUT=${VPSC_CONSOLE_WEB_CPP}
          "-DFILES=${VPSC_CONSOLE_WEB_FILES}" -P ${CMAKE_CURRENT_SOURCE_DIR}/vpsc-console/embed_web.cmake
  DEPENDS ${VPSC_CONSOLE_WEB_PATHS} ${CMAKE_CURRENT_SOURCE_DIR}/vpsc-console/embed_web.cmake
  COMMENT "Embedding the console's page (${CMAKE_CURRENT_SOURCE_DIR}/vpsc-console/web)" VERBATIM)
add_executable(vpsc-console vpsc-console/main.cpp vpsc-console/console_node.cpp ${VPSC_CONSOLE_WEB_CPP})
target_include_directories(vpsc-console PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/vpsc-console)
target_include_directories(vpsc-console SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(vpsc-console PRIVATE vpsc_node vpsc_operator_input vpsc_web_server vpsc_console
  opencv_core opencv_imgproc opencv_imgcodecs)
vpsc_node_params(console)
