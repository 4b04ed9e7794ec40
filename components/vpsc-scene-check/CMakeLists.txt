add_executable(vpsc-scene-check main.cpp)
target_link_libraries(vpsc-scene-check PRIVATE vpsc_solver)
