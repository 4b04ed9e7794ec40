#!/usr/bin/env bash
# The libraries the input PC's Windows programs link (yaml-cpp, SDL2), built for 64-bit Windows with Debian's
# MinGW-w64 cross compiler from Debian 12's own source packages -- the same source versions as the Linux
# packages installed here (libyaml-cpp-dev, libsdl2-dev) -- into BUILD_DIR/windows-deps/prefix, static
# libraries only. Debian ships no MinGW build of either. The sources come through apt-get with a private
# configuration in BUILD_DIR/windows-deps/apt (the system's apt configuration is not touched, no root needed);
# apt checks the archive's signature and every file's hash. setup.sh runs this when the cross compiler is
# installed; the main build then builds build/windows/*.exe (components/windows/CMakeLists.txt). Safe to run
# again: nothing is done while the prefix holds the wanted versions.
#   launch-scripts/windows-deps.sh [--build-dir DIR]    (default: the repository's build/)
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/.." && pwd)"
build_dir="$root/build"
while [ $# -gt 0 ]; do
  case "$1" in
    --build-dir) [ $# -ge 2 ] || { echo "windows-deps.sh: --build-dir needs a directory" >&2; exit 2; }
                 build_dir="$2"; shift 2 ;;
    -h|--help) sed -n '2,10p' "$0"; exit 0 ;;
    *) echo "windows-deps.sh: unknown option '$1' (valid: --build-dir DIR)" >&2; exit 2 ;;
  esac
done
for tool in x86_64-w64-mingw32-gcc-posix x86_64-w64-mingw32-g++-posix apt-get dpkg-source cmake ninja; do
  command -v "$tool" > /dev/null ||
    { echo "windows-deps.sh: '$tool' is missing (apt-get install g++-mingw-w64-x86-64-posix dpkg-dev cmake ninja-build)" >&2; exit 1; }
done
mkdir -p "$build_dir"
build_dir="$(cd "$build_dir" && pwd)"  # apt and CMake get absolute paths
deps="$build_dir/windows-deps"
prefix="$deps/prefix"
toolchain="$root/components/windows/mingw-w64-x86_64.cmake"
mkdir -p "$deps"
# One run at a time in a build directory (setup.sh from two shells).
exec 9> "$deps/.lock"
flock 9

# The wanted source versions: those of the Linux packages, so that both builds read the same library code;
# without the Linux package, whatever bookworm has now.
source_version() {  # $1 binary package: its source version ('' when not installed)
  dpkg-query -W -f='${db:Status-Status} ${source:Version}' "$1" 2> /dev/null | sed -n 's/^installed //p'
}
yaml_version="$(source_version libyaml-cpp-dev)"
sdl_version="$(source_version libsdl2-dev)"
# The stamp: what the prefix was built for (the wanted versions), from (the versions fetched) and how (the
# toolchain file and this script's build part).
stamp="$prefix/vpsc-windows-deps.txt"
wanted="wanted yaml-cpp=${yaml_version:-current} libsdl2=${sdl_version:-current}"
recipe_hash="$( (cat "$toolchain"; sed -n '/^# ---- build ----/,$p' "$0") | sha256sum | cut -c1-16)"
if [ -f "$stamp" ] && grep -qxF "$wanted" "$stamp" && grep -qxF "recipe $recipe_hash" "$stamp" &&
   [ -f "$prefix/lib/libyaml-cpp.a" ] && [ -f "$prefix/lib/libSDL2.a" ]; then
  echo "windows-deps.sh: $prefix is up to date ($(sed -n 's/^built //p' "$stamp"))"
  exit 0
fi

# ---- fetch: Debian's source packages through a private apt configuration ----
apt_dir="$deps/apt"
archive="http://deb.debian.org/debian"  # bookworm: the release whose Linux packages the build matches
mkdir -p "$apt_dir"/{lists/partial,cache/archives/partial,etc/preferences.d}
echo "deb-src [signed-by=/usr/share/keyrings/debian-archive-keyring.gpg] $archive bookworm main" \
  > "$apt_dir/etc/sources.list"
apt_opts=(-o "Dir::Etc::SourceList=$apt_dir/etc/sources.list" -o "Dir::Etc::SourceParts=/nonexistent"
          -o "Dir::Etc::Preferences=$apt_dir/etc/preferences" -o "Dir::Etc::PreferencesParts=$apt_dir/etc/preferences.d"
          -o "Dir::State::Lists=$apt_dir/lists" -o "Dir::Cache=$apt_dir/cache" -o "Debug::NoLocking=1")
