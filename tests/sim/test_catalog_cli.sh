#!/usr/bin/env bash
# msfam catalog (tools/cmd_catalog.cpp): the N = 6, gamma = 0 catalog is the published
# 20 classes / 68 states from several seeds, closed with both re-jam protocols, contact
# breaking and restarts; gamma = 0.23 gives the published 26 states; a run
# killed part-way and re-run on the same file ends exactly where an uninterrupted run
# does; a re-run with other settings is refused.
set -u
msfam="$1"
seeds="${2:-1 2}"   # the long variant passes more
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail=0
. "$(dirname "$0")/cli_lib.sh"
opts=(--n 6 --threads 1 --trial-chunk 512 --kicks 50,25 --until-complete 1e-3)
for seed in $seeds; do
  "$msfam" catalog "${opts[@]}" --seed "$seed" -o "$dir/c$seed.h5" --json >"$dir/c$seed.json" || { echo "FAIL catalog seed $seed"; fail=1; }
done
# N = 6, gamma = 0.23: 26 states (the published N_s^p). The state of lowest phi_J (4 trials
# in 10^4) is missed by the trials and reached by no kick or contact-breaking move; the
# random restarts of the exploration rounds find it (with --restarts none: 25).
g23=(--n 6 --gamma 0.23 --seed 1 --threads 1 --protocols fast --kicks 200 --restarts-per-round 4096 --until-complete 1e-4)
"$msfam" catalog "${g23[@]}" -o "$dir/g23.h5" --json >"$dir/g23.json" || { echo "FAIL catalog gamma 0.23"; fail=1; }
# Killed after ~1 s (mid-trials or mid-exploration), re-run until done; compared with seed 2's run.
[ -f "$dir/c2.h5" ] || "$msfam" catalog "${opts[@]}" --seed 2 -o "$dir/c2.h5" >/dev/null
for attempt in 1 2 3 4 5 6 7 8; do
  timeout -s KILL 1 "$msfam" catalog "${opts[@]}" --seed 2 -o "$dir/k.h5" --json >"$dir/k.json" 2>/dev/null && break
done
"$msfam" catalog "${opts[@]}" --seed 2 -o "$dir/k.h5" --json >"$dir/k.json" || { echo "FAIL resumed catalog"; fail=1; }
# The discovery-curve plot of a catalog file (tools/plot_catalog_discovery.py): a PNG with
# the trials' colour (tab10 blue) and the contact-breaking one (tab10 orange); a file that
# is not a catalog file is refused.
here=$(dirname "$0")
plot="$here/../../tools/plot_catalog_discovery.py"
/usr/bin/python3 "$plot" "$dir/c2.h5" -o "$dir/curve.png" --known 20/68 || { echo "FAIL plot_catalog_discovery.py"; fail=1; }
/usr/bin/python3 "$here/../tools/check_image.py" "$dir/curve.png" --min-size 1000 400 --colour 1f77b4 --colour ff7f0e || { echo "FAIL discovery curve image"; fail=1; }
if /usr/bin/python3 "$plot" "$dir/c2.json" -o "$dir/bad.png" 2>/dev/null; then echo "FAIL plot accepted a non-catalog file"; fail=1; fi
expect_usage_error "catalog: other settings on an existing file" catalog --n 6 --threads 1 --seed 3 -o "$dir/k.h5"
/usr/bin/python3 - "$dir" $seeds <<'PY' || fail=1
import json, sys
import h5py, numpy as np
d = sys.argv[1]
ok = True
for seed in map(int, sys.argv[2:]):
    j = json.load(open(f"{d}/c{seed}.json"))
    got = (j["distinct"], j["distinct_polarized"], j["predicted_polarized"], j["closed"])
    print("seed", seed, got, "methods", json.dumps(j["methods"]["classes_found_by"]), "audit hypostatic", j["audit"]["hypostatic"])
    ok &= got == (20, 68, 68, True) and j["audit"]["hypostatic"] == 0 and j["audit"]["unbalanced"] == 0
    ok &= set(j["methods"]["protocols"]) == {"fast", "reference", "break:fast", "break:reference", "restart:fast"} and j["cpu_seconds"] > 0
    ok &= j["completeness"]["closed"] and j["completeness"]["sweep_closed"] and j["completeness"]["estimates_below_eps"]
    ok &= j["contact_breaking_moves"] > 0 and j["restarts"] > 0
    # The fast restarts pool the fast trials' hits (sim/explore.hpp pool_trials): their n
    # includes the trials' MS packings.
    r = j["completeness"]["methods"]["restart:fast"]
    ok &= r.get("pools_trials") is True and r["moves"] >= j["ms_packings"]
    # The per-protocol record of every round (tools/plot_catalog_discovery.py reads it).
    with h5py.File(f"{d}/c{seed}.h5") as f:
        rec = json.loads(f.attrs["catalog_record"])
    last = rec["explore_rounds"][-1]
    ok &= len(last["protocol_cpu_seconds"]) == len(rec["explore_protocols"]) == 5
    ok &= sum(rec["explore_rounds"][0]["protocol_paths"]) > 0
g = json.load(open(f"{d}/g23.json"))
print("gamma 0.23:", (g["distinct"], g["distinct_polarized"], g["closed"]), json.dumps(g["methods"]["classes_found_by"]))
ok &= (g["distinct"], g["distinct_polarized"], g["closed"]) == (26, 26, True)
k = json.load(open(f"{d}/k.json"))
print("killed and resumed: sessions", k["sessions"], (k["distinct"], k["distinct_polarized"], k["closed"]))
ok &= k["sessions"] >= 2
def table(path):
    with h5py.File(path) as f:
        p = f["packings"]
        return [np.asarray(p[k][()]) for k in ("phi_j", "count", "first_trial", "explore_hits", "found_by", "positions")] + \
               [np.asarray(f["explore/protocol_hits"][()]), np.asarray(f["trials/state"][()]), f.attrs["trials"]]
same = all(np.array_equal(a, b) for a, b in zip(table(f"{d}/c2.h5"), table(f"{d}/k.h5")))
print("resumed file equals the uninterrupted one:", same)
ok &= same
sys.exit(0 if ok else 1)
PY
exit $fail
