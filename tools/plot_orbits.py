#!/usr/bin/python3
"""Plots of an `msfam orbits -o REPORT.h5` report (data/schema/orbits.md), docs/methods.md §7.

  tools/plot_orbits.py REPORT.h5 [-o OUTDIR] [--prefix NAME] [--max-states K]

Writes two PNGs into OUTDIR (default: beside the report):
  NAME_tree.png         tree diagram of the integer-strain evolution: every start state
                        (catalog state) followed under the map, φ_J against strain, with
                        the strain of each trajectory shifted so that all of them reach
                        their periodic orbit in phase (orbit state k at shifted strain
                        γ' ≡ k mod T, the lock-in happening at 0 <= γ' < T);
  NAME_contraction.png  contraction curve: number of distinct states still visited after
                        γ units of strain, divided by the number of starts.

Shift used: a state u at transient d_u that first reaches its orbit at position p_u is
drawn at γ' = p_u − d_u. Every trajectory through u has the same d_u and p_u, so each
state appears once and the diagram is the map's in-forest: trees merging into orbits.
Undetermined starts (trajectory reaches an unknown destination) are not drawn; their
number is in the title. Uses Debian's python3-matplotlib / python3-h5py / python3-numpy
(hence /usr/bin/python3).
"""
import argparse
import json
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402


def read_report(path):
    with h5py.File(path, "r") as f:
        if f.attrs.get("stage") not in ("orbits", b"orbits"):
            raise ValueError(f"{path}: not an `msfam orbits` report (stage attribute)")
        r = {
            "n": int(f.attrs["n"]),
            "catalog_states": int(f.attrs["catalog_states"]),
            "dest": f["/states/dest"][:],
            "phi_j": f["/states/phi_j"][:],
            "orbit": f["/states/orbit"][:],
            "transient": f["/states/transient"][:],
            "entry": f["/states/entry_position"][:],
            "period": f["/orbits/period"][:],
            "orbit_offsets": f["/orbits/state_offsets"][:],
            "orbit_states": f["/orbits/states"][:],
            "strain": f["/contraction/strain"][:],
            "fraction": f["/contraction/fraction"][:],
            "starts": int(f["/contraction"].attrs["starts"]),
        }
    return r


def reached_from_starts(dest, transient, starts):
    """States visited by the trajectories of the starts (tree part only; O(K))."""
    seen = np.zeros(len(dest), dtype=bool)
    for s in starts:
        u = int(s)
        while u >= 0 and not seen[u]:
            seen[u] = True
            if transient[u] == 0:
                break
            u = int(dest[u])
    return seen


