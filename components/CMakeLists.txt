add_subdirectory(vpsc-kin)
