#!/usr/bin/env python3
"""Checks of python/msfam against the JSON summaries of the binary (test_python.sh)."""
import json
import math
import os
import sys

import numpy as np

import msfam

d = sys.argv[1]
js = {k: json.load(open(os.path.join(d, k + ".json"))) for k in ("cat", "map", "orb", "traj", "fam")}

cat = msfam.load(os.path.join(d, "cat.h5"))
assert isinstance(cat, msfam.Catalog), type(cat)
j = js["cat"]
assert cat.provenance.stage == "enumerate" and cat.provenance.seed == 1
assert (cat.n, cat.trials, cat.ms_packings, cat.distinct, cat.distinct_polarized) == \
       (j["n"], j["trials"], j["ms_packings"], j["distinct"], j["distinct_polarized"]), (cat, j)
assert len(cat.states) == cat.distinct_polarized and len(cat.classes) == cat.distinct
assert len({s.eigen_class for s in cat.states}) == cat.distinct
assert int(cat.counts.sum()) == cat.ms_packings
assert np.all(np.diff([cat.states[c.representative].phi_j for c in cat.classes]) <= 1e-12)
worst = 0.0
for s in cat.states:
    assert s.positions.shape == (cat.n, 2) and s.diameters.shape == (cat.n,)
    assert abs(s.packing_fraction - s.phi_j) < 1e-12, (s.packing_fraction, s.phi_j)
    assert len(s.contacts) > 0 and np.all(s.contacts.i < s.contacts.j)
    assert np.all(s.contacts.force > 0)
    r = np.linalg.norm(s.contacts.vectors(s.positions, s.cell), axis=1)
    sigma = (s.diameters[s.contacts.i] + s.diameters[s.contacts.j]) / 2
    worst = max(worst, float(np.abs(r - sigma).max()))
    assert not np.any(s.rattler[s.contacts.i]) and not np.any(s.rattler[s.contacts.j])
    assert s.backbone_size == cat.n - int(s.rattler.sum())
assert worst < 1e-9, worst
print(f"ok   catalog: N_s = {cat.distinct}, N_s^p = {cat.distinct_polarized}, "
      f"{sum(len(s.contacts) for s in cat.states)} contacts, max |r - sigma| = {worst:.2g}")

m = msfam.load(os.path.join(d, "map.h5"))
assert isinstance(m, msfam.TransitionMap), type(m)
jm = js["map"]
assert m.catalog_states == cat.distinct_polarized and len(m.dest) == m.states
for key, val in (("states", m.states), ("catalog_states", m.catalog_states), ("new_states", m.states - m.catalog_states)):
    if key in jm:
        assert jm[key] == val, (key, jm[key], val)
assert np.allclose(m.phi_j[:m.catalog_states], cat.phi_j, rtol=0, atol=1e-12)
assert list(m.dest) == jm["map"], "map dest != --json map"
P = m.transition_matrix()
assert np.allclose(P.sum(axis=1)[m.dest >= 0], 1)
print(f"ok   map: K = {m.states} ({m.catalog_states} from the catalog)")

o = msfam.load(os.path.join(d, "orb.h5"))
assert isinstance(o, msfam.OrbitReport), type(o)
jo = js["orb"]
assert (o.n, o.states, o.catalog_states, o.undetermined) == (jo["n"], jo["states"], jo["catalog_states"], jo["undetermined"])
table = o.table()
assert len(table) == len(jo["orbits"])
for a, b in zip(table, jo["orbits"]):
    for k in b:
        if isinstance(b[k], float):
            assert math.isclose(a[k], b[k], rel_tol=0, abs_tol=1e-15), (k, a[k], b[k])
        else:
            assert a[k] == b[k], (k, a[k], b[k])
assert list(o.contraction_distinct) == jo["contraction"]["distinct"]
for orb in o.orbits:
    assert all(o.orbit_of[s] == orb.index for s in orb.basin)
    assert all(m.dest[orb.states[t]] == orb.states[(t + 1) % orb.period] for t in range(orb.period))
print(f"ok   orbits: {len(o.orbits)} orbits, table equal to the --json one "
      f"(periods {[r['period'] for r in table]}, basins {[r['basin_size'] for r in table]})")

t = msfam.load(os.path.join(d, "traj.h5"))
assert isinstance(t, msfam.Trajectory), type(t)
jt = js["traj"]
assert len(t.paths) == jt["trajectories"] == 1 and t.paths[0].start == 0
p0 = t.paths[0]
assert len(p0.gamma) == jt["steps"] + 1 and abs(p0.gamma[-1] - 0.2) < 1e-12
assert abs(p0.phi_j[0] - cat.states[0].phi_j) < 1e-12
assert len(p0.events.get("type", [])) == jt["jumps"] + jt["kinks"] + jt["continuous"]
assert p0.frames["positions"].shape[1:] == (cat.n, 2)
print(f"ok   trajectory: {len(p0.gamma)} steps, {len(p0.events.get('type', []))} events")

fm = msfam.load(os.path.join(d, "fam.h5"))
assert isinstance(fm, msfam.FamilyMap), type(fm)
jf = js["fam"]
assert len(fm.proper) == jf["n_families"] and len(fm.junctions) == jf["n_junctions"], (len(fm.proper), jf["n_families"])
assert abs(np.mean([f.length for f in fm.proper]) - jf["mean_length"]) < 1e-12
for f in fm.proper:
    g = f.samples["gamma"]
    assert abs(g[0] - f.gamma_begin) < 1e-12 and abs(g[-1] - f.gamma_end) < 1e-12
    assert len(f.contacts) == f.n_contacts
print(f"ok   families: {len(fm.proper)} families, {len(fm.junctions)} junctions, mean length equal to --json")

assert all(isinstance(msfam.load(os.path.join(d, n)).provenance, msfam.Provenance) for n in
           ("cat.h5", "map.h5", "orb.h5", "traj.h5", "fam.h5"))
