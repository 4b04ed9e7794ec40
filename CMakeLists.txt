cmake_minimum_required(VERSION 3.22)
project(vpsc C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(VPSC_BUILD_TESTS "Build the unit tests" ON)
option(VPSC_BUILD_BENCHMARKS "Build the benchmark programs" ON)
# The input PC's programs alone (vpsc-input-bridge, vpsc-input-send): Cyclone DDS, Eigen and yaml-cpp only
# (and OpenSSL's libcrypto if found), portable to Windows (docs/deployment.md#the-input-pc-on-windows).
option(VPSC_INPUT_ONLY "Build only the input-side executables" OFF)
# Less still: the input PC's DDS-free programs alone (vpsc-input-send, vpsc-input-device), needing Eigen,
# yaml-cpp and SDL2 -- no Cyclone DDS, no IDL. The Windows build (components/windows: MinGW-w64, run under
# Wine in a test) configures this tree so.
option(VPSC_WINDOWS_INPUT_PROGRAMS "Build only the DDS-free input programs" OFF)
if(VPSC_WINDOWS_INPUT_PROGRAMS)
  set(VPSC_INPUT_ONLY ON)
endif()

add_compile_options("$<$<COMPILE_LANGUAGE:CXX>:-Wall;-Wextra;-Wpedantic;-Wshadow;-Wnon-virtual-dtor;-Wconversion;-Wno-sign-conversion>")

# Every dependency comes from a Debian 12 package (launch-scripts/setup.sh installs them).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(Threads REQUIRED)
if(NOT VPSC_WINDOWS_INPUT_PROGRAMS)
  find_package(CycloneDDS 0.10 REQUIRED)  # the component graph (C API; idlc generates the topic types)
  # OpenSSL's libcrypto (Debian: libssl-dev; Cyclone's security plugins use it too): every process checks at
  # start-up that its DDS Security private key belongs to its certificate (components/runtime/security_identity).
  # Optional for the input-only build, which then skips that check.
  find_package(OpenSSL 1.1 COMPONENTS Crypto)
  if(NOT OpenSSL_FOUND AND NOT VPSC_INPUT_ONLY)
    message(FATAL_ERROR "OpenSSL's libcrypto was not found: apt-get install libssl-dev")
  endif()
endif()
if(NOT VPSC_INPUT_ONLY)
  find_package(NLopt 2.7 REQUIRED)
  find_package(urdfdom REQUIRED)
  find_package(fcl REQUIRED)  # reference geometry for the distance tests and the distance benchmark
  # Marker-based visibility (ArUco: the contrib module in Debian's OpenCV 4.6).
  find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc calib3d aruco videoio imgcodecs)
  # The simulated camera: OpenGL 3.3 core through EGL, headless (Mesa's llvmpipe without a GPU).
  find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
  # The Foxglove WebSocket protocol's requests and replies (header-only, Debian: nlohmann-json3-dev).
  find_package(nlohmann_json 3 REQUIRED)
endif()

# Directories the project reads at run time; tests and tools get them as compile-time defaults so that they
# work from the build tree, and every program also accepts explicit paths.
set(VPSC_PARAMS_DIR "${CMAKE_CURRENT_SOURCE_DIR}/params")
set(VPSC_TEST_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/tests/data")

if(NOT VPSC_WINDOWS_INPUT_PROGRAMS)
  add_subdirectory(idl)
endif()
add_subdirectory(solver)
add_subdirectory(components)

if(VPSC_BUILD_TESTS AND NOT VPSC_INPUT_ONLY)
  enable_testing()
  add_subdirectory(tests)
endif()
