#!/usr/bin/env bash
# End-to-end checks of `msfam master`: exit code 2 with a one-line error for bad input,
# valid HDF5/JSON output, thread-count independence of sweeps, and `master chain` on a
# small hand-made transition map. Usage: cli_test.sh /path/to/msfam
set -euo pipefail
MSFAM="$1"
PY=/usr/bin/python3
T="$(mktemp -d)"
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

SMALL=(--subdomains 12 --m 6 --lambda_values 5 --steps_per_lambda 20 --cycles 2)

expect_usage_error() {  # args...: must exit 2 with exactly one line on stderr
  set +e
  "$MSFAM" "$@" >"$T/out" 2>"$T/err"
  local rc=$?
  set -e
  [ "$rc" -eq 2 ] || fail "expected exit 2, got $rc: $*"
  [ "$(wc -l <"$T/err")" -eq 1 ] || fail "expected one stderr line for: $* -- got: $(cat "$T/err")"
  [ ! -s "$T/out" ] || fail "stdout not empty for: $*"
}

expect_usage_error master tap "${SMALL[@]}" --lambda_min 0 -o "$T/x.h5"
expect_usage_error master tap "${SMALL[@]}" --lambda_min -0.2 -o "$T/x.h5"
expect_usage_error master tap "${SMALL[@]}" --m 1 -o "$T/x.h5"
expect_usage_error master tap "${SMALL[@]}" --r_width -0.1 -o "$T/x.h5"
expect_usage_error master tap "${SMALL[@]}" --sigma0 -1 -o "$T/x.h5"
expect_usage_error master tap "${SMALL[@]}" --colour 3 -o "$T/x.h5"
expect_usage_error master tap "${SMALL[@]}" --C 10 -o "$T/x.h5"
expect_usage_error master tap "${SMALL[@]}" --b_min 0 --b0 1 --lambda_max 0.6 -o "$T/x.h5"
echo '{"m": 10, "lambda": 0.2}' >"$T/bad.json"
expect_usage_error master tap --params "$T/bad.json" -o "$T/x.h5"
echo '{"m": ' >"$T/broken.json"
expect_usage_error master tap --params "$T/broken.json" -o "$T/x.h5"
expect_usage_error master sweep "${SMALL[@]}" --grid colour=1,2 -o "$T/x.h5"
expect_usage_error master sweep "${SMALL[@]}" --grid m=3,1 -o "$T/x.h5"
expect_usage_error master sweep "${SMALL[@]}" -o "$T/x.h5"
[ ! -e "$T/x.h5" ] || fail "an output file was written by a failed run"

# A small run: JSON on stdout, file with provenance.
echo '{"sigma0": 0.3}' >"$T/p.json"
"$MSFAM" master tap --params "$T/p.json" "${SMALL[@]}" --seed 5 -o "$T/tap.h5" --json >"$T/tap.json"
$PY - "$T/tap.json" "$T/tap.h5" <<'PYEOF'
import json, sys, h5py, numpy as np
j = json.load(open(sys.argv[1]))
for k in ("gap", "hysteresis_area", "reversible_slope", "steps"):
    assert k in j, k
assert j["steps"] == 2 * 2 * 5 * 20, j["steps"]
with h5py.File(sys.argv[2], "r") as f:
    p = json.loads(f.attrs["parameters"])
    assert p["sigma0"] == 0.3 and p["subdomains"] == 12 and p["seed"] == 5, p
    assert f.attrs["seed"] == 5 and f.attrs["stage"] in ("master tap", b"master tap")
    assert "msfam_version" in f.attrs and "command_line" in f.attrs
    assert f["/tap/step/phi"].shape == (j["steps"],)
    assert f["/tap/branch/phi"].shape == (4, 5)
    assert abs(f["/tap"].attrs["gap"] - j["gap"]) < 1e-15
    fp = f["/tap/subdomain/final_p"][()]
    assert fp.shape == (12, 6) and np.all(fp >= 0) and np.allclose(fp.sum(axis=1), 1, atol=1e-12)
