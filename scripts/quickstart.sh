#!/usr/bin/env bash
# From a fresh Debian 12 machine to a first look at the data: installs what is missing, builds, generates the
# default synthetic UMD-format dataset once (17 categories x 3 tools x 20 frames, 640x480, about half a minute on
# 2 cores) where the configs expect it, and prints its statistics. Idempotent; needs no prompt.
#   AFFCTX_DATA=DIR  generate into / read from DIR instead of data/umd_synth/part-affordance-dataset
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/install_deps.sh"
"$root/scripts/build.sh"
affctx="${AFFCTX_BUILD_DIR:-$root/build}/affctx"
data="${AFFCTX_DATA:-$root/data/umd_synth/part-affordance-dataset}"

# tool_categories.txt is written after every frame, so its presence means a complete dataset; a partial one
# (an interrupted run) is regenerated.
if [ -f "$data/tool_categories.txt" ]; then
  echo "affctx: using the synthetic dataset already in $data"
else
  "$affctx" synth --out "$data" --force
fi
"$affctx" dataset stats --data "$data" --split category
