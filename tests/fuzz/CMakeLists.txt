# libFuzzer targets for every parser of outside input (docs/reliability.md#fuzzing-testsfuzz). A separate
# project, built with clang (-fsanitize=fuzzer,address,undefined) from the project's own sources by
# tests/fuzz/run.sh:
#   CXX=clang++ cmake -S tests/fuzz -B build/fuzz -G Ninja && cmake --build build/fuzz
cmake_minimum_required(VERSION 3.25)
project(vpsc_fuzz CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "the fuzz targets need clang (libFuzzer): configure with CXX=clang++")
endif()
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(Threads REQUIRED)
find_package(NLopt 2.7 REQUIRED)
find_package(urdfdom REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

get_filename_component(root "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)
set(sanitizers -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)

# The parsers under test, instrumented for coverage (fuzzer-no-link) and sanitized.
add_library(vpsc_fuzz_code STATIC
  ${root}/solver/base/src/yaml_util.cpp ${root}/solver/base/src/geometry.cpp ${root}/solver/src/robot_model.cpp
  ${root}/solver/src/robot_pair.cpp ${root}/solver/src/scene.cpp ${root}/solver/src/solver_params.cpp
  ${root}/solver/src/objectives.cpp ${root}/solver/src/dual_arm.cpp ${root}/solver/src/collision.cpp
  ${root}/solver/src/solver.cpp ${root}/solver/src/viewpoint_arbiter.cpp
  ${root}/solver/base/src/crc32.cpp ${root}/solver/formats/operator_packet.cpp
  ${root}/solver/formats/mcap.cpp ${root}/solver/formats/omgidl.cpp ${root}/solver/formats/bag_file.cpp
  ${root}/solver/foxglove/ws_protocol.cpp
  ${root}/solver/console/console_core.cpp ${root}/solver/console/console_status.cpp
  ${root}/solver/console/latency.cpp ${root}/solver/console/camera_frame.cpp)
target_include_directories(vpsc_fuzz_code PUBLIC ${root}/solver/base/include ${root}/solver/include
  ${root}/solver/formats ${root}/solver/foxglove ${root}/solver/console)
target_include_directories(vpsc_fuzz_code SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS})
target_compile_options(vpsc_fuzz_code PUBLIC ${sanitizers} PRIVATE -fsanitize=fuzzer-no-link)
target_link_options(vpsc_fuzz_code PUBLIC ${sanitizers})
target_compile_definitions(vpsc_fuzz_code PUBLIC VPSC_PARAMS_DIR="${root}/params")
target_link_libraries(vpsc_fuzz_code PUBLIC Eigen3::Eigen yaml-cpp Threads::Threads NLopt::nlopt
  ${urdfdom_LIBRARIES} nlohmann_json::nlohmann_json)

foreach(target params urdf operator_packet mcap foxglove_protocol console_input)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_compile_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_${target} PRIVATE vpsc_fuzz_code)
endforeach()
