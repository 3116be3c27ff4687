#!/usr/bin/env bash
# Builds the fuzz targets (tests/fuzz) with clang's libFuzzer, AddressSanitizer and UndefinedBehaviorSanitizer, and
# runs each for a time budget (docs/design/hardening.md).
# Usage: scripts/fuzz.sh [SECONDS] [TARGET ...]
#   SECONDS  per target (default 600); TARGET: mat, image, yaml, hdf5, caffemodel, scene_json, detections_json,
#            pddl, plan, tables (default: every one)
# Each target starts from its committed corpus (tests/fuzz/corpus/<target>) and keeps the inputs that reached new
# code in build-fuzz/corpus/<target>. A crash, a broken contract (tests/fuzz/fuzz_input.h), a hang of over 30 s, a
# leak or an allocation of over 1 GiB stops the target and leaves its input in build-fuzz/findings/<target>/: copy it
# into tests/fuzz/regressions/<target>/ with the fix, so test_fuzz replays it in every build. The table of
# executions and coverage goes to build-fuzz/fuzz_summary.md. $AFFCTX_FUZZ_JOBS targets run at once (default 2).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
seconds=600
if [ $# -gt 0 ] && [[ "$1" =~ ^[0-9]+$ ]]; then seconds="$1"; shift; fi
all_targets=(mat image yaml hdf5 caffemodel scene_json detections_json pddl plan tables)
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=("${all_targets[@]}")
for t in "${targets[@]}"; do
  [ -f "$root/tests/fuzz/fuzz_$t.cpp" ] || { echo "fuzz.sh: no target '$t' (known: ${all_targets[*]})" >&2; exit 2; }
done
"$root/scripts/install_deps.sh" --clang

build="${AFFCTX_FUZZ_BUILD_DIR:-$root/build-fuzz}"
configure=(-DCMAKE_BUILD_TYPE=RelWithDebInfo
           "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -march=native" "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O1 -g1 -march=native"
           -DAFFCTX_SANITIZE=address,undefined -DAFFCTX_FUZZ=ON -DAFFCTX_BUILD_BENCHMARKS=OFF)
# The compiler and the generator are chosen once, when the folder is new (naming the compiler again would make
# CMake discard the cache and rebuild everything).
if [ ! -f "$build/CMakeCache.txt" ]; then
  configure+=(-DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++)
  command -v ninja >/dev/null && configure+=(-G Ninja)
fi
if command -v ccache >/dev/null; then
  configure+=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
  export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$root}"
fi
cmake -S "$root" -B "$build" "${configure[@]}" >/dev/null
build_targets=()
for t in "${targets[@]}"; do build_targets+=(--target "fuzz_$t"); done
cmake --build "$build" -j "$(nproc 2>/dev/null || echo 2)" "${build_targets[@]}"

# allocator_may_return_null=1: a C library's malloc of an impossible size (HDF5 trusting a corrupt size field asks
# for exabytes) returns NULL, as glibc's does in a normal build, and the library reports an error; an impossible
# `new` in our code still stops the run, and -malloc_limit_mb catches any possible allocation over 1 GiB.
export ASAN_OPTIONS="detect_leaks=1:allocator_may_return_null=1:detect_stack_use_after_return=1:suppressions=$root/tests/sanitize/asan.supp"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:suppressions=$root/tests/sanitize/ubsan.supp"
export LSAN_OPTIONS="suppressions=$root/tests/sanitize/lsan.supp:print_suppressions=0"

# run_target NAME: one libFuzzer run; its log in logs/NAME.log, exit status in logs/NAME.status.
run_target() {
  local t="$1" dict=()
  mkdir -p "$build/corpus/$t" "$build/findings/$t" "$build/logs"
  case "$t" in
    scene_json|detections_json) dict=("-dict=$root/tests/fuzz/dict/json.dict") ;;
    pddl|plan) dict=("-dict=$root/tests/fuzz/dict/pddl.dict") ;;
    yaml) dict=("-dict=$root/tests/fuzz/dict/yaml.dict") ;;
  esac
  local status=0 start
  start=$(date +%s)
  (cd "$build/corpus" && "$build/tests/fuzz_$t" -max_total_time="$seconds" -timeout=30 -rss_limit_mb=3072 \
     -malloc_limit_mb=1024 -max_len=65536 -print_final_stats=1 -close_fd_mask=1 \
     -artifact_prefix="$build/findings/$t/" ${dict[@]+"${dict[@]}"} \
     "$build/corpus/$t" "$root/tests/fuzz/corpus/$t") >"$build/logs/$t.log" 2>&1 || status=$?
  echo "$status" >"$build/logs/$t.status"
  echo $(($(date +%s) - start)) >"$build/logs/$t.seconds"
}

jobs="${AFFCTX_FUZZ_JOBS:-2}"
echo "fuzz.sh: ${#targets[@]} targets, $seconds s each, $jobs at a time (logs in $build/logs)"
running=0
for t in "${targets[@]}"; do
  if [ "$running" -ge "$jobs" ]; then wait -n || true; running=$((running - 1)); fi
  echo "fuzz.sh: $t"
  run_target "$t" &
  running=$((running + 1))
done
wait

summary="$build/fuzz_summary.md"
failed=0
{
  echo "| target | seconds | executions | exec/s | coverage (edges) | features | corpus | result |"
  echo "|---|---:|---:|---:|---:|---:|---:|---|"
  for t in "${targets[@]}"; do
    log="$build/logs/$t.log"
    execs=$(grep -oE 'stat::number_of_executed_units: +[0-9]+' "$log" | tail -n 1 | grep -oE '[0-9]+$' || echo "?")
    rate=$(grep -oE 'stat::average_exec_per_sec: +[0-9]+' "$log" | tail -n 1 | grep -oE '[0-9]+$' || echo "?")
    last=$(grep -E '^#[0-9]+' "$log" | tail -n 1)
    cov=$(grep -oE 'cov: [0-9]+' <<<"$last" | grep -oE '[0-9]+' || echo "?")
    ft=$(grep -oE 'ft: [0-9]+' <<<"$last" | grep -oE '[0-9]+' || echo "?")
    corpus=$(grep -oE 'corp: [0-9]+' <<<"$last" | grep -oE '[0-9]+' || echo "?")
    if [ "$(cat "$build/logs/$t.status")" = 0 ]; then result="clean"; else
      result="FINDING: $(ls "$build/findings/$t" | head -n 1)"; failed=1; fi
    echo "| $t | $(cat "$build/logs/$t.seconds") | $execs | $rate | $cov | $ft | $corpus | $result |"
  done
} >"$summary"
cat "$summary"
[ "$failed" = 0 ] || { echo "fuzz.sh: findings above; each log's end says what (build-fuzz/logs/<target>.log)" >&2; exit 1; }
