#!/usr/bin/env python3
"""The bindings msfam._core against the command line: check_bindings.py CAT.h5 CAT.json.

For every state of a catalog written by `msfam enumerate`:
- the energy of its protocol state (positions, box_length, gamma) equals the file's
  energy_per_particle · N to a relative 1e-14;
- analyze() of that state gives the file's φ_J to 1e-14, its contacts (i, j, m, n),
  rattlers and N', forces to 1e-12, and calls it MS;
- a re-jam (jam_from) of the state displaced by 1e-6 σ_s returns the same φ_J to 1e-12.
The distinct-state count of the catalog read back equals the CLI's --json summary.
Gradient and Hessian of a compressed state against central finite differences (relative
error below 1e-6); a jam from random positions ends MS inside the target window
1e-16 < V/N < 2e-16 with a φ_J of some catalog state; bad input raises ValueError.
"""
import json
import sys

import h5py
import numpy as np

import msfam
from msfam import core

fails = []


def check(ok, what):
    if not ok:
        fails.append(what)
        print("FAIL", what)


def main():
    cat = msfam.load(sys.argv[1])
    summary = json.load(open(sys.argv[2]))
    check(core.available, "msfam.core.available is False: msfam._core not importable")
    if not core.available:
        return 1
    check(cat.distinct_polarized == summary["distinct_polarized"] == len(cat.states),
          f"states {len(cat.states)} vs --json {summary['distinct_polarized']}")
    worst_e = worst_phi = worst_f = worst_rejam = 0.0
    with h5py.File(sys.argv[1], "r") as f:
        energy_per_particle = f["packings/energy_per_particle"][()]
    for s in cat.states:
        c = core.from_state(s)
        e_file = float(energy_per_particle[s.index]) * s.n
        s_energy = c.energy()
        rel = abs(s_energy - e_file) / abs(e_file)
        worst_e = max(worst_e, rel)
        check(rel <= 1e-14, f"state {s.index}: energy {s_energy!r} vs file {e_file!r} (rel {rel:.2e})")
        a = c.analyze()
        check(a.mechanically_stable, f"state {s.index}: analyze says not MS ({a.failure})")
        dphi = abs(a.phi_j - s.phi_j)
        worst_phi = max(worst_phi, dphi)
        check(dphi <= 1e-14, f"state {s.index}: phi_j {a.phi_j!r} vs file {s.phi_j!r}")
        key = lambda k: list(zip(k.i.tolist(), k.j.tolist(), k.m.tolist(), k.n.tolist()))  # noqa: E731
        check(key(a.contacts) == key(s.contacts), f"state {s.index}: contacts differ from the file's")
        if key(a.contacts) == key(s.contacts):
            df = float(np.max(np.abs(a.contacts.force - s.contacts.force)))
            worst_f = max(worst_f, df)
            check(df <= 1e-12, f"state {s.index}: forces differ by {df:.2e}")
        check(np.array_equal(a.rattler, s.rattler) and a.backbone_size == s.backbone_size,
              f"state {s.index}: rattlers / N' differ")
        rng = np.random.default_rng(s.index)
        moved = s.positions_protocol + 1e-6 * rng.standard_normal(s.positions_protocol.shape)
        r = core.jam(moved, s.diameters, s.box_length_protocol, s.cell.gamma, protocol="fast", from_start=False)
        if r.mechanically_stable:
            worst_rejam = max(worst_rejam, abs(r.phi_j - s.phi_j))
            check(abs(r.phi_j - s.phi_j) <= 1e-12, f"state {s.index}: re-jam phi_j {r.phi_j!r} vs {s.phi_j!r}")
        else:
            check(False, f"state {s.index}: re-jam not MS ({r.failure})")
    print(f"     {len(cat.states)} states: energy rel. diff ≤ {worst_e:.1e}, phi_J diff ≤ {worst_phi:.1e}, "
          f"force diff ≤ {worst_f:.1e}, re-jam phi_J diff ≤ {worst_rejam:.1e}")

    # Derivatives at a compressed state (overlaps ~1e-2): central differences.
    s = cat.states[0]
    Lc = s.box_length_protocol * 0.98
    x0 = s.positions_protocol * 0.98
    c = core.Configuration(x0, s.diameters, Lc, s.cell.gamma)
    g, H = c.gradient().ravel(), c.hessian()
    check(H.shape == (2 * s.n, 2 * s.n) and np.allclose(H, H.T, rtol=0, atol=1e-12), "Hessian not symmetric 2N×2N")
    h = 1e-6
    g_fd, H_fd = np.zeros_like(g), np.zeros_like(H)
    for k in range(2 * s.n):
        dx = np.zeros(2 * s.n)
        dx[k] = h
        cp = core.Configuration((x0.ravel() + dx).reshape(-1, 2), s.diameters, Lc, s.cell.gamma)
        cm = core.Configuration((x0.ravel() - dx).reshape(-1, 2), s.diameters, Lc, s.cell.gamma)
        g_fd[k] = (cp.energy() - cm.energy()) / (2 * h)
        H_fd[:, k] = (cp.gradient().ravel() - cm.gradient().ravel()) / (2 * h)
    eg = np.max(np.abs(g - g_fd)) / np.max(np.abs(g))
    eh = np.max(np.abs(H - H_fd)) / np.max(np.abs(H))
    print(f"     gradient FD rel. error {eg:.1e}, Hessian FD rel. error {eh:.1e}")
    check(np.max(np.abs(g)) > 1e-3, "compressed state has no forces")
    check(eg < 1e-6, f"gradient vs finite differences: {eg:.2e}")
    check(eh < 1e-6, f"Hessian vs finite differences: {eh:.2e}")

    # A jam from random positions at φ = 0.5.
    rng = np.random.default_rng(7)
    n = s.n
    L0 = np.sqrt(np.pi * np.sum(s.diameters ** 2) / 4 / 0.5)
    u = rng.uniform(size=(n, 2))
    x = np.column_stack([L0 * (u[:, 0] + s.cell.gamma * u[:, 1]), L0 * u[:, 1]])
    r = core.jam(x, s.diameters, L0, s.cell.gamma, protocol="fast")
    check(r.mechanically_stable, f"random-start jam not MS ({r.failure})")
    check(1e-16 < r.energy_per_particle < 2e-16, f"random-start jam V/N {r.energy_per_particle:.3e} off the window")
    near = np.min(np.abs(cat.phi_j - r.phi_j))
    print(f"     random-start jam: phi_J {r.phi_j:.15f}, nearest catalog phi_J {near:.1e} away")
    check(near <= 1e-12, f"random-start phi_J {r.phi_j!r} is no catalog state's ({near:.1e})")

    for bad, what in (((np.zeros((n, 3)), s.diameters, 3.0), "positions [N, 3]"),
                      ((x, s.diameters, -1.0), "L < 0"),
                      ((x, s.diameters[:-1], L0), "N mismatch")):
        try:
            core.Configuration(*bad)
            check(False, f"{what} accepted")
        except ValueError:
            pass
    try:
        core.jam(x, s.diameters, L0, protocol="nonsense")
        check(False, "unknown protocol accepted")
    except ValueError:
        pass
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main())
