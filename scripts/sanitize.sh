#!/usr/bin/env bash
# Builds affctx with the sanitizers and runs the whole test suite under them (docs/design/hardening.md).
# Usage: scripts/sanitize.sh [address|thread|all] [ctest argument ...]
#   address  AddressSanitizer + UndefinedBehaviorSanitizer (and LeakSanitizer), GCC, in build-asan/
#   thread   ThreadSanitizer, clang with LLVM's OpenMP and its Archer tool (so that TSan understands OpenMP's
#            barriers and locks), in build-tsan/
#   all      both, one after the other (the default)
# Any report fails the test it came from: undefined behaviour and memory errors stop the program at once, a leak or a
# data race makes it exit non-zero. Both builds keep assertions on (Eigen's index checks among them) and compile for
# the host's vector instructions, as the Release build does, so the kernels under test are the ones that run.
# Findings the project cannot fix (inside third-party libraries) are suppressed in tests/sanitize/*.supp, each
# with the reason. $AFFCTX_SANITIZE_JOBS sets ctest's parallelism (default 2).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
mode="all"
if [ $# -gt 0 ] && [[ "$1" =~ ^(address|thread|all)$ ]]; then mode="$1"; shift; fi
"$root/scripts/install_deps.sh" --browser --clang

# configure_and_build DIR SANITIZERS: through scripts/build.sh (Ninja and ccache where installed; the compiler comes
# from $CC/$CXX, which CMake reads only when the folder is new).
configure_and_build() {
  local dir="$1" sanitizers="$2" flags="-O2 -g1 -march=native"
  AFFCTX_BUILD_DIR="$dir" "$root/scripts/build.sh" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="$flags" -DCMAKE_C_FLAGS_RELWITHDEBINFO="$flags" \
    -DAFFCTX_SANITIZE="$sanitizers" -DAFFCTX_BUILD_BENCHMARKS=OFF -DAFFCTX_TEST_TIMEOUT=3600
}

run_suite() {
  local dir="$1"; shift
  echo "sanitize.sh: running the test suite in $dir"
  (cd "$dir" && ctest --output-on-failure -j "${AFFCTX_SANITIZE_JOBS:-2}" --timeout 3600 "$@")
}

status=0
if [ "$mode" = address ] || [ "$mode" = all ]; then
  dir="${AFFCTX_ASAN_BUILD_DIR:-$root/build-asan}"
  echo "sanitize.sh: AddressSanitizer + UndefinedBehaviorSanitizer build in $dir"
  configure_and_build "$dir" address,undefined
  source "$root/scripts/sanitizer_options.sh"
  export ASAN_OPTIONS="$ASAN_OPTIONS:check_initialization_order=1:strict_init_order=1:strict_string_checks=1:halt_on_error=1"
  # Open MPI's plugins stay loaded to the end, so that what they keep is attributed to them (tests/sanitize/lsan.supp).
  export OMPI_MCA_mca_base_component_disable_dlclose=1
  run_suite "$dir" "$@" || status=1
  unset ASAN_OPTIONS UBSAN_OPTIONS LSAN_OPTIONS OMPI_MCA_mca_base_component_disable_dlclose
fi
if [ "$mode" = thread ] || [ "$mode" = all ]; then
  dir="${AFFCTX_TSAN_BUILD_DIR:-$root/build-tsan}"
  echo "sanitize.sh: ThreadSanitizer build (clang, LLVM OpenMP + Archer) in $dir"
  CC=clang CXX=clang++ configure_and_build "$dir" thread
  archer="$(clang++ -print-resource-dir)/../../libarcher.so"
  [ -f "$archer" ] || archer="$(ls /usr/lib/llvm-*/lib/libarcher.so 2>/dev/null | head -n 1)"
  [ -f "$archer" ] || { echo "sanitize.sh: libarcher.so not found (Debian: libomp-14-dev)" >&2; exit 1; }
  export OMP_TOOL_LIBRARIES="$archer"
  # ignore_noninstrumented_modules: no report from inside a library built without TSan (the OpenMP runtime, Open
  # MPI, HDF5, OpenCV), whose own synchronisation TSan cannot see; a race in our code is still reported. An impossible
  # C malloc returns NULL, as under ASan (scripts/sanitizer_options.sh).
  export TSAN_OPTIONS="suppressions=$root/tests/sanitize/tsan.supp:ignore_noninstrumented_modules=1:allocator_may_return_null=1:halt_on_error=0:second_deadlock_stack=1:history_size=4"
  run_suite "$dir" "$@" || status=1
  unset OMP_TOOL_LIBRARIES TSAN_OPTIONS
fi
[ "$status" = 0 ] && echo "sanitize.sh: $mode: the whole suite passed, no sanitizer report"
exit "$status"
