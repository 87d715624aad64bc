#!/usr/bin/env bash
# The installed package as a separate project sees it: installs the built tree BUILD_DIR into a
# fresh prefix (BUILD_DIR/check-install/prefix), configures and builds examples/ against it with
# find_package(duet REQUIRED), and runs both examples on $DUET_DATA (a few frames: seconds).
# Needs a built tree (`cmake --build BUILD_DIR` first; `make test` does). Exits 77 (CTest's
# skip) after building when the data are absent. Usage: scripts/check-install.sh [BUILD_DIR]
set -euo pipefail
source_dir=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:-build}" && pwd)
data=${DUET_DATA:-$source_dir/../shared/data}
work=$build/check-install
prefix=$work/prefix

cache_value() { sed -n "s/^$1:[A-Z]*=//p" "$build/CMakeCache.txt"; }
if [[ ! -x $build/duet ]]; then
  echo "check-install: $build holds no built duet; build it first" >&2
  exit 1
fi

# The examples are compiled as duet was: same compiler (and launcher), same sanitizers.
compiler=$(cache_value CMAKE_CXX_COMPILER)
launcher=$(cache_value CMAKE_CXX_COMPILER_LAUNCHER)
flags=""
if [[ $(cache_value DUET_SANITIZE) == ON ]]; then flags="-fsanitize=address,undefined"; fi

rm -rf "$prefix"
mkdir -p "$work"
cmake --install "$build" --prefix "$prefix" >"$work/install.log" 2>&1 ||
  { cat "$work/install.log" >&2; exit 1; }
for f in duetConfig.cmake duetConfigVersion.cmake duetTargets.cmake duet.hpp; do
  [[ -n $(find "$prefix" -name "$f") ]] || { echo "check-install: no $f installed" >&2; exit 1; }
done

cmake -S "$source_dir/examples" -B "$work/examples" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_CXX_COMPILER="$compiler" \
  ${launcher:+-DCMAKE_CXX_COMPILER_LAUNCHER="$launcher"} -DCMAKE_CXX_FLAGS="$flags" \
  -DCMAKE_EXE_LINKER_FLAGS="$flags" >"$work/configure.log" 2>&1 ||
  { cat "$work/configure.log" >&2; exit 1; }
cmake --build "$work/examples"

if [[ ! -d $data/hhi || ! -f $data/cmu/18_01.bvh || ! -f $data/cmu/19_01.bvh ]]; then
  echo "check-install: built; not run: $data lacks hhi/ or cmu/18_01.bvh, 19_01.bvh"
  exit 77
fi
out=$work/out
rm -rf "$out"
mkdir -p "$out"
"$work/examples/respond_clip" "$data/hhi" "$out/response.csv"
"$work/examples/track_video" "$data/cmu" "$out/track.csv" 6
for f in response.csv track.csv; do
  [[ $(wc -l <"$out/$f") -gt 1 ]] || { echo "check-install: $out/$f is empty" >&2; exit 1; }
done
echo "check-install: installed, built against and ran both examples ($out)"
