# CMake toolchain for the input PC's Windows programs: Debian 12's MinGW-w64 cross compiler
# (g++-mingw-w64-x86-64-posix: the posix thread model, so std::thread and std::mutex work), 64-bit Windows.
# Used by launch-scripts/windows-deps.sh (yaml-cpp and SDL2 from Debian's source packages) and by the
# Windows build of this tree (components/windows/CMakeLists.txt). VPSC_WINDOWS_DEPS_PREFIX: where those
# libraries are installed (searched beside MinGW's own root; nothing of the Linux system is found).
set(CMAKE_SYSTEM_NAME Windows)
set(CMAKE_SYSTEM_PROCESSOR x86_64)
set(CMAKE_C_COMPILER x86_64-w64-mingw32-gcc-posix)
set(CMAKE_CXX_COMPILER x86_64-w64-mingw32-g++-posix)
set(CMAKE_RC_COMPILER x86_64-w64-mingw32-windres)
# try_compile re-reads this file in a fresh project: hand it the prefix.
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES VPSC_WINDOWS_DEPS_PREFIX)
set(CMAKE_FIND_ROOT_PATH /usr/x86_64-w64-mingw32 ${VPSC_WINDOWS_DEPS_PREFIX})
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
# Statically linked: the .exe files run on a Windows PC (and under Wine) without MinGW's runtime DLLs
# (libstdc++, libgcc, winpthread) beside them.
set(CMAKE_EXE_LINKER_FLAGS_INIT "-static")