PYEOF

# Sweeps: same result for 1 and 2 threads.
for th in 1 2; do
  "$MSFAM" master sweep "${SMALL[@]}" --grid sigma0=0.2:0.4:3 --grid b0=0.3,0.6 --threads $th \
    -o "$T/sw$th.h5" --json >"$T/sw$th.json"
done
$PY - "$T/sw1.h5" "$T/sw2.h5" <<'PYEOF'
import sys, h5py, numpy as np
a, b = h5py.File(sys.argv[1], "r"), h5py.File(sys.argv[2], "r")
for k in ("gap", "hysteresis_area", "reversible_slope", "steps_to_reversible", "plateau_phi", "values"):
    assert np.array_equal(a["/sweep/" + k][()], b["/sweep/" + k][()]), k
assert list(a["/sweep/grid_shape"][()]) == [3, 2]
assert a["/sweep/gap"].shape == (6,)
PYEOF

# A list sweep: one run per JSON object.
echo '[{"sigma0": 0.2, "b0": 0.3}, {"sigma0": 0.4, "b0": 0.6}]' >"$T/list.json"
"$MSFAM" master sweep "${SMALL[@]}" --list "$T/list.json" -o "$T/swl.h5" --json >"$T/swl.json"
$PY - "$T/swl.json" "$T/swl.h5" "$T/sw1.h5" <<'PYEOF'
import json, sys, h5py, numpy as np
j = json.load(open(sys.argv[1]))
assert j["runs"] == 2 and j["keys"] == ["b0", "sigma0"], j["keys"]
with h5py.File(sys.argv[2], "r") as f, h5py.File(sys.argv[3], "r") as g:
    assert f["/sweep/grid_shape"].shape == (0,)
    # run 1 of the list (sigma0 0.4, b0 0.6) = grid run (sigma0 index 2, b0 index 1) of sw1
    assert f["/sweep/gap"][1] == g["/sweep/gap"][2 * 2 + 1]
PYEOF

# master chain on a map with a 2-cycle {1,2}, a transient state 0 and an absorbing state 3.
$PY - "$T/map.h5" <<'PYEOF'
import sys, h5py, numpy as np
with h5py.File(sys.argv[1], "w") as f:
    f["/map/transitions/from"] = np.array([0, 0, 1, 2, 3], dtype=np.int64)
    f["/map/transitions/to"] = np.array([1, 3, 2, 1, 3], dtype=np.int64)
    f["/map/transitions/count"] = np.array([5, 5, 7, 7, 2], dtype=np.int64)
    f["/map/phi_j"] = np.array([0.80, 0.82, 0.84, 0.86])
    f.attrs["states"] = np.int64(4)
PYEOF
"$MSFAM" master chain "$T/map.h5" -o "$T/chain.h5" --json >"$T/chain.json"
$PY - "$T/chain.json" "$T/chain.h5" <<'PYEOF'
import json, sys, h5py, numpy as np
j = json.load(open(sys.argv[1]))
assert j["states"] == 4 and j["closed_classes"] == 2 and j["transient_states"] == 1, j
assert j["significant_fraction"] == 0.75, j
assert j["l1_direct_vs_power"] < 1e-10, j
# uniform start: a_{12} = (2 + 1/2)/4, a_3 = (1 + 1/2)/4
expect = np.array([0, 0.3125, 0.3125, 0.375])
with h5py.File(sys.argv[2], "r") as f:
    assert np.allclose(f["/chain/pi_direct"][()], expect, atol=1e-12)
    assert np.allclose(f["/chain/pi_power"][()], expect, atol=1e-10)
assert abs(j["mean_phi_j"] - float(expect @ np.array([0.80, 0.82, 0.84, 0.86]))) < 1e-12
PYEOF
expect_usage_error master chain "$T/nonexistent.h5" -o "$T/y.h5"
expect_usage_error master chain "$T/tap.h5" -o "$T/y.h5"
echo "cli_test: all checks passed"
