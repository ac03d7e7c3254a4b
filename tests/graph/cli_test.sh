#!/usr/bin/env bash
# End-to-end checks of `msfam orbits` on map files written by make_test_map (H5Writer):
# the table, --json fields, -o REPORT.h5 with provenance, one-line errors with the right
# exit codes and no output file on failure, thread independence, and plot_orbits.py.
# Usage: cli_test.sh /path/to/msfam /path/to/make_test_map /path/to/plot_orbits.py
set -euo pipefail
MSFAM="$1"
MAKE_MAP="$2"
PLOT="$3"
PY=/usr/bin/python3
T="$(mktemp -d)"
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

expect_error() {  # rc args...: must exit rc with exactly one line on stderr, empty stdout
  local want=$1; shift
  set +e
  "$MSFAM" "$@" >"$T/out" 2>"$T/err"
  local rc=$?
  set -e
  [ "$rc" -eq "$want" ] || fail "expected exit $want, got $rc: $*"
  [ "$(wc -l <"$T/err")" -eq 1 ] || fail "expected one stderr line for: $* -- got: $(cat "$T/err")"
  grep -q '^msfam: error: ' "$T/err" || fail "not an error line: $(cat "$T/err")"
  [ ! -s "$T/out" ] || fail "stdout not empty for: $*"
}

"$MAKE_MAP" small "$T/small.h5"
"$MAKE_MAP" noisy "$T/noisy.h5"
"$MAKE_MAP" bad_dest "$T/bad.h5"
"$MAKE_MAP" no_phi "$T/nophi.h5"
"$MAKE_MAP" random "$T/random.h5" 5000 7

# Usage errors: exit 2.
expect_error 2 orbits
expect_error 2 orbits --map "$T/small.h5" --classes sometimes
expect_error 2 orbits --map "$T/small.h5" --threads -3
expect_error 2 orbits --map "$T/small.h5" --contraction-strain -5
# Bad input: exit 2 (the exit-code contract of README.md), no report written.
expect_error 2 orbits --map "$T/bad.h5" -o "$T/r.h5"
grep -q 'dest\[3\] = 17' "$T/err" || fail "bad dest message: $(cat "$T/err")"
expect_error 2 orbits --map "$T/nophi.h5" -o "$T/r.h5"
grep -q 'missing dataset /map/phi_j' "$T/err" || fail "missing phi message: $(cat "$T/err")"
expect_error 2 orbits --map "$T/does-not-exist.h5" -o "$T/r.h5"
[ ! -e "$T/r.h5" ] || fail "a report was written by a failed run"
ls "$T" | grep -q tmp && fail "temporary file left behind"

# Table.
"$MSFAM" orbits --map "$T/small.h5" >"$T/table.txt" 2>/dev/null
grep -q "2 periodic orbits" "$T/table.txt" || fail "table: $(cat "$T/table.txt")"

# JSON and report.
"$MSFAM" orbits --map "$T/small.h5" --json -o "$T/report.h5" >"$T/small.json" 2>"$T/err"
[ "$(wc -l <"$T/small.json")" -eq 1 ] || fail "--json must print one line"
$PY - "$T/small.json" "$T/report.h5" <<'PYEOF' || fail "small map JSON/report"
import json, sys, h5py
j = json.load(open(sys.argv[1]))
assert j["n"] == 6 and j["states"] == 6 and j["undetermined"] == 1, j
o = j["orbits"]
assert [x["period"] for x in o] == [1, 2], o
assert o[0]["transient_max"] == 2 and o[0]["basin_size"] == 3 and o[0]["states"] == [2], o
assert abs(o[1]["mean_phi_j"] - 0.825) < 1e-12, o
assert j["contraction"]["distinct"] == [5, 4, 3], j
assert "classes" not in j
with h5py.File(sys.argv[2]) as f:
    assert f.attrs["stage"] == "orbits"
    assert "orbits --map" in f.attrs["command_line"]
    assert json.loads(f.attrs["parameters"])["classes"] == "auto"
    assert list(f["/states/transient"][:]) == [2, 1, 0, 0, 0, -1]
PYEOF

