#!/usr/bin/env bash
# README command 1: install the dependencies, build, and run the main job — the N=6
# pipeline at γ = 0: enumerate every MS packing and print the summary table.
# Outputs go to out/ (HDF5 files, schema in data/SCHEMA.md).
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install-deps.sh
bash tools/build.sh
mkdir -p out
./build/tools/msfam enumerate --n 6 --gamma 0 --trials 20000 --seed 1 -o out/n6_gamma0.h5
