#!/usr/bin/env bash
# Installs the Debian 12 packages affctx builds with, only those that are missing, without prompting.
# Usage: scripts/install_deps.sh [--python] [--browser] [extra-package ...]
#   --python also installs what scripts/convert_torchvision_vgg16.py needs (python3-torch, python3-h5py; about
#   1 GB): only for importing torchvision VGG-16 weights, and for the test of that route (skipped without them).
#   --browser also installs Debian's headless Chromium (chromium-headless-shell), in which the test suite opens the
#   report page (scripts/test.sh passes it).
#   --clang also installs clang with its sanitizer and libFuzzer runtimes and LLVM's OpenMP (with Archer, the OpenMP
#   support of ThreadSanitizer): scripts/sanitize.sh and scripts/fuzz.sh pass it.
set -euo pipefail

extra=()
for arg in "$@"; do
  case "$arg" in
    --python) extra+=(python3-torch python3-h5py) ;;
    --browser) extra+=(chromium-headless-shell) ;;
    --clang) extra+=(clang libclang-rt-14-dev libomp-14-dev) ;;
    *) extra+=("$arg") ;;
  esac
done

# libprotobuf-dev and protobuf-compiler: reading Caffe .caffemodel weights (model/proto/caffe_weights.proto).
# libopenmpi-dev and openmpi-bin: data-parallel training over MPI (train/distributed.h, mpirun).
# ninja-build and ccache: a faster first build and cached rebuilds (scripts/build.sh).
# gnuplot-nox: the plots (loss.png, the report page's curves), drawn by gnuplot rather than by hand (core/plot.h).
packages=(g++ make cmake pkg-config git ca-certificates ninja-build ccache gnuplot-nox
          libeigen3-dev libopencv-dev libhdf5-dev libmatio-dev zlib1g-dev libceres-dev libsuitesparse-dev
          libyaml-cpp-dev libcli11-dev nlohmann-json3-dev libgtest-dev libbenchmark-dev
          libprotobuf-dev protobuf-compiler libopenmpi-dev openmpi-bin ${extra[@]+"${extra[@]}"})

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
echo "affctx: installing missing Debian packages: ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "affctx: need root (or sudo) to install: ${missing[*]}" >&2; exit 1; }
  SUDO="sudo"
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
