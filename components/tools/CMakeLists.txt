# Offline tools and benchmarks: programs that are not nodes of the graph. They use the cores (solver/) and,
# where they talk to a running graph, the runtime; nothing of the graph uses them.
# --foxglove: the derived Foxglove channels (vpsc_foxglove, DDS-free) written beside the graph's topics.
add_executable(vpsc-bag vpsc-bag/main.cpp vpsc-bag/foxglove_recording.cpp)
target_link_libraries(vpsc-bag PRIVATE vpsc_bag vpsc_foxglove)
add_executable(vpsc-monitor vpsc-monitor/main.cpp)
target_link_libraries(vpsc-monitor PRIVATE vpsc_node)
vpsc_node_params(monitor)
add_executable(vpsc-kin vpsc-kin/main.cpp)
target_link_libraries(vpsc-kin PRIVATE vpsc_solver)
add_executable(vpsc-scene-check vpsc-scene-check/main.cpp)
target_link_libraries(vpsc-scene-check PRIVATE vpsc_solver)
# The Table I evaluation; --visibility marker renders the camera and runs the marker backend.
add_executable(vpsc-eval-occlusion vpsc-eval-occlusion/main.cpp)
target_link_libraries(vpsc-eval-occlusion PRIVATE vpsc_solver vpsc_render Threads::Threads)

if(VPSC_BUILD_BENCHMARKS)
  add_executable(vpsc-bench-solver vpsc-bench-solver/main.cpp vpsc-bench-solver/trajectory.cpp)
  target_link_libraries(vpsc-bench-solver PRIVATE vpsc_solver)
  add_executable(vpsc-bench-distance vpsc-bench-distance/main.cpp)
  target_link_libraries(vpsc-bench-distance PRIVATE vpsc_solver fcl)
  add_executable(vpsc-bench-latency vpsc-bench-latency/main.cpp)
  target_link_libraries(vpsc-bench-latency PRIVATE vpsc_node vpsc_operator_packet)  # clock_offset.hpp
  add_executable(vpsc-bench-camera vpsc-bench-camera/main.cpp)
  target_link_libraries(vpsc-bench-camera PRIVATE vpsc_node vpsc_render)
  add_executable(vpsc-bench-record vpsc-bench-record/main.cpp)
  target_link_libraries(vpsc-bench-record PRIVATE vpsc_bag)
  # What the Foxglove live view costs (docs/results/foxglove-bridge.md). Its websocket client is the one
  # translation unit with websocketpp in it, a library of its own kept at C++17 (websocketpp does not compile
  # under C++20), with standalone asio; the protocol's frame constants come from solver/foxglove.
  add_library(vpsc_bench_foxglove_client STATIC vpsc-bench-foxglove/ws_client.cpp)
  set_target_properties(vpsc_bench_foxglove_client PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON)
  target_compile_definitions(vpsc_bench_foxglove_client PRIVATE ASIO_STANDALONE _WEBSOCKETPP_CPP11_STL_)
  target_include_directories(vpsc_bench_foxglove_client PRIVATE ${PROJECT_SOURCE_DIR}/solver/foxglove)
  target_link_libraries(vpsc_bench_foxglove_client PRIVATE Threads::Threads)
  add_executable(vpsc-bench-foxglove vpsc-bench-foxglove/main.cpp)
  target_link_libraries(vpsc-bench-foxglove PRIVATE vpsc_node vpsc_bench_foxglove_client)
endif()
