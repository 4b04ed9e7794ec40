# The input PC's DDS-free programs for 64-bit Windows: this same source tree configured again with the MinGW-w64
# toolchain (mingw-w64-x86_64.cmake) and VPSC_WINDOWS_INPUT_PROGRAMS=ON, statically linked, installed as
# build/windows/*.exe (docs/deployment.md#the-input-pc-on-windows). Its libraries (yaml-cpp, SDL2) come from
# launch-scripts/windows-deps.sh, built from Debian's source packages; Eigen is the system's headers (header-only,
# the same for every target). Without the cross compiler or those libraries nothing is built here, and the Wine
# test (tests/integration/windows_wine.sh) says which is missing.
find_program(VPSC_MINGW_CXX x86_64-w64-mingw32-g++-posix)
set(VPSC_WINDOWS_DEPS_PREFIX "${CMAKE_BINARY_DIR}/windows-deps/prefix" CACHE PATH
  "The Windows libraries (yaml-cpp, SDL2) of launch-scripts/windows-deps.sh")
if(NOT VPSC_MINGW_CXX)
  message(STATUS "Windows programs: not built: no x86_64-w64-mingw32-g++-posix (apt-get install g++-mingw-w64-x86-64-posix)")
  return()
endif()
if(NOT EXISTS "${VPSC_WINDOWS_DEPS_PREFIX}/vpsc-windows-deps.txt")
  message(STATUS "Windows programs: not built: no Windows libraries in ${VPSC_WINDOWS_DEPS_PREFIX} "
    "(run launch-scripts/windows-deps.sh --build-dir ${CMAKE_BINARY_DIR}, then cmake again; setup.sh does both)")
  return()
endif()
message(STATUS "Windows programs: cross-built into ${CMAKE_BINARY_DIR}/windows (libraries: ${VPSC_WINDOWS_DEPS_PREFIX})")

set(windows_args
  -DCMAKE_TOOLCHAIN_FILE=${CMAKE_CURRENT_SOURCE_DIR}/mingw-w64-x86_64.cmake
  -DVPSC_WINDOWS_DEPS_PREFIX=${VPSC_WINDOWS_DEPS_PREFIX}
  -DVPSC_WINDOWS_INPUT_PROGRAMS=ON
  -DCMAKE_BUILD_TYPE=${CMAKE_BUILD_TYPE}
  -DCMAKE_INSTALL_PREFIX=${CMAKE_BINARY_DIR}/windows
  -DEigen3_DIR=${Eigen3_DIR})
foreach(lang C CXX)
  if(CMAKE_${lang}_COMPILER_LAUNCHER)
    list(APPEND windows_args -DCMAKE_${lang}_COMPILER_LAUNCHER=${CMAKE_${lang}_COMPILER_LAUNCHER})
  endif()
endforeach()

include(ExternalProject)
ExternalProject_Add(vpsc_windows_programs
  SOURCE_DIR ${PROJECT_SOURCE_DIR}
  BINARY_DIR ${CMAKE_BINARY_DIR}/windows-build
  CMAKE_GENERATOR Ninja
  CMAKE_ARGS ${windows_args}
  # The sources are this tree's: the inner build decides what changed, every time (a no-op when nothing did).
  BUILD_ALWAYS ON
  # Its output in build/components/windows/vpsc_windows_programs-prefix/src/*-stamp/*.log, shown on a failure.
  LOG_CONFIGURE ON LOG_BUILD ON LOG_INSTALL ON LOG_OUTPUT_ON_FAILURE ON
  INSTALL_COMMAND ${CMAKE_COMMAND} --install ${CMAKE_BINARY_DIR}/windows-build)
