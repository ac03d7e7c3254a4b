#!/usr/bin/env bash
# msfam._core (python/src/core.cpp) against the binary: an N = 6 catalog written by
# `msfam enumerate`, checked state by state by check_bindings.py (energy and φ_J to 1e-14).
source "$(dirname "$0")/setup.sh"
pypath="$2"   # ${PROJECT_BINARY_DIR}/python: the readers with _core beside them
"$msfam" enumerate --n 6 --trials 3000 --seed 1 --threads 2 --json -o "$dir/cat.h5" >"$dir/cat.json" 2>/dev/null \
  || { echo "FAIL enumerate"; exit 1; }
PYTHONPATH="$pypath" /usr/bin/python3 "$here/check_bindings.py" "$dir/cat.h5" "$dir/cat.json"
