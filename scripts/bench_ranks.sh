#!/usr/bin/env bash
# Training and evaluation throughput on this machine at one and two workers, measured back to back in one run:
#   scripts/bench_ranks.sh [IMAGES=600] [CONFIG=configs/affcontext_cpu.yaml]
# Trains CONFIG for IMAGES images (solver.iterations counts images of its base batch) three ways: 1 rank x 1
# OpenMP thread, 1 rank x 2 threads, 2 ranks x 1 thread (affctx train --ranks 2), each from scratch into a scratch
# folder, and prints images/s; then evaluates the 2-rank run's weights on 100 test frames with --workers 1 and 2
# (the scores must agree). The sample cache is filled before the first timing. Prints lscpu's model and the load,
# and first what the cores give at all (build/tests/bench_cores: an FMA loop and a memory triad on one thread and
# on every core at once): the ceiling no number of ranks can pass here.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
images="${1:-600}"
config="${2:-configs/affcontext_cpu.yaml}"
bin="${AFFCTX_BUILD_DIR:-$root/build}/affctx"
scratch="$(mktemp -d /tmp/affctx_bench_ranks.XXXXXX)"
trap 'rm -rf "$scratch"' EXIT

echo "machine: $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores; load before: $(cut -d' ' -f1-3 /proc/loadavg)"
common=(--config "$config" --set checkpoint.interval=100000000 --set log.interval=100000)
rate() { sed -n 's/.* s (\([0-9.]*\) images\/s.*/\1/p' "$1" | tail -1; }
seconds() { sed -n 's/^iterations .* in \([0-9.]*\) s .*/\1/p' "$1" | tail -1; }

cores_bench="$(dirname "$bin")/tests/bench_cores"
if [ -x "$cores_bench" ]; then
  printf '\nwhat the cores give at once (%s):\n' "$cores_bench"
  "$cores_bench" --seconds 2
else
  echo "($cores_bench not built: configure with -DAFFCTX_BUILD_BENCHMARKS=ON for the cores' ceiling)"
fi

echo "filling the sample cache (once)"
OMP_NUM_THREADS=1 "$bin" train "${common[@]}" --set solver.iterations=1 --out "$scratch/warm" > "$scratch/warm.log" 2>&1 \
  || { cat "$scratch/warm.log" >&2; exit 1; }
common+=(--set "solver.iterations=$images")

printf '\n| training, %s images | threads per rank | seconds | images/s |\n|---|---:|---:|---:|\n' "$images"
OMP_NUM_THREADS=1 "$bin" train "${common[@]}" --out "$scratch/r1t1" > "$scratch/r1t1.log" 2>&1
printf '| 1 rank | 1 | %s | %s |\n' "$(seconds "$scratch/r1t1.log")" "$(rate "$scratch/r1t1.log")"
OMP_NUM_THREADS=2 "$bin" train "${common[@]}" --out "$scratch/r1t2" > "$scratch/r1t2.log" 2>&1
printf '| 1 rank | 2 | %s | %s |\n' "$(seconds "$scratch/r1t2.log")" "$(rate "$scratch/r1t2.log")"
OMP_NUM_THREADS=1 "$bin" train "${common[@]}" --ranks 2 --out "$scratch/r2t1" > "$scratch/r2t1.log" 2>&1
printf '| 2 ranks | 1 | %s | %s |\n' "$(seconds "$scratch/r2t1.log")" "$(rate "$scratch/r2t1.log")"

printf '\n| evaluation, 100 test frames | workers | wall seconds | images/s (wall) | average WFb |\n|---|---:|---:|---:|---:|\n'
for w in 1 2; do
  t0=$(date +%s.%N)
  "$bin" eval --run "$scratch/r2t1" --limit 100 --overlays 0 --workers "$w" --out "$scratch/eval_w$w" > "$scratch/eval_w$w.log" 2>&1
  t1=$(date +%s.%N)
  printf '| | %s | %.1f | %.2f | %s |\n' "$w" "$(awk "BEGIN{print $t1 - $t0}")" "$(awk "BEGIN{print 100 / ($t1 - $t0)}")" \
    "$(sed -n 's/^  average: //p' "$scratch/eval_w$w.log")"
done
cmp -s "$scratch/eval_w1/eval/per_image.csv" "$scratch/eval_w2/eval/per_image.csv" && echo "per-image scores identical at 1 and 2 workers" \
  || { echo "per-image scores DIFFER between 1 and 2 workers" >&2; exit 1; }
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
