#!/usr/bin/env bash
# Times the whole AffContext network of each config in affctx (`affctx bench network`) and in its PyTorch twin
# (scripts/torch_affcontext.py) and prints them side by side with the ratio ours / torch.
#
# Usage: scripts/compare_network_torch.sh [config.yaml ...]     (default: configs/affcontext_cpu.yaml)
# Environment: AFFCTX (default build/affctx), ITERATIONS (5), WARMUP (1), THREADS (1,2: both sides try each and
#   keep the faster per phase), MARKDOWN=1 for Markdown tables, KEEP=dir to keep the JSON files, REUSE=1 (with
#   KEEP) to print the tables from the JSON files already there instead of running again.
# The paper config takes minutes per training iteration here: ITERATIONS=1 WARMUP=0 for it.
#
# Both sides see the same input size, layers, channels and RoI counts (torch is given the RoI counts affctx
# reported). The torch twin uses fixed random targets, so the fair training comparison is the "network" row
# (affctx's time minus its target code, which is shown on its own row); the full time is shown too.
set -euo pipefail
cd "$(dirname "$0")/.."

AFFCTX=${AFFCTX:-build/affctx}
ITERATIONS=${ITERATIONS:-5}
WARMUP=${WARMUP:-1}
THREADS=${THREADS:-1,2}
PYTHON=/usr/bin/python3  # Debian's torch lives there, not in a pyenv python
# Idle OpenMP threads spin by default and steal the cores of a shared machine: both sides sleep instead.
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-PASSIVE}