# Orbit table CSV: one row per orbit, the JSON's figures, basin starts summing to the starts
# less the undetermined ones, the provenance comment lines, a quoted start_selection.
"$MAKE_MAP" small_open "$T/open.h5"
"$MAKE_MAP" many_orbits "$T/many.h5"
for m in small open many; do
  "$MSFAM" orbits --map "$T/$m.h5" --json --csv "$T/$m.csv" --start-selection 'test map, "small"' \
    >"$T/$m-csv.json" 2>/dev/null
  $PY - "$T/$m.csv" "$T/$m-csv.json" "$m" <<'PYEOF' || fail "orbit table CSV of the $m map"
import csv, json, sys
lines = open(sys.argv[1]).read().splitlines()
comments = dict(l[2:].split(": ", 1) for l in lines if l.startswith("# "))
rows = list(csv.DictReader(l for l in lines if not l.startswith("#")))
j = json.load(open(sys.argv[2]))
assert comments["stage"] == "orbits --csv" and "--csv" in comments["command_line"], comments
assert "make_test_map" in comments["map_command_line"], comments
starts = int(comments["starts"])
undetermined = int(comments["undetermined_starts"])
want = {"small": (5, 0, 2), "open": (6, 1, 2), "many": (10, 0, 6)}[sys.argv[3]]
assert (starts, undetermined, len(rows)) == want, (comments, rows)
assert starts == j["catalog_states"] and len(rows) == len(j["orbits"]) == int(comments["orbits"]), rows
assert sum(int(r["basin_starts"]) for r in rows) + undetermined == starts, rows
f1 = sum(int(r["basin_starts"]) == 1 for r in rows)
f2 = sum(int(r["basin_starts"]) == 2 for r in rows)
assert (int(comments["orbits_with_one_start"]), int(comments["orbits_with_two_starts"])) == (f1, f2), comments
chao1 = len(rows) + (f1 * f1 / (2 * f2) if f2 else f1 * (f1 - 1) / 2 * (starts - 1) / starts)
assert abs(float(comments["chao1_orbits"]) - chao1) < 1e-9 * chao1, (comments, chao1)
if sys.argv[3] == "many":
    assert (f1, f2, float(comments["chao1_orbits"])) == (3, 2, 8.25), comments
for k, (r, o) in enumerate(zip(rows, j["orbits"])):
    assert int(r["orbit"]) == k and int(r["starts"]) == starts, r
    for key in ("period", "transient_max", "basin_starts", "basin_size"):
        assert int(r[key]) == o[key], (key, r, o)
    assert float(r["mean_phi_j"]) == o["mean_phi_j"], (r, o)  # shortest round-trip form
    assert abs(float(r["mean_transient"]) - o["mean_transient"]) < 1e-12, (r, o)
    assert [int(s) for s in r["states"].split()] == o["states"], (r, o)
    assert r["start_selection"] == 'test map, "small"', r
PYEOF
done
"$MSFAM" orbits --map "$T/small.h5" --csv "$T/default.csv" >/dev/null 2>&1
grep -q ',every state of the catalog (5 states)$' "$T/default.csv" || fail "default start_selection: $(cat "$T/default.csv")"
expect_error 2 orbits --map "$T/small.h5" --csv "$T/no-such-dir/t.csv"
expect_error 2 orbits --map "$T/small.h5" --csv "$T/same.out" -o "$T/same.out"
expect_error 2 orbits --map "$T/bad.h5" --csv "$T/bad.csv"
[ ! -e "$T/bad.csv" ] || fail "a CSV was written by a failed run"

# tools/orbit_robustness.py compares existing maps (it shears only the ones missing): the
# same map matches itself; small_moved moves start 0 from orbit {2} to orbit {3, 4}.
ROBUST="$(dirname "$PLOT")/orbit_robustness.py"
mkdir "$T/rob"
cp "$T/small.h5" "$T/rob/baseline.map.h5"
cp "$T/small.h5" "$T/rob/same.map.h5"
"$MAKE_MAP" small_moved "$T/rob/moved.map.h5"
$PY "$ROBUST" --msfam "$MSFAM" --catalog "$T/small.h5" --out "$T/rob" --only same,moved \
  --variant same= --variant moved= --markdown "$T/rob.md" >/dev/null || fail "orbit_robustness.py failed"
