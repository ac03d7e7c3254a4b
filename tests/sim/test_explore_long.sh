#!/usr/bin/env bash
# Long validation (ctest label `long`, ~10 min on 2 cores): the N = 8 exploration of
# bench/RESULTS.md ("Counts"; details: bench/notes/2026-12-lab-notebook.md, "Exploration: kicks of known packings …") reproduces. 1.5·10^6 `fast`
# trials (seed 1) find 161 classes / 596 states; exploring them to a kick Good–Turing
# estimate of 2e-6 finds 165 / 612 (four classes no trial reached), closed. Seeds are
# fixed, so the counts are exact. (Before analyze rejected hypostatic backbones,
# docs/methods.md §10.15, the trials also had a 6-disk, 10-contact class, φ_J = 0.8124869:
# 162 / 597 and 166 / 616. The new figures follow from removing that one class and its
# four states; this long test has not been re-run since.)
set -u
msfam="$1"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
"$msfam" enumerate --n 8 --trials 1500000 --seed 1 -o "$dir/cat8.h5" --json >"$dir/cat8.json" || { echo "FAIL enumerate"; exit 1; }
"$msfam" explore --catalog "$dir/cat8.h5" --until-complete 2e-6 -o "$dir/e8.h5" --json >"$dir/e8.json" || { echo "FAIL explore"; exit 1; }
/usr/bin/python3 - "$dir/cat8.json" "$dir/e8.json" <<'PY'
import json, sys
trials, explored = (json.load(open(f)) for f in sys.argv[1:3])
got = ((trials["distinct"], trials["distinct_polarized"]), (explored["distinct"], explored["distinct_polarized"]), explored["explore"]["closed"])
print("trials", got[0], "explored", got[1], "closed", got[2])
sys.exit(0 if got == ((161, 596), (165, 612), True) else 1)
PY
