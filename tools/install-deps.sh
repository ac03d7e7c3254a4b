#!/usr/bin/env bash
# Installs every build, test and plotting dependency of msfam from Debian 12 packages.
# Idempotent; needs root (or sudo). Used by the README's first command and by .ci/run.
set -euo pipefail
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
# pybind11-dev + python3-dev: the bindings msfam._core; python3-pil, python3-networkx,
# chromium: tests of msfam draw, the graph export and the HTML report of tools/reproduce.sh.
# libopenmpi-dev + openmpi-bin: `mpirun -np K msfam enumerate|transitions` (tools/mpi/);
# hdf5-tools: h5diff, to compare the files of serial and MPI runs by hand.
$SUDO apt-get install -y -q --no-install-recommends \
  build-essential cmake pkg-config git \
  libeigen3-dev libboost-graph-dev libsuitesparse-dev libhdf5-dev \
  libcli11-dev libfmt-dev nlohmann-json3-dev \
  libgtest-dev libgmock-dev libbenchmark-dev libnauty2-dev \
  python3 python3-numpy python3-h5py python3-matplotlib python3-gsd python3-ase \
  python3-pil python3-networkx pybind11-dev python3-dev chromium \
  libopenmpi-dev openmpi-bin hdf5-tools
