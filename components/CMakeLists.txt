add_subdirectory(vpsc-kin)
add_subdirectory(vpsc-scene-check)

# The DDS graph: the runtime every node shares, then one executable per component.
add_library(vpsc_node STATIC common/dds.cpp common/node.cpp common/arms.cpp common/process.cpp)
target_include_directories(vpsc_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/common)
target_link_libraries(vpsc_node PUBLIC vpsc_msgs vpsc_solver CycloneDDS::ddsc Threads::Threads)

foreach(component robot-sim solver arbiter visibility input-mapper operator-sim monitor)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/vpsc-${component}/main.cpp)
    add_executable(vpsc-${component} vpsc-${component}/main.cpp)
    target_link_libraries(vpsc-${component} PRIVATE vpsc_node)
  endif()
endforeach()

if(VPSC_BUILD_BENCHMARKS)
  add_executable(vpsc-bench-latency vpsc-bench-latency/main.cpp)
  target_link_libraries(vpsc-bench-latency PRIVATE vpsc_node)
endif()
