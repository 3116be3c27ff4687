#!/usr/bin/env bash
# The paper's ablation study, regenerated: trains and evaluates the four ablation variants (Obj-wise,
# +attribute, +attention, AffContext) for each seed into OUT/<config>/seed<k>/, then prints the ablation table
# with mean ± sample standard deviation over the seeds, under the published rows (affctx tables --aggregate-seeds).
#
# Resumable: re-run the same command after an interruption. A run with weights.h5 and an up-to-date
# eval/scores.json is skipped; one with checkpoints but no weights.h5 continues with --resume; a trained run
# without scores is only evaluated. Ctrl-C (or SIGTERM) lets the trainer write a checkpoint before the script stops.
# Progress goes to stderr, the table alone to stdout.
set -euo pipefail

usage() {
  cat <<'EOF'
usage: scripts/ablation.sh [options]
  --seeds LIST      comma-separated training seeds, e.g. 1,2,3 (default: 1)
  --paper           the paper-scale configs (configs/<variant>.yaml) instead of the CPU-scale *_cpu.yaml
  --data DIR        dataset root (default: data/umd_synth3d/part-affordance-dataset, written by
                    `affctx synth` when missing)
  --out DIR         sweep folder (default: runs/ablation)
  --set KEY=VALUE   config override passed to every training run (repeatable), e.g. solver.iterations=20
  --binary PATH     the affctx executable (default: build/affctx)
  --ranks N         data-parallel training ranks (default: one per core, as scripts/quickstart.sh; 1: one process)
  --format md|latex the table's format (default: md)
  -h, --help        this text
Relative paths are taken from the current folder; the defaults from the repository root.
EOF
}

# Progress and the children's output go to stderr: stdout is the table alone (ablation.sh --format latex > t.tex).
say() { echo "ablation: $*" >&2; }
die() {
  echo "ablation: error: $*" >&2
  exit 2
}

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
default_data="data/umd_synth3d/part-affordance-dataset"
seeds_text="1"
paper=0
data=""
out=""
binary=""
format="md"
ranks="$(nproc 2>/dev/null || echo 1)"
sets=()

need_value() { [[ $# -ge 2 && -n "$2" ]] || die "$1 needs a value (see --help)"; }
while [[ $# -gt 0 ]]; do
  case "$1" in
    --seeds) need_value "$@"; seeds_text="$2"; shift 2 ;;
    --paper) paper=1; shift ;;
    --data) need_value "$@"; data="$(realpath -m -- "$2")"; shift 2 ;;
    --out) need_value "$@"; out="$(realpath -m -- "$2")"; shift 2 ;;
    --set) need_value "$@"; sets+=("$2"); shift 2 ;;
    --binary) need_value "$@"; binary="$(realpath -m -- "$2")"; shift 2 ;;
    --format) need_value "$@"; format="$2"; shift 2 ;;
    --ranks) need_value "$@"; ranks="$2"; shift 2 ;;
    -h | --help) usage; exit 0 ;;
    *) usage >&2; die "unknown argument '$1'" ;;
  esac
done

# Everything below runs from the repository root: the configs name the default dataset relative to it.
cd "$root"
binary="${binary:-$root/build/affctx}"
out="${out:-$root/runs/ablation}"

[[ "$format" == md || "$format" == latex ]] || die "--format must be md or latex, got '$format'"
[[ "$ranks" =~ ^[1-9][0-9]*$ ]] || die "--ranks must be a positive whole number, got '$ranks'"
seeds=()
IFS=',' read -r -a seed_items <<<"$seeds_text"
for seed in "${seed_items[@]}"; do
  [[ "$seed" =~ ^[0-9]+$ ]] || die "--seeds: '$seed' is not a non-negative whole number (in '$seeds_text')"
  for earlier in "${seeds[@]+"${seeds[@]}"}"; do
    [[ "$((10#$earlier))" != "$((10#$seed))" ]] || die "--seeds: seed $seed is given twice"
  done
  seeds+=("$((10#$seed))")
