# Strict YAML loading and the geometry types it reads: also part of the input-side build (VPSC_INPUT_ONLY).
add_library(vpsc_yaml STATIC src/yaml_util.cpp src/geometry.cpp)
target_include_directories(vpsc_yaml PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vpsc_yaml PUBLIC Eigen3::Eigen yaml-cpp)
target_compile_definitions(vpsc_yaml PUBLIC VPSC_PARAMS_DIR="${VPSC_PARAMS_DIR}")
if(VPSC_INPUT_ONLY)
  return()
endif()

add_library(vpsc_solver STATIC
  src/collision.cpp
  src/dual_arm.cpp
  src/input_mapping.cpp
  src/objectives.cpp
  src/recovery.cpp
  src/robot_model.cpp
  src/robot_pair.cpp
  src/scene.cpp
  src/simulated_arms.cpp
  src/solver.cpp
  src/solver_params.cpp
  src/viewpoint_arbiter.cpp
  src/view_search_worker.cpp
  src/visibility.cpp
)
target_include_directories(vpsc_solver PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(vpsc_solver SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS})
target_link_libraries(vpsc_solver PUBLIC vpsc_yaml Eigen3::Eigen yaml-cpp Threads::Threads PRIVATE NLopt::nlopt ${urdfdom_LIBRARIES})
target_compile_definitions(vpsc_solver PUBLIC VPSC_PARAMS_DIR="${VPSC_PARAMS_DIR}")

if(VPSC_BUILD_BENCHMARKS)
  add_executable(vpsc-bench-solver bench/bench_solver.cpp bench/trajectory.cpp)
  target_link_libraries(vpsc-bench-solver PRIVATE vpsc_solver)
  add_executable(vpsc-bench-distance bench/bench_distance.cpp)
  target_link_libraries(vpsc-bench-distance PRIVATE vpsc_solver fcl)
endif()

add_executable(vpsc-eval-occlusion eval/eval_occlusion.cpp)
# --visibility marker renders the camera and runs the marker backend (components/camera).
target_link_libraries(vpsc-eval-occlusion PRIVATE vpsc_solver vpsc_render Threads::Threads)
