#!/usr/bin/env bash
# Installs the Debian 12 packages vpsc needs (only those missing; sudo when not root), then configures a
# Release build in build/ and builds it with all cores. Safe to run again: it does only what is left to do.
#   launch-scripts/setup.sh [--build-dir DIR] [--build-type Release|Debug|RelWithDebInfo]
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/.." && pwd)"
build_dir="$root/build"
build_type="Release"
while [ $# -gt 0 ]; do
  case "$1" in
    --build-dir) build_dir="$2"; shift 2 ;;
    --build-type) build_type="$2"; shift 2 ;;
    -h|--help) sed -n '2,4p' "$0"; exit 0 ;;
    *) echo "setup.sh: unknown option '$1' (valid: --build-dir DIR, --build-type TYPE)" >&2; exit 2 ;;
  esac
done
case "$build_type" in
  Release|Debug|RelWithDebInfo) ;;
  *) echo "setup.sh: --build-type must be Release, Debug or RelWithDebInfo, got '$build_type'" >&2; exit 2 ;;
esac

# Toolchain, the libraries of the solver (Eigen, NLopt, urdfdom, FCL, yaml-cpp), Cyclone DDS (C library, idlc,
# ddsperf), the test framework and what the test scripts use.
packages=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev libnlopt-dev liburdfdom-dev libfcl-dev libyaml-cpp-dev
  cyclonedds-dev cyclonedds-tools
  libssl-dev   # start-up check that a DDS Security private key is its certificate's
  libopencv-dev libopencv-contrib-dev   # ArUco marker detection (OpenCV 4.6's aruco is in contrib)
  libegl-dev libopengl-dev libgl-dev libegl-mesa0 libgl1-mesa-dri   # vpsc-camera-sim: headless OpenGL (llvmpipe)
  libwebsocketpp-dev libasio-dev nlohmann-json3-dev   # vpsc-foxglove-bridge: the Foxglove WebSocket protocol (header-only)
  libsdl2-dev                    # vpsc-input-device's gamepad (SDL2's game-controller API)
  libspnav-dev spacenavd         # vpsc-input-device's SpaceMouse (libspnav, and the daemon it talks to)
  libgtest-dev
  python3 iproute2   # test/benchmark scripts: result analysis, network namespaces for the two-host test
  g++-mingw-w64-x86-64-posix   # the input PC's Windows programs (build/windows/*.exe: windows-deps.sh)
  wine wine64                  # ... run under Wine in a test (wine: the `wine` command; wine64: the 64-bit loader)
  clang libclang-rt-14-dev     # the fuzz targets (libFuzzer, tests/fuzz)
  openssl                      # DDS Security material (launch-scripts/security.sh and its test)
  fastddsgen libfastrtps-dev libfastcdr-dev   # a test reads the graph with Fast DDS, built from idl/
  chromium   # the operator console's browser tests (headless, driven by playwright-core: tests/console-check)
)
# The reference MCAP reader's test runs on Node.js with npm (tests/mcap-check). Installed only when there is no
# npm yet: NodeSource's nodejs package provides npm itself and conflicts with Debian's npm package.
node_packages=(nodejs npm)

installed() { dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q "install ok installed"; }
apt_updated=0
apt_install() {  # install PACKAGE... with apt-get (through sudo when not root), updating the lists once
  local sudo_cmd=()
  if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null || { echo "setup.sh: not root and no sudo; install: $*" >&2; exit 1; }
    sudo_cmd=(sudo)
  fi
  [ "$apt_updated" = 1 ] || { "${sudo_cmd[@]}" apt-get update -qq; apt_updated=1; }
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "$@"
}

missing=()
for p in "${packages[@]}"; do installed "$p" || missing+=("$p"); done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup.sh: installing ${missing[*]}"
  apt_install "${missing[@]}"
else
  echo "setup.sh: all Debian packages present"
fi
# nodejs, then npm, one at a time: where NodeSource's apt repository is configured its nodejs brings npm, and
# asking apt for Debian's npm beside it would fail.
for p in "${node_packages[@]}"; do
  command -v npm >/dev/null && break  # npm there (Debian's, or inside NodeSource's nodejs): nothing to add
  installed "$p" || { echo "setup.sh: installing $p (the reference MCAP reader's test)"; apt_install "$p"; }
done

# The Windows programs' libraries (yaml-cpp, SDL2 from Debian's source packages), before the configure that
# looks for them; a no-op once built. Without them (no network for the sources) the Linux build goes on and
# the Wine test fails saying what is missing.
if command -v x86_64-w64-mingw32-g++-posix > /dev/null; then
  "$here/windows-deps.sh" --build-dir "$build_dir" ||
    echo "setup.sh: WARNING: the Windows programs' libraries were not built (above); build/windows/*.exe will be missing" >&2
fi
cmake -S "$root" -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE="$build_type"
cmake --build "$build_dir" --parallel "$(nproc)"
echo "setup.sh: built in $build_dir"
