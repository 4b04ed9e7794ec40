add_library(vpsc_solver STATIC
  src/collision.cpp
  src/dual_arm.cpp
  src/geometry.cpp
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
  src/yaml_util.cpp
)
target_include_directories(vpsc_solver PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(vpsc_solver SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS})
target_link_libraries(vpsc_solver PUBLIC Eigen3::Eigen yaml-cpp Threads::Threads PRIVATE NLopt::nlopt ${urdfdom_LIBRARIES})
target_compile_definitions(vpsc_solver PUBLIC VPSC_PARAMS_DIR="${VPSC_PARAMS_DIR}")

if(VPSC_BUILD_BENCHMARKS)
  add_executable(vpsc-bench-solver bench/bench_solver.cpp bench/trajectory.cpp)
  target_link_libraries(vpsc-bench-solver PRIVATE vpsc_solver)
  add_executable(vpsc-bench-distance bench/bench_distance.cpp)
  target_link_libraries(vpsc-bench-distance PRIVATE vpsc_solver fcl)
endif()

add_executable(vpsc-eval-occlusion eval/eval_occlusion.cpp)
target_link_libraries(vpsc-eval-occlusion PRIVATE vpsc_solver Threads::Threads)
