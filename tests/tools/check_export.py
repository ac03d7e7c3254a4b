#!/usr/bin/env python3
"""Round trip of `msfam export`: read each export back with the tools of the field (ASE for
extended XYZ, gsd for GSD, a parser of the LAMMPS data format here) and compare positions
(up to lattice vectors), diameters and cell with the catalog's jamming point to 1e-12.

Usage: check_export.py CAT.h5 INDEX STEM   (STEM.xyz, STEM.gsd, STEM.data exist)
"""
import sys

import h5py
import numpy as np

TOL = 1e-12


def catalog_state(path, k):
    with h5py.File(path, "r") as f:
        p = f["packings"]
        return dict(pos=p["positions_jamming"][k], diam=p["diameters"][k],
                    L=float(p["box_length_jamming"][k]), gamma=float(p["gamma"][k]),
                    rattler=p["rattler"][k], phi_j=float(p["phi_j"][k]))


def same_lattice_points(pos, ref, a1, a2, what):
    """Every pos[i] is ref[i] plus an integer combination of a1, a2 (to TOL)."""
    m = np.array([a1, a2]).T  # columns a1, a2
    d = pos[:, :2] - ref
    frac = np.linalg.solve(m, d.T).T
    frac -= np.round(frac)
    err = np.abs(frac @ m.T).max()
    assert err < TOL, f"{what}: positions differ by {err:.3g} (mod lattice)"
    return err


def inside(pos, a1, a2, lo, what):
    m = np.array([a1, a2]).T
    frac = np.linalg.solve(m, pos[:, :2].T).T
    assert (frac >= lo - 1e-15).all() and (frac < lo + 1 + 1e-15).all(), f"{what}: not wrapped: {frac}"


def check_extxyz(stem, s):
    import ase.io
    a = ase.io.read(stem + ".xyz", format="extxyz")
    L, g = s["L"], s["gamma"]
    cell = np.array(a.cell)
    want = np.array([[L, 0, 0], [g * L, L, 0], [0, 0, 1]])
    assert np.abs(cell - want).max() < TOL, f"extxyz cell {cell} != {want}"
    assert list(a.pbc) == [True, True, False]
    pos = a.get_positions()
    assert np.abs(pos[:, 2]).max() == 0
    e = same_lattice_points(pos, s["pos"], want[0, :2], want[1, :2], "extxyz")
    inside(pos, want[0, :2], want[1, :2], 0.0, "extxyz")
    assert np.abs(2 * a.arrays["radius"] - s["diam"]).max() < TOL, "extxyz radii"
    assert (a.arrays["rattler"] == s["rattler"]).all(), "extxyz rattlers"
    sym = a.get_chemical_symbols()
    assert all((x == "H") == (d == s["diam"].min()) for x, d in zip(sym, s["diam"])), "species"
    assert abs(a.info["gamma"] - g) < TOL and abs(a.info["phi_j"] - s["phi_j"]) < TOL
    return e


def check_gsd(stem, s):
    import gsd.hoomd
    with gsd.hoomd.open(stem + ".gsd", "rb") as t:
        assert len(t) == 1
        f = t[0]
    L, g = s["L"], s["gamma"]
    assert f.configuration.dimensions == 2
    box = np.asarray(f.configuration.box, dtype=np.float64)
    # hoomd schema: float32; exact values in log/msfam/*.
    assert np.abs(box - np.array([L, L, 0, g, 0, 0], dtype=np.float32)).max() == 0, box
    exact_box = np.asarray(f.log["msfam/box"])
    assert np.abs(exact_box - [L, L, 0, g, 0, 0]).max() < TOL, exact_box
    a1, a2 = np.array([L, 0.0]), np.array([g * L, L])
    pos32 = np.asarray(f.particles.position, dtype=np.float64)
    pos = np.asarray(f.log["msfam/position"])
    assert np.abs(pos32 - pos.astype(np.float32)).max() == 0
    e = same_lattice_points(pos, s["pos"], a1, a2, "gsd")
    inside(pos, a1, a2, -0.5, "gsd")
    assert np.abs(np.asarray(f.log["msfam/diameter"]) - s["diam"]).max() < TOL, "gsd diameters"
    assert np.abs(np.asarray(f.particles.diameter) - s["diam"].astype(np.float32)).max() == 0
    types = [f.particles.types[i] for i in f.particles.typeid]
    assert all((x == "small") == (d == s["diam"].min()) for x, d in zip(types, s["diam"])), types
    return e


