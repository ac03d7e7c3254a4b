#!/usr/bin/env bash
# `msfam family-graph` end to end on N = 4: a family map on [0, 0.2] and the shear
# trajectories of every γ = 0 state over the same range. Every shear event must land on a
# traced family on both sides (unmatched = 0: the shear stage and the family tracing agree
# on φ_J(γ) to the matching tolerance 1e-8), every event is placed or ambiguous (mirror
# images share φ_J at γ = 0), at least one is placed, and the per-family counts written
# add up to the placed events. Usage errors exit 2 with one line. Needs Debian's python3
# with h5py.
set -u
msfam="$1"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail=0
source "$(dirname "$0")/cli_lib.sh"
"$msfam" families --n 4 --gamma-range 0:0.2 --dgamma 0.05 --trials 100 --threads 2 -o "$dir/f.h5" >/dev/null 2>&1 || { echo "FAIL families"; exit 1; }
"$msfam" enumerate --n 4 --trials 200 --threads 2 -o "$dir/c.h5" >/dev/null 2>&1 || { echo "FAIL enumerate"; exit 1; }
"$msfam" shear --in "$dir/c.h5" --all --gamma-max 0.2 --threads 2 -o "$dir/s.h5" >/dev/null 2>&1 || { echo "FAIL shear"; exit 1; }
"$msfam" family-graph --families "$dir/f.h5" --shear "$dir/s.h5" -o "$dir/g.h5" --json >"$dir/json" 2>/dev/null || { echo "FAIL family-graph"; exit 1; }
cat "$dir/json"; echo
/usr/bin/python3 - "$dir/json" "$dir/g.h5" <<'PY' || fail=1
import json, sys, h5py
j = json.load(open(sys.argv[1]))
ok = True
def check(cond, what):
    global ok
    print(("ok   " if cond else "FAIL ") + what)
    ok = ok and cond
check(j["events"] > 0, "shear events exist")
check(j["unmatched"] == 0, "every event's states lie on traced families")
check(j["placed"] + j["ambiguous"] + j["out_of_range"] + j["not_ms"] == j["events"], "events accounted for")
check(j["placed"] >= 1, "at least one event placed")
with h5py.File(sys.argv[2]) as g:
    placed = int(g["/families/jump_events"][()].sum() + g["/families/kink_events"][()].sum())
    edges = int(g["/edges/jumps"][()].sum() + g["/edges/kinks"][()].sum())
check(placed == j["placed"] and edges == j["placed"], "per-family and per-edge counts add up to the placed events")
sys.exit(0 if ok else 1)
PY
expect_usage_error "missing families file" family-graph --families "$dir/none.h5" --shear "$dir/s.h5"
expect_usage_error "not a families file"   family-graph --families "$dir/c.h5" --shear "$dir/s.h5"
expect_usage_error "tolerance 0"           family-graph --families "$dir/f.h5" --shear "$dir/s.h5" --tolerance 0
exit $fail
