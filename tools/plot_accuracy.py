#!/usr/bin/python3
"""Charts of `msfam bench accuracy` output (data/schema/bench_accuracy.md).

usage: plot_accuracy.py BENCH.h5 [BENCH_SHEAR.h5] --outdir DIR

jamming.png: CPU seconds per MS packing (x, log) against φ_J error (y, log), one marker per
row, a line per method family (protocol + minimizer, Newton finish or not); rows that
missed or split states are drawn hollow; the Pareto front (no other row is both faster
and more accurate) of the rows that found the whole reference catalog is the black line.
Colours: minimizer; line style: protocol; marker: Newton finish or not.
shear.png: CPU seconds per unit strain per start of each shear setting (bars, log axis),
each labelled with its wrong destinations against the reference map. Prints the rows.
"""
import argparse
import os

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def strings(ds):
    return [s.decode() if isinstance(s, bytes) else str(s) for s in ds[()]]


def pareto(x, y):
    """Indices of the points not dominated (another point with x' <= x and y' <= y, one strictly)."""
    idx = []
    for i in range(len(x)):
        dominated = any((x[j] <= x[i] and y[j] <= y[i]) and (x[j] < x[i] or y[j] < y[i]) for j in range(len(x)))
        if not dominated:
            idx.append(i)
    return sorted(idx, key=lambda i: x[i])


def jamming(path, outdir):
    with h5py.File(path, "r") as f:
        g = f["jamming"]
        label = strings(g["label"])
        proto = strings(g["protocol"])
        mini = strings(g["minimizer"])
        newton = g["newton"][()].astype(bool)
        t = g["cpu_seconds_per_ms"][()]
        err = g["phi_error_median"][()]
        missed = g["missed"][()]
        extra = g["extra"][()]
        ref = (int(f.attrs["reference_distinct"]), int(f.attrs["reference_distinct_polarized"]))
        n = int(f.attrs["n"])
    # One colour per minimizer, one line style per protocol, one marker per finish
    # (circle: Newton finish, square: none): twelve method families and no colour repeats.
    colour = {"cg": "C0", "fire": "C1", "lm": "C2", "gn": "C3"}
    style = {"fast": "-", "reference": "--"}
    fig, ax = plt.subplots(figsize=(9, 6))
    fams = {}
    for i in range(len(label)):
        fams.setdefault((proto[i], mini[i], bool(newton[i])), []).append(i)
    for fam, rows in sorted(fams.items()):
        rows = sorted(rows, key=lambda i: t[i])
        c = colour.get(fam[1], "0.4")
        name = f"{fam[0]}, {fam[1]}" + (", Newton finish" if fam[2] else ", no Newton")
        marker = "o" if fam[2] else "s"
        ax.plot(t[rows], err[rows], style.get(fam[0], ":"), marker=marker, color=c, lw=0.9, ms=6, label=name)
        bad = [i for i in rows if missed[i] != 0 or extra[i] != 0]
        ax.plot(t[bad], err[bad], marker, color=c, mfc="white", ms=6, ls="none")
    good = [i for i in range(len(label)) if missed[i] == 0 and extra[i] == 0 and np.isfinite(t[i])]
    if good:
        front = [good[i] for i in pareto(t[good], err[good])]
        ax.plot(t[front], err[front], "k-", lw=2, alpha=0.5, label="Pareto front (complete, no splits)")
        print("jamming Pareto front:")
        for i in front:
            print(f"  {label[i]}: {t[i]:.3g} s/MS, phi_J error {err[i]:.2g}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("CPU seconds per MS packing")
    ax.set_ylabel(r"median error of $\phi_J$")
    ax.set_title(f"N = {n}: jamming methods; filled: all {ref[0]}/{ref[1]} found, none split; hollow: "
                 "missed or split\n"
                 r"error: $|\phi_\mathrm{protocol} - \phi_J|$ without Newton finish, spread over trials with it",
                 fontsize=9)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    fig.savefig(os.path.join(outdir, "jamming.png"), dpi=120, bbox_inches="tight")


def shear(path, outdir):
    """Bars of the cost per setting, each labelled with its wrong destinations out of the
    starts (a log axis of the wrong fraction shows nothing when every setting is right)."""
    with h5py.File(path, "r") as f:
        g = f["shear"]
        label = strings(g["label"])
        t = g["cpu_seconds_per_unit_strain"][()]
        wrong = g["wrong"][()]
        unidentified = g["unidentified"][()]
        starts = g["starts"][()]
        n = int(f.attrs["n"])
    fig, ax = plt.subplots(figsize=(8, 0.45 * len(label) + 1.5))
    y = np.arange(len(label))
    colours = ["C3" if w > 0 else ("0.5" if lab == "reference" else "C2") for w, lab in zip(wrong, label)]
    ax.barh(y, t, color=colours)
    for i in range(len(label)):
        note = "reference map" if label[i] == "reference" else f"{wrong[i]}/{starts[i]} wrong"
        if unidentified[i]:
            note += f", {unidentified[i]} unidentified"
        ax.annotate(note, (t[i], y[i]), xytext=(4, 0), textcoords="offset points", va="center", fontsize=8)
    ax.set_yticks(y, label, fontsize=8)
    ax.invert_yaxis()
    ax.set_xscale("log")
    ax.set_xlim(t.min() / 2, t.max() * 8)
    ax.set_xlabel("CPU seconds per unit strain per start")
    right = int(np.sum((wrong == 0) & (np.array(label) != "reference")))
    ax.set_title(f"N = {n}: shear settings against the reference map "
                 f"({right} of {len(label) - 1} with every destination right)", fontsize=9)
    fig.savefig(os.path.join(outdir, "shear.png"), dpi=120, bbox_inches="tight")
    for i in range(len(label)):
        print(f"  {label[i]}: {t[i]:.3g} s per unit strain per start, wrong {wrong[i]}/{starts[i]}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("bench", nargs="+")
    ap.add_argument("--outdir", required=True)
    a = ap.parse_args()
    for path in a.bench:
        with h5py.File(path, "r") as f:
            has_j, has_s = "jamming" in f, "shear" in f
        if has_j:
            jamming(path, a.outdir)
        if has_s:
            shear(path, a.outdir)


if __name__ == "__main__":
    main()
