#!/usr/bin/env bash
# Times the metric: one WFb at 640x480, one image's 7 affordances, and the real test side's worth of scoring
# (7,969 images x 7 affordances on synthetic maps, 1 and 2 threads; the target is under 60 s on 2 cores).
# Builds bench_wfb in build/ (or $AFFCTX_BUILD_DIR) first. Extra arguments go to the benchmark program.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${AFFCTX_BUILD_DIR:-$root/build}"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" --target bench_wfb -j "$(nproc 2>/dev/null || echo 2)"
"$build/tests/bench_wfb" "$@"
