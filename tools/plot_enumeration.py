#!/usr/bin/python3
"""Distinct count and estimated total against trials, from catalog files (msfam enumerate).

usage: plot_enumeration.py -o OUT.png CATALOG.h5 [CATALOG.h5 ...] [--title T]

Each catalog's /richness group (data/schema/catalog.md) holds, every check interval, the
distinct states N_s^p and classes N_s found so far and the Chao1 estimates of their totals
with the Chao (1987) standard deviation. One panel per file: N_s^p and N_s found (solid),
Chao1 (dashed, ±1 sd band), the Good–Turing unseen mass on a second axis, and a vertical
line where an --until-complete run stopped (root attribute `complete`).
"""
import argparse
import json

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("catalogs", nargs="+")
    ap.add_argument("-o", "--output", required=True)
    ap.add_argument("--title", default="")
    a = ap.parse_args()
    fig, axes = plt.subplots(1, len(a.catalogs), figsize=(5.2 * len(a.catalogs), 4.2), squeeze=False)
    for ax, path in zip(axes[0], a.catalogs):
        with h5py.File(path, "r") as f:
            r = {k: f["richness"][k][()] for k in f["richness"]}
            n = int(f.attrs["n"])
            gamma = float(f.attrs["gamma"])
            complete = int(f.attrs.get("complete", 0))
            params = json.loads(f.attrs["parameters"])
        t = r["trials"]
        for key, label, colour in (("polarized", "N_s^p (states)", "C0"), ("classes", "N_s (classes)", "C1")):
            found = r["distinct_polarized"] if key == "polarized" else r["distinct"]
            chao, sd = r["chao1_" + key], r["chao1_sd_" + key]
            ax.plot(t, found, color=colour, label=f"{label} found")
            ax.plot(t, chao, color=colour, ls="--", label=f"{label} Chao1")
            ax.fill_between(t, chao - sd, chao + sd, color=colour, alpha=0.2, lw=0)
        ax.set_xscale("log")
        ax.set_xlabel("trials")
        ax.set_ylabel("count")
        eps = params.get("until_complete", 0)
        title = rf"N = {n}, $\gamma$ = {gamma:g}, {params.get('protocol', '')}"
        if complete:
            ax.axvline(t[-1], color="k", ls=":", lw=1)
            title += f"\nstopped at {t[-1]} trials (GT < {eps:g}): {r['distinct'][-1]}/{r['distinct_polarized'][-1]}"
        else:
            title += f"\n{t[-1]} trials: {r['distinct'][-1]}/{r['distinct_polarized'][-1]}"
        ax.set_title(title, fontsize=9)
        ax2 = ax.twinx()
        ax2.plot(t, r["good_turing_unseen_polarized"], color="0.5", lw=0.8, label="Good–Turing unseen (states)")
        ax2.set_yscale("log")
        ax2.set_ylabel("Good–Turing unseen mass f1/n", color="0.4")
        h1, l1 = ax.get_legend_handles_labels()
        h2, l2 = ax2.get_legend_handles_labels()
        ax.legend(h1 + h2, l1 + l2, fontsize=7, loc="lower right")
    if a.title:
        fig.suptitle(a.title)
    fig.tight_layout()
    fig.savefig(a.output, dpi=120)


if __name__ == "__main__":
    main()