def plot_tree(r, out_png, max_states):
    dest, phi, orbit, d, p = r["dest"], r["phi_j"], r["orbit"], r["transient"], r["entry"]
    starts = np.arange(r["catalog_states"])
    det = starts[orbit[starts] >= 0]
    undetermined = len(starts) - len(det)
    seen = reached_from_starts(dest, d, det)
    tree = np.flatnonzero(seen & (d > 0))
    if len(tree) > max_states:
        # Keep the states closest to lock-in (smallest transient): the part of the tree
        # next to the orbits, which is what the diagram is read for.
        print(f"plot_orbits: {len(tree)} tree states, drawing the {max_states} with the "
              "smallest transient (--max-states)", file=sys.stderr)
        tree = tree[np.argsort(d[tree], kind="stable")[:max_states]]
    x = p - d  # shifted strain of every state (valid where orbit >= 0)
    colors = plt.get_cmap("tab10")
    fig, ax = plt.subplots(figsize=(10, 6), dpi=120)
    n_orbits = len(r["period"])
    tmax = int(max(r["period"].max() if n_orbits else 1, 2))
    # Tree edges u -> dest[u], from γ' to γ' + 1 (on the orbit, d = 0, the successor sits
    # at p = γ' + 1 as well, by construction).
    cmap_idx = orbit[tree] % 10
    cols = colors(cmap_idx)
    segs = np.stack([np.column_stack([x[tree], phi[tree]]),
                     np.column_stack([x[tree] + 1, phi[dest[tree]]])], axis=1)
    ax.add_collection(LineCollection(segs, colors=cols, linewidths=0.6, alpha=0.6))
    # Orbits: shown for two full periods (at least 2 strain units) from γ' = 0.
    for o in range(n_orbits):
        states = r["orbit_states"][r["orbit_offsets"][o]:r["orbit_offsets"][o + 1]]
        T = len(states)
        if not np.any(orbit[det] == o):
            continue
        g = np.arange(0, 2 * max(T, tmax) + 1)
        ys = phi[states[g % T]]
        ax.plot(g, ys, "-o", color=colors(o % 10), lw=1.8, ms=3,
                label=rf"orbit {o}: T={T}, $\langle\phi_J\rangle$={phi[states].mean():.4f}, "
                      f"starts={int(np.sum(orbit[det] == o))}")
    if 0 < len(tree) <= 5000:  # dots only while they stay readable
        ax.scatter(x[tree], phi[tree], s=4, c=cols, zorder=3)
    starts_tree = det[d[det] > 0]
    if 0 < len(starts_tree) <= 5000:
        ax.scatter(x[starts_tree], phi[starts_tree], s=14, facecolors="none",
                   edgecolors="k", lw=0.5, zorder=4, label="start states")
    lo = min(x[tree].min() if len(tree) else 0, 0) - 0.5
    ax.set_xlim(lo, 2 * tmax + 0.5)
    ax.autoscale(axis="y")
    ax.axvline(0, color="0.6", lw=0.8, ls=":")
    ax.set_xlabel(r"shifted strain $\gamma'$ = $\gamma$ − (transient − orbit entry position)")
    ax.set_ylabel(r"$\phi_J$")
    title = f"N = {r['n']}: integer-strain evolution of {len(starts)} starts"
    if undetermined:
        title += f" ({undetermined} undetermined, not drawn)"
    ax.set_title(title)
    ax.legend(fontsize=8, loc="best")
    fig.tight_layout()
    fig.savefig(out_png)
    plt.close(fig)


def plot_contraction(r, out_png):
    fig, ax = plt.subplots(figsize=(7, 4.5), dpi=120)
    ax.step(r["strain"], r["fraction"], where="post", color="C0")
    ax.plot(r["strain"], r["fraction"], "o", ms=3, color="C0")
    ax.set_xlabel(r"strain $\gamma$ (units of the box length)")
    ax.set_ylabel("distinct states visited / starts")
    ax.set_yscale("log")
    ax.set_title(f"N = {r['n']}: contraction of {r['starts']} starts")
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(out_png)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("report", help="REPORT.h5 written by `msfam orbits -o`")
    ap.add_argument("-o", "--outdir", help="output directory (default: beside the report)")
    ap.add_argument("--prefix", help="file name prefix (default: the report's name)")
    ap.add_argument("--max-states", type=int, default=20000,
                    help="draw at most this many tree states (default 20000)")
    a = ap.parse_args(argv)
    try:
        r = read_report(a.report)
    except (OSError, KeyError, ValueError) as e:
        print(f"plot_orbits: error: {e}", file=sys.stderr)
        return 1
    outdir = a.outdir or os.path.dirname(os.path.abspath(a.report))
    os.makedirs(outdir, exist_ok=True)
    prefix = a.prefix or os.path.splitext(os.path.basename(a.report))[0]
    tree_png = os.path.join(outdir, prefix + "_tree.png")
    contraction_png = os.path.join(outdir, prefix + "_contraction.png")
    plot_tree(r, tree_png, a.max_states)
    plot_contraction(r, contraction_png)
    print(json.dumps({"tree": tree_png, "contraction": contraction_png}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