[[ -x $AFFCTX ]] || { echo "compare_network_torch: $AFFCTX is not an executable; build it first (scripts/build.sh)" >&2; exit 1; }
"$PYTHON" -c "import torch, torchvision, yaml" 2>/dev/null || {
  echo "compare_network_torch: $PYTHON lacks torch, torchvision or yaml: apt-get install python3-torch python3-torchvision python3-yaml" >&2
  exit 1
}
(($# > 0)) || set -- configs/affcontext_cpu.yaml

work=${KEEP:-$(mktemp -d)}
mkdir -p "$work"
[[ -n ${KEEP:-} ]] || trap 'rm -rf "$work"' EXIT

for config in "$@"; do
  [[ -f $config ]] || { echo "compare_network_torch: no config $config" >&2; exit 1; }
  name=$(basename "$config" .yaml)
  ours_files=()
  for t in ${THREADS//,/ }; do
    ours_files+=("$work/$name.ours.$t.json")
    [[ ${REUSE:-} == 1 && -s $work/$name.ours.$t.json ]] && continue
    "$AFFCTX" bench network --config "$config" --iterations "$ITERATIONS" --warmup "$WARMUP" --threads "$t" --json \
      > "$work/$name.ours.$t.json"
  done
  # The RoI counts affctx pushed through each head (from its first run), for the torch twin.
  read -r det_rois mask_rois proposals detections < <("$PYTHON" -c '
import json, sys
r = json.load(open(sys.argv[1]))
print(r["train"]["detection_rois"], r["train"]["mask_rois"], r["infer"]["detection_rois"], r["infer"]["mask_rois"])
' "${ours_files[0]}")
  [[ ${REUSE:-} == 1 && -s $work/$name.torch.json ]] ||
  "$PYTHON" scripts/torch_affcontext.py --config "$config" --iterations "$ITERATIONS" --warmup "$WARMUP" \
    --threads "$THREADS" --detection-rois "$det_rois" --mask-rois "$mask_rois" --infer-proposals "$proposals" \
    --infer-detections "$detections" > "$work/$name.torch.json"

  "$PYTHON" - "$config" "${MARKDOWN:-0}" "$work/$name.torch.json" "${ours_files[@]}" <<'EOF'
import json, sys

config, markdown, torch_file, ours_files = sys.argv[1], sys.argv[2] == "1", sys.argv[3], sys.argv[4:]
torch = json.load(open(torch_file))
runs = [json.load(open(f)) for f in ours_files]
ours = {}
for phase in ("train", "infer"):  # the faster thread count per phase, as torch_affcontext.py keeps
    best = min(runs, key=lambda r: r[phase]["seconds"])
    ours[phase] = dict(best[phase], threads=best["threads"])
ours_setup = runs[0]["setup_rss_bytes"]

rows = []
def row(label, a, b, fmt="{:.4f}", ratio=True):
    r = f"{a / b:.2f}" if ratio and a is not None and b else ""
    rows.append((label, "-" if a is None else fmt.format(a), "-" if b is None else fmt.format(b), r))

net_parts = ("backbone", "rpn", "detection", "mask", "losses")
row("parameters", runs[0]["parameters"], torch["parameters"], "{:d}")
for phase, title in (("train", "training iteration (forward + backward + SGD step)"), ("infer", "inference")):
    o, t = ours[phase], torch[phase]
    rows.append((f"**{title}**" if markdown else f"-- {title}", "", "", ""))
    row("seconds, network only", o["network_seconds"], t["network_seconds"])
    row("seconds, with our target code", o["seconds"], None)
    row("images/s, network only", 1 / o["network_seconds"], 1 / t["network_seconds"], "{:.2f}")
    row("cpu seconds (all threads)", o["cpu_seconds"], t["cpu_seconds"])
    row("forward seconds, network", sum(o["parts"][p]["seconds"] for p in net_parts),
        sum(t["parts"][p]["seconds"] for p in net_parts))
    for p in net_parts:
        row(f"  {p} forward s", o["parts"][p]["seconds"], t["parts"][p]["seconds"])
    row("  targets (ours only) s", o["parts"]["targets"]["seconds"], None)
    if phase == "train":
        row("backward seconds", o["backward_seconds"], t["backward_seconds"])
        row("SGD step seconds", o["step_seconds"], t["step_seconds"])
    for p in ("backbone", "rpn", "detection", "mask"):
        row(f"  {p} forward GFLOP", o["parts"][p]["flops"] * 1e-9, t["parts"][p]["flops"] * 1e-9, "{:.3f}")
    row("forward GFLOP, total", o["forward_flops"] * 1e-9, t["forward_flops"] * 1e-9, "{:.3f}")
    row("peak RSS MiB", o["peak_rss_bytes"] / 2**20, t["peak_rss_bytes"] / 2**20, "{:.0f}")
    row("  of which before the first run MiB", ours_setup / 2**20, torch["setup_rss_bytes"] / 2**20, "{:.0f}")
    row("RoIs: detection / mask", None, None, ratio=False)
    rows[-1] = (rows[-1][0], f"{o['detection_rois']} / {o['mask_rois']}", f"{t['detection_rois']} / {t['mask_rois']}", "")
    rows.append(("threads (faster of " + ",".join(str(r["threads"]) for r in runs) + ")", str(o["threads"]),
                 str(t["threads"]), ""))
    rows.append(("  seconds at each thread count", " ".join(f"{r['threads']}:{r[phase]['seconds']:.4f}" for r in runs),
                 " ".join(f"{k}:{v:.4f}" for k, v in t["seconds_by_threads"].items()), ""))

w, h = torch["input"]
print(f"\n{config}: input {w}x{h}, median of {torch['iterations']} after {torch['warmup']} warm-up; "
      f"torch {torch['torch']} / torchvision {torch['torchvision']}, OMP_WAIT_POLICY={torch['omp_wait_policy']}")
if markdown:
    print("\n| | ours | torch | ours / torch |\n|---|---:|---:|---:|")
    for r in rows:
        print("| " + " | ".join(r) + " |")
else:
    for r in rows:
        print(f"{r[0]:<44} {r[1]:>12} {r[2]:>12} {r[3]:>8}")
EOF
done
echo
uptime