echo "windows-deps.sh: fetching Debian's yaml-cpp ${yaml_version:-(current)} and libsdl2 ${sdl_version:-(current)} sources"
# Error-Mode=any (apt >= 2.6): a list that could not be fetched fails the update, where by default apt only
# warns "W: Failed to fetch" and exits 0 -- and the fetch below then blames missing versions or deb-src URIs.
apt-get "${apt_opts[@]}" -o APT::Update::Error-Mode=any -qq update > "$deps/update.log" 2>&1 ||
  { cat "$deps/update.log" >&2
    echo "windows-deps.sh: could not reach the Debian archive ($archive, bookworm's deb-src lists): is this" \
         "host offline, or does its apt configuration (APT_CONFIG, Acquire::http::Proxy) point somewhere dead?" >&2
    exit 1; }
src="$deps/src"
rm -rf "$src"
mkdir -p "$src"
fetch() { (cd "$src" && apt-get "${apt_opts[@]}" -qq source --download-only "$@"); }
if ! fetch "yaml-cpp${yaml_version:+=$yaml_version}" "libsdl2${sdl_version:+=$sdl_version}"; then
  # The archive keeps only a release's current version: after an update the Linux packages' may be gone.
  echo "windows-deps.sh: those versions are not in the archive any more; taking its current ones" \
       "(apt-get upgrade brings the Linux packages to the same)" >&2
  rm -rf "$src" && mkdir -p "$src"
  fetch yaml-cpp libsdl2
fi
dsc_version() {  # $1 source package: the version of the .dsc fetched
  local dsc
  dsc="$(ls "$src/$1"_*.dsc)"
  sed -n 's/^Version: //p' "$dsc"
}
fetched_yaml="$(dsc_version yaml-cpp)" fetched_sdl="$(dsc_version libsdl2)"
# Unpacked with Debian's patches applied (format 3.0 quilt), as Debian builds them.
(cd "$src" && dpkg-source -q -x "yaml-cpp_${fetched_yaml#*:}.dsc" yaml-cpp &&
   dpkg-source -q -x "libsdl2_${fetched_sdl#*:}.dsc" libsdl2) > "$deps/unpack.log" 2>&1 ||
  { cat "$deps/unpack.log" >&2; echo "windows-deps.sh: could not unpack the sources in $src" >&2; exit 1; }

# ---- build ----
# Static libraries only; the options leave out what a console program reading a gamepad does not use.
# SDL's video subsystem stays: its Windows joystick code needs SDL's hidden helper window for device events.
rm -rf "$prefix" "$deps/build"
cross=(-G Ninja -DCMAKE_TOOLCHAIN_FILE="$toolchain" -DVPSC_WINDOWS_DEPS_PREFIX="$prefix"
       -DCMAKE_BUILD_TYPE=Release -DCMAKE_INSTALL_PREFIX="$prefix")
build_one() {  # $1 name, $2 source dir, then CMake options
  local name="$1" dir="$2" log="$deps/build-$1.log"
  shift 2
  echo "windows-deps.sh: building $name for Windows (log: $log)"
  { cmake -S "$dir" -B "$deps/build/$name" "${cross[@]}" "$@" &&
    cmake --build "$deps/build/$name" --parallel "$(nproc)" &&
    cmake --install "$deps/build/$name"; } > "$log" 2>&1 ||
    { tail -n 30 "$log" >&2; echo "windows-deps.sh: building $name failed (log: $log)" >&2; exit 1; }
}
build_one yaml-cpp "$src/yaml-cpp" -DYAML_CPP_BUILD_TESTS=OFF -DYAML_CPP_BUILD_TOOLS=OFF \
  -DYAML_CPP_BUILD_CONTRIB=OFF -DYAML_BUILD_SHARED_LIBS=OFF
build_one libsdl2 "$src/libsdl2" -DSDL_SHARED=OFF -DSDL_STATIC=ON -DSDL_TEST=OFF -DSDL_AUDIO=OFF -DSDL_RENDER=OFF
printf '%s\nbuilt yaml-cpp %s, libsdl2 %s\nrecipe %s\n' "$wanted" "$fetched_yaml" "$fetched_sdl" "$recipe_hash" > "$stamp"
echo "windows-deps.sh: installed yaml-cpp $fetched_yaml and libsdl2 $fetched_sdl for Windows in $prefix"
