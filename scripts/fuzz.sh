#!/usr/bin/env bash
# Builds the fuzz targets (tests/fuzz) with clang's libFuzzer, AddressSanitizer and UndefinedBehaviorSanitizer, and
# runs each for a time budget (docs/design/hardening.md).
# Usage: scripts/fuzz.sh [SECONDS] [TARGET ...]
#   SECONDS  per target (default 600); TARGET: mat, image, yaml, hdf5, caffemodel, scene_json, detections_json,
#            pddl, plan, tables (default: every one)
# Each target starts from its committed corpus (tests/fuzz/corpus/<target>) and keeps the inputs that reached new
# code in build-fuzz/corpus/<target>. A crash, a broken contract (tests/fuzz/fuzz_input.h), a hang of over 30 s, a
# leak, or an allocation of over 1 GiB (for the targets reading HDF5: over 3 GiB resident) stops the target and
# leaves its input in build-fuzz/findings/<target>/: copy it into tests/fuzz/regressions/<target>/ with the fix, so
# test_fuzz replays it in every build. The table of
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
build_targets=()
for t in "${targets[@]}"; do build_targets+=(--target "fuzz_$t"); done
# Through scripts/build.sh (Ninja and ccache where installed); the compiler comes from $CC/$CXX, which CMake reads
# only when the folder is new.
flags="-O1 -g1 -march=native"
CC=clang CXX=clang++ AFFCTX_BUILD_DIR="$build" "$root/scripts/build.sh" "${build_targets[@]}" \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="$flags" -DCMAKE_C_FLAGS_RELWITHDEBINFO="$flags" \
  -DAFFCTX_SANITIZE=address,undefined -DAFFCTX_FUZZ=ON -DAFFCTX_BUILD_BENCHMARKS=OFF

source "$root/scripts/sanitizer_options.sh"

# run_target NAME: one libFuzzer run; its log in logs/NAME.log, exit status in logs/NAME.status.
run_target() {
  local t="$1" dict=()
  mkdir -p "$build/corpus/$t" "$build/findings/$t" "$build/logs"
  # HDF5 1.10.8 reserves what a damaged metadata block's size field says (up to 4 GB for a 32-bit field) before it
  # reads the block; our driver refuses the read past the file's end (datasets/hdf5_file.h), so that memory is never
  # touched and the reader fails with a named error. For the targets that read HDF5 the limit is on memory used
  # (-rss_limit_mb), not on one untouched reservation.
  local malloc_limit=1024
  case "$t" in hdf5|mat) malloc_limit=1048576 ;; esac
  case "$t" in
    scene_json|detections_json) dict=("-dict=$root/tests/fuzz/dict/json.dict") ;;
    pddl|plan) dict=("-dict=$root/tests/fuzz/dict/pddl.dict") ;;
    yaml) dict=("-dict=$root/tests/fuzz/dict/yaml.dict") ;;
  esac
  local status=0 start
  start=$(date +%s)
  (cd "$build/corpus" && "$build/tests/fuzz_$t" -max_total_time="$seconds" -timeout=30 -rss_limit_mb=3072 \
     -malloc_limit_mb="$malloc_limit" -max_len=65536 -print_final_stats=1 -close_fd_mask=1 \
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