done
[[ ${#seeds[@]} -gt 0 ]] || die "--seeds: no seed in '$seeds_text'"
for kv in "${sets[@]+"${sets[@]}"}"; do
  [[ "$kv" == *=* ]] || die "--set '$kv': expected KEY=VALUE"
  case "${kv%%=*}" in
    seed | output_dir | data.root) die "--set '$kv': the script sets ${kv%%=*} itself (use --seeds, --out, --data)" ;;
  esac
done
[[ -x "$binary" ]] || die "no affctx executable at $binary; build it with
  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release && cmake --build build --target affctx -j2
or give --binary PATH"

if [[ -z "$data" ]]; then
  data="$root/$default_data"
  if [[ ! -d "$data/tools" ]]; then
    say "no dataset at $data: writing the synthetic one (affctx synth)"
    "$binary" synth --out "$data" >&2 || die "affctx synth --out $data failed"
  fi
fi
[[ -d "$data/tools" ]] || die "--data $data: not a UMD part-affordance dataset root (no tools/ folder in it)"

variants=(obj_wise obj_wise_attribute obj_wise_attention affcontext)
configs=()
for v in "${variants[@]}"; do
  c="configs/$v$([[ $paper == 1 ]] || echo _cpu).yaml"
  [[ -f "$c" ]] || die "missing config $root/$c"
  configs+=("$c")
done

# ---- the child process: in its own process group (set -m), so that a terminal's Ctrl-C reaches only this
# script, which hands the trainer exactly one SIGTERM (a second signal would kill it without a checkpoint).
set -m
child=""
on_signal() {
  trap '' INT TERM
  if [[ -n "$child" ]]; then
    say "$1: stopping $child_what (training stops at a checkpoint; an unfinished evaluation writes nothing)"
    kill -TERM "$child" 2>/dev/null || true
    wait "$child" 2>/dev/null || true
  fi
  say "interrupted; run the same command again to resume"
  exit 130
}
trap 'on_signal SIGINT' INT
trap 'on_signal SIGTERM' TERM

# run_child WHAT CMD...: runs CMD in the background and waits, so that a signal to this script runs on_signal at
# once (bash defers traps until a foreground child exits). Returns CMD's exit status.
run_child() {
  child_what="$1"
  shift
  "$@" >&2 &
  child=$!
  local rc=0
  wait "$child" || rc=$?
  child=""
  return "$rc"
}

newest_checkpoint() { compgen -G "$1/checkpoints/ckpt_*.h5" >/dev/null; }

total=$((${#configs[@]} * ${#seeds[@]}))
index=0
run_dirs=()
for config in "${configs[@]}"; do
  name="$(basename "$config" .yaml)"
  for seed in "${seeds[@]}"; do
    index=$((index + 1))
    dir="$out/$name/seed$seed"
    run_dirs+=("$dir")
    tag="[$index/$total] $name seed $seed"
    overrides=(--set "seed=$seed" --set "data.root=$data")
    for kv in "${sets[@]+"${sets[@]}"}"; do overrides+=(--set "$kv"); done

    # What this run was started with: resuming or skipping a run made with other settings would mix them.
    settings="config=$config"$'\n'"$(printf '%s\n' "${overrides[@]}" | paste -sd' ' -)"
    if [[ -f "$dir/sweep_settings.txt" ]]; then
      if [[ "$(cat "$dir/sweep_settings.txt")" != "$settings" ]]; then
        die "$dir was started with other settings:
$(sed 's/^/    /' "$dir/sweep_settings.txt")
  now:
    ${settings//$'\n'/$'\n'    }
  use another --out, or delete $dir to start it again"
      fi
    elif [[ -e "$dir/weights.h5" ]] || newest_checkpoint "$dir"; then
      say "$tag: warning: $dir has no sweep_settings.txt; assuming it matches these settings"
    fi

    if [[ -f "$dir/weights.h5" && -f "$dir/eval/scores.json" && ! "$dir/weights.h5" -nt "$dir/eval/scores.json" ]]
    then
      say "$tag: skipped (trained and evaluated) $dir"
      continue
    fi
    if [[ ! -f "$dir/weights.h5" ]]; then
      mkdir -p "$dir"
      [[ -f "$dir/sweep_settings.txt" ]] || printf '%s\n' "$settings" >"$dir/sweep_settings.txt"
      resume=()
      if newest_checkpoint "$dir"; then
        checkpoints=("$dir"/checkpoints/ckpt_*.h5)  # ckpt_<iteration:08d>.h5: the glob's order is the iterations'
        say "$tag: resuming training from ${checkpoints[-1]}"
        resume=(--resume)
      else
        say "$tag: training -> $dir"
      fi
      run_child "$dir" "$binary" train --config "$config" --out "$dir" --ranks "$ranks" "${resume[@]+"${resume[@]}"}" \
        "${overrides[@]}" || die "$tag: training failed (exit $?); checkpoints, if any, are in $dir/checkpoints"
      # The trainer returns normally when a signal stopped it; only a finished schedule writes weights.h5.
      [[ -f "$dir/weights.h5" ]] || die "$tag: training stopped before the end (no $dir/weights.h5); re-run to resume"
    fi
    say "$tag: evaluating $dir"
    run_child "$dir" "$binary" eval --run "$dir" || die "$tag: evaluation failed (exit $?)"
    [[ -f "$dir/eval/scores.json" ]] || die "$tag: evaluation wrote no $dir/eval/scores.json"
  done
done

say "all $total runs trained and evaluated; the table (mean ± sample std over ${#seeds[@]} seed(s)):"
"$binary" tables --aggregate-seeds --table ablation --format "$format" --runs "${run_dirs[@]}"
