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

launcher=()
if command -v ccache >/dev/null; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
  export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$root}"
fi
supp="$root/tests/sanitize"

# configure_and_build DIR SANITIZERS [cmake argument for a new folder ...]: the compiler and the generator are
# chosen once, when the folder is new (naming the compiler again would make CMake discard the cache).
configure_and_build() {
  local dir="$1" sanitizers="$2"; shift 2
  local new=()
  if [ ! -f "$dir/CMakeCache.txt" ]; then
    new=("$@")
    command -v ninja >/dev/null && new+=(-G Ninja)
  fi
  local flags="-O2 -g1 -march=native"
  cmake -S "$root" -B "$dir" ${new[@]+"${new[@]}"} ${launcher[@]+"${launcher[@]}"} \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="$flags" \
    -DCMAKE_C_FLAGS_RELWITHDEBINFO="$flags" -DAFFCTX_SANITIZE="$sanitizers" -DAFFCTX_BUILD_BENCHMARKS=OFF \
    -DAFFCTX_TEST_TIMEOUT=3600 >/dev/null
  cmake --build "$dir" -j "$(nproc 2>/dev/null || echo 2)"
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
  # allocator_may_return_null=1: a C library's malloc of an impossible size (HDF5 trusting a corrupt size field in
  # a fuzz regression asks for exabytes) returns NULL, as glibc's does in a normal build, and the library reports
  # the error; a `new` that fails in our code still stops the test.
  export ASAN_OPTIONS="detect_leaks=1:allocator_may_return_null=1:detect_stack_use_after_return=1:check_initialization_order=1:strict_init_order=1:strict_string_checks=1:halt_on_error=1:suppressions=$supp/asan.supp"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:suppressions=$supp/ubsan.supp"
  export LSAN_OPTIONS="suppressions=$supp/lsan.supp:print_suppressions=0"
  # Open MPI's plugins stay loaded to the end, so that what they keep is attributed to them (tests/sanitize/lsan.supp).
  export OMPI_MCA_mca_base_component_disable_dlclose=1
  run_suite "$dir" "$@" || status=1
  unset ASAN_OPTIONS UBSAN_OPTIONS LSAN_OPTIONS OMPI_MCA_mca_base_component_disable_dlclose
fi
if [ "$mode" = thread ] || [ "$mode" = all ]; then
  dir="${AFFCTX_TSAN_BUILD_DIR:-$root/build-tsan}"
  echo "sanitize.sh: ThreadSanitizer build (clang, LLVM OpenMP + Archer) in $dir"
  configure_and_build "$dir" thread -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++
  archer="$(clang++ -print-resource-dir)/../../libarcher.so"
  [ -f "$archer" ] || archer="$(ls /usr/lib/llvm-*/lib/libarcher.so 2>/dev/null | head -n 1)"
  [ -f "$archer" ] || { echo "sanitize.sh: libarcher.so not found (Debian: libomp-14-dev)" >&2; exit 1; }
  export OMP_TOOL_LIBRARIES="$archer"
  # ignore_noninstrumented_modules: no report from inside a library built without TSan (the OpenMP runtime, Open
  # MPI, HDF5, OpenCV), whose own synchronisation TSan cannot see; a race in our code is still reported. An impossible
  # C malloc returns NULL, as under ASan above.
  export TSAN_OPTIONS="suppressions=$supp/tsan.supp:ignore_noninstrumented_modules=1:allocator_may_return_null=1:halt_on_error=0:second_deadlock_stack=1:history_size=4"
  run_suite "$dir" "$@" || status=1
  unset OMP_TOOL_LIBRARIES TSAN_OPTIONS
fi
[ "$status" = 0 ] && echo "sanitize.sh: $mode: the whole suite passed, no sanitizer report"
exit "$status"
