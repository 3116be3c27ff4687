#!/usr/bin/env bash
# Times `affctx act` per frame (inference, geometry, primitive, IK along the path; the model loaded once per call
# and not counted): `act --do grasp` on the first frame of every test-side tool of a rendered dataset, one OpenMP
# thread, and prints each frame's seconds (act.json timing.total_s) and their median. The target: at most 1 s.
#   scripts/bench_act.sh RUN [DATASET]     (DATASET default: data/umd_synth3d/part-affordance-dataset)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="${AFFCTX_BIN:-$root/build/affctx}"
run="${1:?usage: scripts/bench_act.sh RUN [DATASET]}"
data="${2:-$root/data/umd_synth3d/part-affordance-dataset}"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
lscpu | grep -m1 "Model name" || true
uptime
times=()
while read -r side tool; do
  [ "$side" = 2 ] || continue
  rgb="$data/tools/$tool/${tool}_00000001_rgb.jpg"
  [ -f "$rgb" ] || continue
  OMP_NUM_THREADS=1 "$bin" act --run "$run" --rgb "$rgb" --do grasp --out "$out/$tool" > "$out/$tool.log" 2>&1 || true
  [ -f "$out/$tool/act.json" ] || { echo "$tool: no act.json"; cat "$out/$tool.log"; continue; }
  t=$(/usr/bin/python3 -c "import json,sys; j=json.load(open(sys.argv[1])); print('%.3f %s %s' % (j['timing']['total_s'], j['stage'], j['timing']['inference_s']))" "$out/$tool/act.json")
  echo "$tool: total ${t%% *} s (stage $(echo "$t" | cut -d' ' -f2), inference $(echo "$t" | cut -d' ' -f3) s)"
  times+=("${t%% *}")
done < "$data/novel_split.txt"
if [ ${#times[@]} -eq 0 ]; then echo "no frame was timed"; exit 1; fi
printf '%s\n' "${times[@]}" | sort -n | awk '{a[NR]=$1} END {if (NR) printf "frames %d, median %.3f s, max %.3f s per frame\n", NR, (NR%2 ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2), a[NR]}'