def read_lammps_data(path):
    lines = open(path).read().split("\n")
    hdr, atoms = {}, []
    i = 1
    while i < len(lines):
        w = lines[i].split("#")[0].split()
        if lines[i].strip().startswith("Atoms"):
            assert "sphere" in lines[i]
            i += 1
            while i < len(lines) and not lines[i].strip():
                i += 1
            while i < len(lines) and lines[i].strip():
                atoms.append([float(v) for v in lines[i].split()])
                i += 1
            continue
        if w and w[-1] in ("atoms", "types") and len(w) >= 2:
            hdr[" ".join(w[1:])] = int(w[0])
        elif len(w) == 4 and w[2:] == ["xlo", "xhi"] or len(w) == 4 and w[2:] == ["ylo", "yhi"] \
                or len(w) == 4 and w[2:] == ["zlo", "zhi"]:
            hdr[w[2]] = (float(w[0]), float(w[1]))
        elif len(w) == 6 and w[3:] == ["xy", "xz", "yz"]:
            hdr["tilt"] = tuple(float(v) for v in w[:3])
        i += 1
    return hdr, np.array(atoms)


def check_lammps(stem, s):
    hdr, atoms = read_lammps_data(stem + ".data")
    L, g = s["L"], s["gamma"]
    n = len(s["diam"])
    assert hdr["atoms"] == n and hdr["atom types"] == 2 and atoms.shape == (n, 7), hdr
    assert hdr["xlo"] == (0.0, hdr["xlo"][1]) and abs(hdr["xlo"][1] - L) < TOL
    assert hdr["ylo"][0] == 0.0 and abs(hdr["ylo"][1] - L) < TOL
    assert hdr["zlo"][0] < 0 < hdr["zlo"][1]
    xy, xz, yz = hdr["tilt"]
    assert xz == 0 and yz == 0 and abs(xy) <= L / 2 + 1e-15, hdr["tilt"]
    k = (g * L - xy) / L
    assert abs(k - round(k)) < TOL, f"xy = {xy} is not gamma L mod L"
    assert (atoms[:, 0] == np.arange(1, n + 1)).all()
    a1, a2 = np.array([L, 0.0]), np.array([xy, L])
    pos = atoms[:, 4:7]
    assert np.abs(pos[:, 2]).max() == 0
    # The LAMMPS cell spans the catalog's lattice: compare with the catalog's vectors.
    e = same_lattice_points(pos, s["pos"], np.array([L, 0.0]), np.array([g * L, L]), "lammps")
    inside(pos, a1, a2, 0.0, "lammps")
    assert np.abs(atoms[:, 2] - s["diam"]).max() < TOL, "lammps diameters"
    assert all((t == 1) == (d == s["diam"].min()) for t, d in zip(atoms[:, 1], s["diam"]))
    return e, xy / L


def main():
    cat, k, stem = sys.argv[1], int(sys.argv[2]), sys.argv[3]
    s = catalog_state(cat, k)
    e1 = check_extxyz(stem, s)
    e2 = check_gsd(stem, s)
    e3, tilt = check_lammps(stem, s)
    print(f"ok   state {k} (gamma = {s['gamma']}, LAMMPS xy/L = {tilt:.6g}): position errors "
          f"extxyz {e1:.2g}, gsd {e2:.2g}, lammps {e3:.2g}")


if __name__ == "__main__":
    main()
