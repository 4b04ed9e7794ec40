#!/usr/bin/env bash
# The input side's DDS part compiles for Windows (a ctest): every source of vpsc-input-bridge that the Windows
# build (components/windows, build/windows/*.exe) does not already compile and link -- the DDS runtime and the
# bridge, with their _WIN32 branches -- through the MinGW-w64 cross compiler (Debian's g++-mingw-w64-x86-64-posix)
# with -fsyntax-only, against Cyclone DDS's own headers (which carry their Windows branches) and the generated
# topic header. Not a build: Cyclone DDS 0.10 has no MinGW build and there is no Windows library of it here to
# link (the bridge on Windows is the vcpkg/MSVC build, docs/deployment.md). The DDS-free sources (base, the
# packet, UDP, the scenario, the program runtime, vpsc-input-send, vpsc-input-device) are linked into .exe
# files and run under Wine instead (windows_wine.sh). Skipped (77) without the cross compiler.
#   windows_syntax_check.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
src="$1" build="$2"
cxx=x86_64-w64-mingw32-g++-posix
command -v "$cxx" >/dev/null || { echo "windows_syntax_check: skipped: no $cxx (apt-get install g++-mingw-w64-x86-64-posix)"; exit 77; }
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
# Cyclone's headers as installed (its generated features.h lives in the multiarch directory), Eigen and
# yaml-cpp (header-only use here); a shim for a header Cyclone spells with capitals (MinGW's is lower-case).
cp -r /usr/include/dds "$tmp/dds"
cp "$(find /usr/include -path '*dds/features.h' | head -1)" "$tmp/dds/features.h"
ln -s /usr/include/eigen3/Eigen "$tmp/Eigen"
ln -s /usr/include/yaml-cpp "$tmp/yaml-cpp"
echo '#include <versionhelpers.h>' > "$tmp/VersionHelpers.h"
n=0
for f in components/runtime/dds.cpp components/runtime/node.cpp components/runtime/security_identity.cpp \
         components/input/operator_input.cpp \
         components/vpsc-input-bridge/main.cpp components/vpsc-input-bridge/input_bridge_params.cpp; do
  "$cxx" -std=c++17 -fsyntax-only -Wall -Wextra -I"$src/components/runtime" -I"$src/components/input" \
    -I"$src/solver/base/include" -I"$src/solver/formats" -I"$build/idl" -I"$tmp" "$src/$f" || { echo "windows_syntax_check: $f does not compile for Windows"; exit 1; }
  n=$((n + 1))
done
echo "windows_syntax_check: $n DDS-side input sources compile for Windows (MinGW-w64, -fsyntax-only)"
