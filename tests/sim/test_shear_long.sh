#!/usr/bin/env bash
# Long validation (LABELS long, not in the default run): N = 20 from an unstrained packing,
# sheared for GAMMA strain units (default 200). Reports the states at integer strains
# (network key + φ_J), the first strain from which the sequence is periodic and its
# period, and every split: a state seen before at an integer strain whose next state
# differs from the one it led to before. Fails only if the run itself fails or steps end
# non-MS for more than 1% of the path. Needs Debian's python3 with h5py.
#   test_shear_long.sh MSFAM [GAMMA]    run and report
#   test_shear_long.sh --report T.h5    report on an existing (e.g. partial) trajectory file
set -u
if [ "$1" = "--report" ]; then
  traj="$2"
else
  msfam="$1"
  gamma="${2:-200}"
  dir=$(mktemp -d)
  trap 'rm -rf "$dir"' EXIT
  "$msfam" enumerate --n 20 --trials 1 --threads 1 -o "$dir/cat.h5" >/dev/null 2>&1 || { echo "FAIL enumerate"; exit 1; }
  "$msfam" shear --in "$dir/cat.h5" --index 0 --gamma-max "$gamma" --frame-stride 0 --checkpoint 5000 --threads 1 -o "$dir/t.h5" --json || { echo "FAIL shear"; exit 1; }
  traj="$dir/t.h5"
fi
/usr/bin/python3 - "$traj" <<'PY'
import sys, h5py, numpy as np
f = h5py.File(sys.argv[1])
s = f["steps"]
g, phi, key, ms = s["gamma"][()], s["phi_j"][()], s["network_key"][()], s["ms"][()]
at = [int(np.argmin(abs(g - k))) for k in range(int(round(g[-1])) + 1)]
states = [(int(key[i]), round(float(phi[i]), 9)) for i in at]
ids = {}
seq = [ids.setdefault(x, len(ids)) for x in states]
print("integer-strain states:", " ".join(map(str, seq)))
nxt, splits = {}, []
for k in range(len(seq) - 1):
    a, b = seq[k], seq[k + 1]
    if a in nxt and nxt[a] != b:
        splits.append((k, a, nxt[a], b))
    nxt.setdefault(a, b)
period = None
for p in range(1, len(seq) // 2 + 1):
    if all(seq[k] == seq[k - p] for k in range(len(seq) - 2 * p, len(seq))):
        period = p
        break
if period:
    start = len(seq) - 1
    while start - period >= 0 and seq[start] == seq[start - period]:
        start -= 1
    print(f"periodic with period {period} from gamma = {start - period + 1}")
else:
    print("no period found within the run")
first_seen = {}
for k, a in enumerate(seq):
    first_seen.setdefault(a, k)
for k, a, before, now in splits:
    print(f"split at gamma = {k}: state {a} led to {before} before, now to {now}")
    # where inside the strain unit the two passes first differ (phi_J by more than 1e-9).
    # The state identity (key, phi_J) ignores rattler positions: a split can come from a
    # rattler caught differently when its cage closes (run 4, bench/notes/2026-12-lab-notebook.md "## shear").
    k0 = first_seen[a]
    i0, i1 = at[k0], at[k]
    m = min(at[k0 + 1] - i0, at[k + 1] - i1)
    d = np.abs(phi[i0:i0 + m + 1] - phi[i1:i1 + m + 1])
    bad = np.nonzero(d > 1e-9)[0]
    if len(bad):
        j = int(bad[0])
        print(f"  the passes gamma {k0}->{k0 + 1} and {k}->{k + 1} first differ at offset {g[i0 + j] - g[i0]:.4f}: "
              f"phi_J {phi[i0 + j]:.10f} vs {phi[i1 + j]:.10f} (before: equal to {d[:j].max() if j else 0:.1e})")
# how the steps were re-jammed (1 continuation, 2 protocol, 3 fallback) and the share of
# refined events, per strain unit, to see whether the continuation keeps working
rj = s["rejam"][()]
ev = f["events"]
eg, ref = ev["gamma"][()], ev["refined"][()]
jumps = ev["type"][()] == 0
print(f"events: {len(eg)}, refined {ref.mean() if len(eg) else 0:.3f}, jumps {int(jumps.sum())}, "
      f"jumps lowering phi_J {int(ev['phi_violation'][()].sum())}")
for k in range(len(seq) - 1):
    m = (g > k) & (g <= k + 1)
    e = (eg > k) & (eg <= k + 1)
    print(f"  gamma {k}-{k + 1}: continuation {float((rj[m] == 1).mean()):.3f}, "
          f"events {int(e.sum())}, refined {float(ref[e].mean()) if e.any() else 0:.3f}")
frac = float((ms == 0).mean())
print(f"non-MS steps: {frac:.4f}")
sys.exit(1 if frac > 0.01 else 0)
PY
