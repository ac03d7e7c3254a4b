#!/usr/bin/env python3
"""Family by family comparison of two families files (data/schema/families.md).

    compare_family_maps.py OLD.h5 NEW.h5 [--tolerance 1e-9]

Families are matched by network key hash and overlapping strain intervals (the closest
pair of intervals first); prints every matched pair whose ends moved by more than the
tolerance or changed type, and the families of either file left unmatched.
"""
import argparse
import sys

import h5py
import numpy as np

TYPES = ("range", "kink", "jump", "continuous", "failed")
CAUSES = ("range", "force", "contact", "unstable", "no_solution")


def load(path):
    with h5py.File(path, "r") as f:
        fam = f["families"]
        d = {k: fam[k][()] for k in ("gamma_begin", "gamma_end", "key_hash", "valid", "n_contacts", "backbone_size")}
        for side in ("lower", "upper"):
            for k in ("type", "cause", "gamma"):
                d[side + "_" + k] = fam[side][k][()]
    return d


def end(d, side, k):
    return f"{TYPES[d[side + '_type'][k]]}/{CAUSES[d[side + '_cause'][k]]}"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("old")
    ap.add_argument("new")
    ap.add_argument("--tolerance", type=float, default=1e-9)
    a = ap.parse_args()
    old, new = load(a.old), load(a.new)
    pairs = []
    for i in np.flatnonzero(old["valid"]):
        for j in np.flatnonzero(new["valid"]):
            if old["key_hash"][i] != new["key_hash"][j]:
                continue
            lo = max(old["gamma_begin"][i], new["gamma_begin"][j])
            hi = min(old["gamma_end"][i], new["gamma_end"][j])
            if hi < lo - 1e-8:
                continue
            dist = abs(old["gamma_begin"][i] - new["gamma_begin"][j]) + abs(old["gamma_end"][i] - new["gamma_end"][j])
            pairs.append((dist, int(i), int(j)))
    pairs.sort()
    used_old, used_new, moved, changed = set(), set(), 0, 0
    largest = 0.0
    for dist, i, j in pairs:
        if i in used_old or j in used_new:
            continue
        used_old.add(i)
        used_new.add(j)
        db = new["gamma_begin"][j] - old["gamma_begin"][i]
        de = new["gamma_end"][j] - old["gamma_end"][i]
        largest = max(largest, abs(db), abs(de))
        types_changed = any(end(old, s, i) != end(new, s, j) for s in ("lower", "upper"))
        if abs(db) > a.tolerance or abs(de) > a.tolerance or types_changed:
            moved += abs(db) > a.tolerance or abs(de) > a.tolerance
            changed += types_changed
            print(f"old {i} -> new {j}: {old['n_contacts'][i]} contacts on {old['backbone_size'][i]}, "
                  f"[{old['gamma_begin'][i]:.12f}, {old['gamma_end'][i]:.12f}] moved by ({db:.3e}, {de:.3e}); "
                  f"lower {end(old, 'lower', i)} -> {end(new, 'lower', j)}, upper {end(old, 'upper', i)} -> {end(new, 'upper', j)}")
    for i in np.flatnonzero(old["valid"]):
        if int(i) not in used_old:
            print(f"old {i} unmatched: {old['n_contacts'][i]} contacts on {old['backbone_size'][i]}, "
                  f"[{old['gamma_begin'][i]:.12f}, {old['gamma_end'][i]:.12f}], {end(old, 'lower', i)} / {end(old, 'upper', i)}")
    for j in np.flatnonzero(new["valid"]):
        if int(j) not in used_new:
            print(f"new {j} unmatched: {new['n_contacts'][j]} contacts on {new['backbone_size'][j]}, "
                  f"[{new['gamma_begin'][j]:.12f}, {new['gamma_end'][j]:.12f}], {end(new, 'lower', j)} / {end(new, 'upper', j)}")
    print(f"matched {len(used_old)} of {int(old['valid'].sum())} old and {int(new['valid'].sum())} new families; "
          f"{moved} with an end moved by more than {a.tolerance:g}, {changed} with an end type changed; "
          f"largest end move of a matched pair {largest:.3e}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
