#!/usr/bin/env bash
# Installs every Debian package that the build, the tests and the benchmarks need.
# Idempotent: runs `apt-get update` and `apt-get install` only when a package is
# missing, and prints nothing unless it has work to do or something fails.
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libtorch-dev libopenblas-dev          # networks (OpenBLAS: ~10x over reference BLAS)
  libmujoco-dev libqhull-dev            # physics (mujoco::mujoco lists qhull's include dir)
  libeigen3-dev                         # Gaussian process
  libhdf5-dev                           # D4RL datasets
  libcli11-dev nlohmann-json3-dev libtomlplusplus-dev libspdlog-dev libfmt-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  python3-numpy python3-h5py            # tests write D4RL files with h5py
  python3-torch                         # the PyTorch-Python reference of the benchmarks
  python3-matplotlib                    # the returns plot of boms run
  python3-scipy                         # scripts/curve_stats.py (ICC intervals)
  pybind11-dev python3-dev              # the Python module boms_select (built only when present)
  python3-sklearn                       # bench/python_select.py: the scikit-learn GP it is measured against
  libhdf5-dev hdf5-tools
  openmpi-bin                           # mpiexec: bank builds over MPI ranks (tests/mpi_bank.py)
  clang-format                          # CTest Format.SourcesMatchClangFormat (the committed .clang-format)
)
# `make fuzz` (scripts/install-deps.sh --fuzz): clang with libFuzzer.
if [ "${1:-}" = "--fuzz" ]; then
  packages+=(clang libclang-rt-14-dev)
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
[ ${#missing[@]} -eq 0 ] && exit 0

echo "install-deps: installing ${missing[*]}" >&2
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
log=$(mktemp)
export DEBIAN_FRONTEND=noninteractive
if ! { $SUDO apt-get update -q && $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"; } >"$log" 2>&1; then
  cat "$log" >&2
  echo "install-deps: failed to install: ${missing[*]}" >&2
  rm -f "$log"
  exit 1
fi
rm -f "$log"
