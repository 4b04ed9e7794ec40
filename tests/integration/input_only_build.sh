#!/usr/bin/env bash
# The input side builds alone (a ctest): configure with -DVPSC_INPUT_ONLY=ON in a fresh directory, build,
# and check that the two executables need none of the solver's libraries and answer --help.
#   input_only_build.sh SOURCE_DIR
set -euo pipefail
src="$1"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
cmake -S "$src" -B "$tmp" -G Ninja -DVPSC_INPUT_ONLY=ON -DCMAKE_BUILD_TYPE=Release > "$tmp/configure.log" 2>&1 ||
  { cat "$tmp/configure.log"; exit 1; }
cmake --build "$tmp" --parallel 2 > "$tmp/build.log" 2>&1 || { tail -30 "$tmp/build.log"; exit 1; }
targets=$(ls "$tmp/components" | grep '^vpsc-' | paste -sd' ' -)
[ "$targets" = "vpsc-input-bridge vpsc-input-device vpsc-input-send" ] || { echo "built: $targets"; exit 1; }
for exe in vpsc-input-bridge vpsc-input-send vpsc-input-device; do
  if ldd "$tmp/components/$exe" | grep -Ei 'nlopt|urdf|fcl|gtest'; then echo "$exe links a solver library"; exit 1; fi
  "$tmp/components/$exe" --help | head -1
done
echo "input-only build: vpsc-input-bridge, vpsc-input-send and vpsc-input-device, needing only Cyclone DDS, Eigen and yaml-cpp (and OpenSSL's libcrypto if found)"
