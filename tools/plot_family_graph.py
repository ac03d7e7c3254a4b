#!/usr/bin/python3
"""Inflow per family against its mean φ_J, from `msfam family-graph -o OUT.h5` (data/schema/family_graph.md).

usage: plot_family_graph.py OUT.h5 -o PLOT.png [--title T]

One point per family of non-zero length that at least one shear trajectory jumps onto:
distinct trajectories jumping onto it per unit family length (log) against ⟨φ_J⟩ (docs/methods.md §6:
higher-φ_J families should collect more), with the Pearson correlation over all families
of non-zero length (root attribute pearson_inflow_phi) in the title.
"""
import argparse

import h5py
import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("report")
    ap.add_argument("-o", "--output", required=True)
    ap.add_argument("--title", default="")
    a = ap.parse_args()
    with h5py.File(a.report, "r") as f:
        per = f["/families/trajectories_per_length"][()]
        phi = f["/families/mean_phi_j"][()]
        length = f["/families/length"][()]
        r = float(f.attrs["pearson_inflow_phi"])
    keep = (length > 0) & (per > 0)
    fig, ax = plt.subplots(figsize=(5.5, 4.2))
    ax.scatter(phi[keep], per[keep], s=14)
    ax.set_yscale("log")
    ax.set_xlabel(r"family mean $\langle\phi_J\rangle$")
    ax.set_ylabel("trajectories jumping onto it / family length")
    ax.set_title((a.title + "\n" if a.title else "") + f"{keep.sum()} families entered; Pearson r = {r:.2f} (all families)")
    fig.tight_layout()
    fig.savefig(a.output, dpi=120)


if __name__ == "__main__":
    main()
