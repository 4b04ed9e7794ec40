add_executable(vpsc-kin main.cpp)
target_link_libraries(vpsc-kin PRIVATE vpsc_solver)
