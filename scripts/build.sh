#!/usr/bin/env bash
# Configures and builds affctx (Release) in build/ (or $AFFCTX_BUILD_DIR).
# Usage: scripts/build.sh [--target NAME ...] [cmake argument ...]
#   --target NAME  build only NAME (scripts/quickstart.sh builds `affctx`; default: every target, the tests and the
#                  benchmark programs included, as scripts/test.sh needs)
# Ninja and ccache are used when installed (scripts/install_deps.sh installs both): Ninja schedules the two cores
# without make's gaps, and ccache makes a rebuild of unchanged files (a new clone, a wiped build folder) a copy.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${AFFCTX_BUILD_DIR:-$root/build}"
jobs="$(nproc 2>/dev/null || echo 2)"
targets=()
cmake_args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --target) [ $# -ge 2 ] || { echo "build.sh: --target needs a name" >&2; exit 2; }; targets+=(--target "$2"); shift 2 ;;
    *) cmake_args+=("$1"); shift ;;
  esac
done
configure=(-DCMAKE_BUILD_TYPE=Release)
# The generator is chosen once, when the folder is new (CMake refuses to change it later).
if [ ! -f "$build/CMakeCache.txt" ] && command -v ninja >/dev/null; then configure+=(-G Ninja); fi
if command -v ccache >/dev/null; then
  configure+=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
  # Paths below the checkout are hashed relative to it, so that two clones share their cached objects.
  export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$root}"
fi
cmake -S "$root" -B "$build" "${configure[@]}" ${cmake_args[@]+"${cmake_args[@]}"} >/dev/null
cmake --build "$build" -j "$jobs" ${targets[@]+"${targets[@]}"}
