#!/usr/bin/env bash
# Training and evaluation throughput on this machine at one and two workers, measured back to back in one run:
#   scripts/bench_ranks.sh [IMAGES=600] [CONFIG=configs/affcontext_cpu.yaml] [ROUNDS=1]
# Trains CONFIG for IMAGES images (solver.iterations counts images of its base batch) three ways: 1 rank x 1
# OpenMP thread, 1 rank x 2 threads, 2 ranks x 1 thread (affctx train --ranks 2), each from scratch into a scratch
# folder, and prints images/s; then evaluates the 2-rank run's weights on 100 test frames with --workers 1 and 2
# (the scores must agree). The sample cache is filled before the first timing. Prints lscpu's model and the load,
# and first what the cores give at all (build/tests/bench_cores: an FMA loop and a memory triad on one thread and
# on every core at once): the ceiling no number of ranks can pass here. A shared VM's ceiling moves within minutes
# (2.0x, then 1.0x a quarter of an hour later), so every training row also gives the FMA ceiling measured just
# before and just after it, and ROUNDS > 1 repeats the 1-rank / 2-rank pair, each round's ratio from its own pair.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
images="${1:-600}"
config="${2:-configs/affcontext_cpu.yaml}"
rounds="${3:-1}"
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
# The FMA loop's two-thread speed-up right now ("1.98x"), or "-" without the benchmark.
ceiling() {
  if [ -x "$cores_bench" ]; then "$cores_bench" --seconds 0.3 | sed -n 's/^| FMA.*| \([0-9.]*x\) (time.*/\1/p'; else echo -; fi
}

echo "filling the sample cache (once)"
OMP_NUM_THREADS=1 "$bin" train "${common[@]}" --set solver.iterations=1 --out "$scratch/warm" > "$scratch/warm.log" 2>&1 \
  || { cat "$scratch/warm.log" >&2; exit 1; }
common+=(--set "solver.iterations=$images")

# train_row NAME LABEL THREADS [affctx train arguments...]: one timed training, a table row of round $round
train_row() {
  local name=$1 label=$2 threads=$3 before after
  shift 3
  before=$(ceiling)
  OMP_NUM_THREADS=$threads "$bin" train "${common[@]}" "$@" --out "$scratch/$name" > "$scratch/$name.log" 2>&1 \
    || { cat "$scratch/$name.log" >&2; exit 1; }
  after=$(ceiling)
  printf '| %s | %s | %s | %s | %s | %s, %s |\n' "$round" "$label" "$threads" "$(seconds "$scratch/$name.log")" \
    "$(rate "$scratch/$name.log")" "$before" "$after"
}

printf '\n| round | training, %s images | threads per rank | seconds | images/s | FMA ceiling before, after |\n' "$images"
printf '|---:|---|---:|---:|---:|---|\n'
ratios=()
for round in $(seq 1 "$rounds"); do
  train_row "r1t1_$round" "1 rank" 1
  if [ "$round" = 1 ]; then train_row r1t2 "1 rank" 2; fi
  train_row "r2t1_$round" "2 ranks" 1 --ranks 2
  ratios+=("$(awk "BEGIN{printf \"%.2f\", $(seconds "$scratch/r2t1_$round.log") / $(seconds "$scratch/r1t1_$round.log")}")")
  [ "$round" = 1 ] || rm -rf "$scratch/r1t1_$round" "$scratch/r2t1_$round"
done
echo "2-rank time / 1-rank (1 thread) time, each round's own pair: ${ratios[*]}"
grep '^rank 0:' "$scratch/r2t1_1.log" | sed 's/^/round 1, 2 ranks, /'

printf '\n| evaluation, 100 test frames | workers | wall seconds | images/s (wall) | average WFb |\n|---|---:|---:|---:|---:|\n'
for w in 1 2; do
  t0=$(date +%s.%N)
  "$bin" eval --run "$scratch/r2t1_1" --limit 100 --overlays 0 --workers "$w" --out "$scratch/eval_w$w" > "$scratch/eval_w$w.log" 2>&1
  t1=$(date +%s.%N)
  printf '| | %s | %.1f | %.2f | %s |\n' "$w" "$(awk "BEGIN{print $t1 - $t0}")" "$(awk "BEGIN{print 100 / ($t1 - $t0)}")" \
    "$(sed -n 's/^  average: //p' "$scratch/eval_w$w.log")"
done
cmp -s "$scratch/eval_w1/eval/per_image.csv" "$scratch/eval_w2/eval/per_image.csv" && echo "per-image scores identical at 1 and 2 workers" \
  || { echo "per-image scores DIFFER between 1 and 2 workers" >&2; exit 1; }
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