$PY - "$T/rob/robustness.json" <<'PYEOF' || fail "orbit_robustness.py comparison"
import json, sys
j = json.load(open(sys.argv[1]))["variants"]
same, moved = j["same"]["comparison"], j["moved"]["comparison"]
assert same["match"] == [0, 1] and same["dest_moved"] == [] and same["orbit_moved"] == [] and same["extra"] == [], same
assert moved["match"] == [1, 0] and moved["dest_moved"] == [0] and moved["orbit_moved"] == [0], moved
assert moved["extra"] == [], moved
assert [o["basin_starts"] for o in j["moved"]["orbits"]] == [3, 2], j["moved"]["orbits"]
PYEOF
grep -q '^| 0 | 1 | 2 | 0.840000 | 3 | = 3 | = 2 |$' "$T/rob.md" || fail "robustness table: $(cat "$T/rob.md")"
# --refollow: state 0 of the small map (0 -> 1 -> 2 -> 2) against itself and against
# small_moved (0 -> 3 -> 4 -> 3): the same orbit, and another phi_J from gamma = 1 on a T = 2 cycle.
cp "$T/small.h5" "$T/rob/same.s0.map.h5"
# moved.s0 is a slice that does not shear catalog state 3: the script continues in moved.s3.
cp "$T/rob/moved.map.h5" "$T/rob/moved.s0.map.h5"
cp "$T/rob/moved.map.h5" "$T/rob/moved.s3.map.h5"
$PY -c 'import h5py, sys; f = h5py.File(sys.argv[1], "r+"); f["map/dest"][3] = -1' "$T/rob/moved.s0.map.h5"
$PY "$ROBUST" --msfam "$MSFAM" --catalog "$T/small.h5" --out "$T/rob" --only same,moved \
  --variant same= --variant moved= --refollow 0 >/dev/null || fail "orbit_robustness.py --refollow failed"
$PY - "$T/rob/refollow.json" <<'PYEOF' || fail "orbit_robustness.py --refollow comparison"
import json, sys
r = {x["variant"]: x for x in json.load(open(sys.argv[1]))}
assert r["same"]["same_orbit"] and r["same"]["first_gamma_differs"] is None, r
assert (r["same"]["baseline_period"], r["same"]["baseline_transient"]) == (1, 2), r
m = r["moved"]
assert not m["same_orbit"] and m["first_gamma_differs"] == 1 and m["cycle_start"] == 1 and m["states"] == 3, m
assert r["same"]["back_on_orbit"] and not m["back_on_orbit"], r
PYEOF

# Splitting map: closed classes and absorption in the JSON.
"$MSFAM" orbits --map "$T/noisy.h5" --json 2>/dev/null >"$T/noisy.json"
$PY - "$T/noisy.json" <<'PYEOF' || fail "noisy map JSON"
import json, sys
j = json.load(open(sys.argv[1]))
c = j["classes"]
assert c["splitting"] and c["absorption_solved"], c
assert [x["states"] for x in c["closed"]] == [[1], [3]], c
assert abs(c["closed"][0]["start_probability"] - 1.75 / 3) < 1e-12, c
PYEOF
"$MSFAM" orbits --map "$T/small.h5" --classes always --json 2>/dev/null | grep -q '"closed"' \
  || fail "--classes always"

# Thread count does not change anything.
a="$("$MSFAM" orbits --map "$T/random.h5" --json --threads 1 2>/dev/null)"
b="$("$MSFAM" orbits --map "$T/random.h5" --json --threads 2 2>/dev/null)"
[ "$a" = "$b" ] || fail "--threads changed the result"

# Plots.
"$MSFAM" orbits --map "$T/random.h5" -o "$T/random-report.h5" >/dev/null 2>&1
$PY "$PLOT" "$T/random-report.h5" -o "$T/plots" >/dev/null
[ -s "$T/plots/random-report_tree.png" ] || fail "no tree plot"
[ -s "$T/plots/random-report_contraction.png" ] || fail "no contraction plot"
set +e
$PY "$PLOT" "$T/small.h5" -o "$T/plots" 2>"$T/err"
rc=$?
set -e
[ "$rc" -eq 1 ] || fail "plot of a non-report must fail, got $rc"
echo "orbits CLI: all checks passed"
