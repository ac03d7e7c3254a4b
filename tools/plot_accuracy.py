#!/usr/bin/python3
"""Charts of `msfam bench accuracy` output (data/schema/bench_accuracy.md).

usage: plot_accuracy.py BENCH.h5 [BENCH_SHEAR.h5] --outdir DIR

jamming.png: CPU seconds per MS packing (x, log) against φ_J error (y, log), one marker per
row, a line per method family (protocol + minimizer, Newton finish or not); rows that
missed or split states are drawn hollow; the Pareto front (no other row is both faster
and more accurate) of the rows that found the whole reference catalog is the black line.
shear.png: CPU seconds per unit strain per start against the wrong-transition fraction,
Pareto front marked. Prints the Pareto rows.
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
    fig, ax = plt.subplots(figsize=(8.5, 6))
    fams = {}
    for i in range(len(label)):
        fams.setdefault((proto[i], mini[i], bool(newton[i])), []).append(i)
    for k, (fam, rows) in enumerate(sorted(fams.items())):
        rows = sorted(rows, key=lambda i: t[i])
        c = f"C{k % 10}"
        name = f"{fam[0]} {fam[1]}" + ("" if fam[2] else " (no Newton)")
        ax.plot(t[rows], err[rows], "-", color=c, lw=0.8, label=name)
        for i in rows:
            ok = missed[i] == 0 and extra[i] == 0
            ax.plot(t[i], err[i], "o" if fam[2] else "s", color=c, mfc=c if ok else "none", ms=6)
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
    ax.set_ylabel("φ_J error (median): |φ_protocol − φ_J| without Newton, trial spread with")
    ax.set_title(f"N={n}: jamming methods (filled: all {ref[0]}/{ref[1]} found, none split)", fontsize=10)
    ax.legend(fontsize=7, loc="center right")
    fig.tight_layout()
    fig.savefig(os.path.join(outdir, "jamming.png"), dpi=120)


def shear(path, outdir):
    with h5py.File(path, "r") as f:
        g = f["shear"]
        label = strings(g["label"])
        t = g["cpu_seconds_per_unit_strain"][()]
        wrong = g["wrong_fraction"][()]
    fig, ax = plt.subplots(figsize=(7.5, 5))
    floor = 0.5 / 68  # draw zero on the log axis
    y = np.maximum(wrong, floor)
    is_ref = np.array([lab == "reference" for lab in label])
    ax.plot(t[~is_ref], y[~is_ref], "o", color="C0")
    ax.plot(t[is_ref], y[is_ref], "*", color="C3", ms=12, label="reference map (by definition 0)")
    for i, lab in enumerate(label):
        ax.annotate(lab, (t[i], y[i]), fontsize=6, xytext=(3, 3), textcoords="offset points")
    rows = [i for i in range(len(label)) if not is_ref[i]]
    front = [rows[i] for i in pareto(t[rows], wrong[rows])]
    ax.plot(t[front], y[front], "k-", lw=2, alpha=0.5, label="Pareto front")
    print("shear Pareto front:")
    for i in front:
        print(f"  {label[i]}: {t[i]:.3g} s per unit strain per start, wrong {wrong[i]:.3f}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.axhline(floor, color="0.7", lw=0.5)
    ax.set_xlabel("CPU seconds per unit strain per start")
    ax.set_ylabel(f"wrong-transition fraction (0 drawn at {floor:.3g})")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(outdir, "shear.png"), dpi=120)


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
