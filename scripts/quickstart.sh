#!/usr/bin/env bash
# The main job on a fresh Debian 12 machine: install what is missing, build (Release), check the engine, generate
# the default synthetic UMD-format dataset (once), train the CPU-scale AffContext on its novel-category split,
# evaluate it on the unseen categories and print the per-affordance table. Idempotent: a finished training run
# is evaluated again rather than retrained; an interrupted one resumes.
# Environment: AFFCTX_CONFIG (default configs/affcontext_cpu.yaml), AFFCTX_DATA (dataset folder),
# AFFCTX_BUILD_DIR (default build/), AFFCTX_RANKS (training ranks; default one per core).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
config="${AFFCTX_CONFIG:-configs/affcontext_cpu.yaml}"
data="${AFFCTX_DATA:-data/umd_synth3d/part-affordance-dataset}"
bin="${AFFCTX_BUILD_DIR:-$root/build}/affctx"
name="$(basename "$config" .yaml)"
run="runs/$name"

step() { printf '\n== %s\n' "$*"; }
# Training and evaluation run one OpenMP thread unless told otherwise: on a 2-core machine that anything else uses
# too, a 2-thread team waits on its descheduled half (measured here: 7 images/s on one thread, 2.7 on two).
# Training runs one rank per core (affctx train --ranks N, one thread each: 1.4-1.6x the images/s of one rank on
# this 2-vCPU machine; over seeds 1-4 of the 5-epoch default 0.594 +- 0.025 against one rank's 0.519 +- 0.044;
# docs/benchmarks/training_ranks.md); evaluation predicts one frame per core (eval --workers, the default).
# AFFCTX_RANKS=1: one process.
threads="${OMP_NUM_THREADS:-1}"
ranks="${AFFCTX_RANKS:-$(nproc 2>/dev/null || echo 1)}"

step "installing missing Debian packages"
scripts/install_deps.sh
step "building affctx (Release; scripts/test.sh builds the tests too)"
scripts/build.sh --target affctx
step "engine self-test"
"$bin" selftest
step "op benchmarks (conv2d at VGG shapes, GEMM)"
"$bin" bench ops --repeats 10

if [ ! -f "$data/tool_categories.txt" ]; then
  step "generating the synthetic dataset (17 categories x 3 tools x 20 frames) in $data"
  # tool_categories.txt is written after every frame: without it the folder holds an interrupted run, redone.
  "$bin" synth --out "$data" --force
else
  step "synthetic dataset already in $data"
fi
step "dataset statistics (category split)"
"$bin" dataset stats --data "$data" --split category

if [ -f "$run/weights.h5" ]; then
  step "$run already trained"
else
  step "training $config into $run (resumes if interrupted)"
  resume=()
  [ -d "$run/checkpoints" ] && resume=(--resume)
  OMP_NUM_THREADS="$threads" "$bin" train --config "$config" --out "$run" --set "data.root=$data" --ranks "$ranks" \
    "${resume[@]}"
fi
step "evaluating $run on the novel categories (test side)"
OMP_NUM_THREADS="$threads" "$bin" eval --run "$run"
step "tables"
"$bin" tables --runs "$run"
step "the arm: grasp the first test-side tool with a handle on the simulated Panda (affctx act)"
act_tool="$(awk '$1 == 2 && $2 ~ /^(trowel|tenderizer|saw|shears|shovel|scoop|ladle|knife|hammer|spoon|mallet|scissors|turner)_/ \
  {print $2; exit}' "$data/novel_split.txt")"
if [ -z "$act_tool" ]; then
  echo "(no test-side tool with a handle in $data/novel_split.txt)"
elif OMP_NUM_THREADS=1 "$bin" act --run "$run" --do grasp --rgb "$data/tools/$act_tool/${act_tool}_00000001_rgb.jpg" \
    --out "$run/act"; then
  echo "picture: $run/act/act.png, trajectory: $run/act/trajectory.jsonl"
else
  echo "(no grasp on that frame: see $run/act/act.png)"
fi
printf '\nthe run on one page (open it in a browser): %s\nloss curve: %s\noutput directory: %s\n' \
  "$run/report.html" "$run/loss.png" "$run"
