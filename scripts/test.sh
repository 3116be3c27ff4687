#!/usr/bin/env bash
# Installs what is missing, builds, and runs the whole test suite. Idempotent; needs no prompt.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/install_deps.sh" --browser
"$root/scripts/build.sh"
cd "${AFFCTX_BUILD_DIR:-$root/build}"
ctest --output-on-failure -j 2 --timeout 1200
