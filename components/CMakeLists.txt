add_subdirectory(vpsc-kin)
add_subdirectory(vpsc-scene-check)
