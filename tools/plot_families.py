#!/usr/bin/python3
"""Plots of a `msfam families` map (PNG): family map, P(length), P(C), N_s^p(gamma).

    tools/plot_families.py FAMILIES.h5 -o OUTDIR [--shear TRAJ.h5] [--prefix NAME]

Writes OUTDIR/NAME_map.png (every family's arc phi_J(gamma) in one colour; kinks blue
circles, jumps red triangles at the end they leave from, with a connector to the packing
the jump lands on; with --shear the phi_J(gamma) of `msfam shear`
trajectories in the same strain range drawn over it), NAME_length.png (Kaplan-Meier survival of the
family lengths, families clipped by the range counted as censored, with exp(-l/xi) of the
censored MLE xi), NAME_curvature.png (histogram of C, the mean d^2 phi_J/dgamma^2 per
family, logarithmic bins and axis), NAME_count.png (N_s^p(gamma)/<N_s^p> of the map, with the
grid and refinement enumerations' counts), and NAME_grid_missed.png (fraction of exact families a grid
of spacing dgamma never samples, against dgamma). With --shear it also prints how far
each MS shear step's phi_J lies from the nearest family arc at its strain (cubic Hermite
interpolation of the samples with their tangents dphi/dgamma). Schema: data/schema/families.md.
Uses Debian's python3 (numpy, h5py, matplotlib)."""
import argparse
import json
import os

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402


def load(path):
    with h5py.File(path, "r") as f:
        F = f["families"]
        d = {k: F[k][()] for k in ("gamma_begin", "gamma_end", "length", "mean_curvature", "valid", "sample_offset")}
        d["s_gamma"] = F["samples/gamma"][()]
        d["s_phi"] = F["samples/phi_j"][()]
        d["s_dphi"] = F["samples/dphi_dgamma"][()]
        for side in ("lower", "upper"):
            d[side] = {k: F[side][k][()] for k in ("type", "gamma", "phi_end", "phi_next")}
        d["curve_gamma"] = f["curve/gamma"][()]
        d["curve_n"] = f["curve/n_states"][()]
        d["grid_gamma"] = f["grid/gamma"][()]
        d["grid_n"] = f["grid/n_states"][()]
        d["refine_gamma"] = f["refine/gamma"][()] if "refine" in f else np.zeros(0)
        d["refine_n"] = f["refine/n_states"][()] if "refine" in f else np.zeros(0)
        d["params"] = json.loads(f.attrs["parameters"])
        d["xi"] = float(f.attrs.get("stat_xi", np.nan))
        d["n"] = int(d["params"]["n"])
    return d


def hermite_phi(d, k, g):
    """phi_J of family k at strain g (cubic Hermite on samples and tangents), None outside."""
    off = d["sample_offset"]
    gg = d["s_gamma"][off[k]:off[k + 1]]
    if gg.size == 0 or g < gg[0] - 1e-12 or g > gg[-1] + 1e-12:
        return None
    i = min(max(int(np.searchsorted(gg, g)), 1), gg.size - 1) if gg.size > 1 else 0
    if gg.size == 1:
        return d["s_phi"][off[k]]
    a = off[k] + i - 1
    h = gg[i] - gg[i - 1]
    if h <= 0:
        return d["s_phi"][a + 1]
    t = (g - gg[i - 1]) / h
    p0, p1 = d["s_phi"][a], d["s_phi"][a + 1]
    m0, m1 = d["s_dphi"][a] * h, d["s_dphi"][a + 1] * h
    return ((2 * t**3 - 3 * t**2 + 1) * p0 + (t**3 - 2 * t**2 + t) * m0 + (-2 * t**3 + 3 * t**2) * p1
            + (t**3 - t**2) * m1)


def min_distance(d, real, g, phi):
    best = np.inf
    for k in np.flatnonzero(real):
        v = hermite_phi(d, k, g)
        if v is not None:
            best = min(best, abs(v - phi))
    return best


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("families")
    ap.add_argument("-o", "--outdir", required=True)
    ap.add_argument("--shear", help="msfam shear trajectory file to overlay on the map")
    ap.add_argument("--prefix", help="file name prefix (default: from the input name)")
    a = ap.parse_args()
    d = load(a.families)
    os.makedirs(a.outdir, exist_ok=True)
    prefix = a.prefix or os.path.splitext(os.path.basename(a.families))[0]
    out = lambda name: os.path.join(a.outdir, f"{prefix}_{name}.png")  # noqa: E731
    real = (d["valid"] == 1) & (d["length"] >= 1e-7)
    g0, g1 = d["params"]["gamma_min"], d["params"]["gamma_max"]

    # family map: every arc in one colour (a cycle of colours over hundreds of families
    # made unrelated ones look alike); kink ends blue circles, jump ends red triangles,
    # and each jump drawn as a connector from the end it leaves (gamma, phi_end) to the
    # packing it lands on (gamma, phi_next): solid red for forward shear (upper ends),
    # dotted grey for backward (lower ends).
    fig, ax = plt.subplots(figsize=(8, 6))
    off = d["sample_offset"]
    arcs = [np.column_stack([d["s_gamma"][off[k]:off[k + 1]], d["s_phi"][off[k]:off[k + 1]]])
            for k in np.flatnonzero(real)]
    ax.add_collection(LineCollection(arcs, colors="#303030", linewidths=0.7, label="family $\\phi_J(\\gamma)$"))
    for side, colour, style, lab in (("upper", "tab:red", "-", "jump (forward shear)"),
                                     ("lower", "0.55", ":", "jump (backward shear)")):
        e = d[side]
        sel = real & (e["type"] == 2) & np.isfinite(e["phi_next"])
        segs = [[(g, p0), (g, p1)] for g, p0, p1 in zip(e["gamma"][sel], e["phi_end"][sel], e["phi_next"][sel])]
        if segs:
            ax.add_collection(LineCollection(segs, colors=colour, linestyles=style, linewidths=0.6, label=lab))
    for side in ("lower", "upper"):
        e = d[side]
        for t, m, c, lab in ((1, "o", "tab:blue", "kink end"), (2, "^", "tab:red", "jump end")):
            sel = real & (e["type"] == t)
            ax.plot(e["gamma"][sel], e["phi_end"][sel], m, ms=2.5, color=c, ls="none",
                    label=lab if side == "upper" else None)
    ax.autoscale_view()
    if a.shear:
        with h5py.File(a.shear, "r") as f:
            tr, g, phi, ms = (f["steps"][k][()] for k in ("trajectory", "gamma", "phi_j", "ms"))
        for t in np.unique(tr):
            sel = (tr == t) & (ms == 1) & (g >= g0) & (g <= g1)
            ax.plot(g[sel], phi[sel], color="k", lw=0.4, alpha=0.5)
        sel = (ms == 1) & (g >= g0) & (g <= g1)
        dist = np.array([min_distance(d, real, gi, pi) for gi, pi in zip(g[sel], phi[sel])])
        if dist.size:
            print(f"shear: {dist.size} MS steps, {(dist < 1e-9).sum()} within 1e-9 of a family arc, "
                  f"{(dist < 1e-6).sum()} within 1e-6, largest distance {dist.max():.3g}")
    ax.set_xlabel("shear strain $\\gamma$")
    ax.set_ylabel("jamming packing fraction $\\phi_J$")
    ax.set_title(f"N = {d['n']}: {int(real.sum())} geometrical families")
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    fig.savefig(out("map"), dpi=150)
    plt.close(fig)

    # Family lengths. A family clipped by the strain range (an end of type 0) is only a
    # lower bound on its length (right-censored), so the distribution is shown as the
    # Kaplan–Meier survival function S(l) = P(length > l), which uses the censored
    # lengths as such, against exp(-l/xi) with the file's censored maximum-likelihood xi
    # (xi = total length / uncensored families); censored lengths are marked on the curve.
    L = d["length"][real]
    censored = ((d["lower"]["type"] == 0) | (d["upper"]["type"] == 0))[real]
    fig, ax = plt.subplots(figsize=(6, 4.5))
    if L.size:
        order = np.argsort(L, kind="stable")
        Ls, cs = L[order], censored[order]
        at_risk = np.arange(len(Ls), 0, -1)
        S = np.cumprod(np.where(cs, 1.0, 1.0 - 1.0 / at_risk))
        ax.step(np.concatenate([[0], Ls]), np.concatenate([[1], S]), where="post",
                label=f"Kaplan–Meier, {int((~cs).sum())} complete families")
        if cs.any():
            ax.plot(Ls[cs], S[cs], "+", color="k", ms=6, label=f"{int(cs.sum())} clipped by the range (censored)")
        if np.isfinite(d["xi"]) and d["xi"] > 0:
            ll = np.linspace(0, Ls.max(), 200)
            ax.plot(ll, np.exp(-ll / d["xi"]), "--", color="tab:red",
                    label=f"$e^{{-\\ell/\\xi}}$, $\\xi$ = {d['xi']:.4f} (censored MLE)")
        ax.set_yscale("log")
    ax.set_xlabel("family length $\\ell$ (strain)")
    ax.set_ylabel("$S(\\ell)$ = P(length > $\\ell$)")
    ax.set_title(f"N = {d['n']}: family lengths ({L.size} families)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out("length"), dpi=150)
    plt.close(fig)

    # Curvature C = (phi'_end - phi'_begin)/length, the family's mean d^2 phi_J/dgamma^2:
    # a long tail, so logarithmic bins on a logarithmic axis (|C|; the sign split if both occur).
    C = d["mean_curvature"][real & np.isfinite(d["mean_curvature"])]
    fig, ax = plt.subplots(figsize=(6, 4.5))
    pos, neg = C[C > 0], -C[C < 0]
    A = np.abs(C[C != 0])
    if A.size:
        bins = np.logspace(np.log10(A.min()), np.log10(A.max()) + 1e-9, int(np.clip(2 * np.sqrt(A.size), 8, 30)))
        if pos.size:
            ax.hist(pos, bins=bins, histtype="stepfilled", alpha=0.7, label=f"C > 0 ({pos.size})")
        if neg.size:
            ax.hist(neg, bins=bins, histtype="step", color="k", label=f"C < 0, |C| ({neg.size})")
        ax.set_xscale("log")
        ax.axvline(np.median(A), color="k", ls="--", label=f"median |C| = {np.median(A):.3g}")
    ax.set_xlabel("$|C|$, $C = \\langle d^2\\phi_J/d\\gamma^2\\rangle$ over the family")
    ax.set_ylabel("families per bin")
    ax.set_title(f"N = {d['n']}: family curvature (mean C = {C.mean() if C.size else float('nan'):.3g})")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out("curvature"), dpi=150)
    plt.close(fig)

    # N_s^p(gamma)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    mean_n = d["curve_n"].mean() if d["curve_n"].size else 1
    ax.plot(d["curve_gamma"], d["curve_n"] / mean_n, "-", label="family map")
    ax.plot(d["grid_gamma"], d["grid_n"] / mean_n, "o", ms=3, label="grid enumerations")
    if d["refine_gamma"].size:
        ax.plot(d["refine_gamma"], d["refine_n"] / mean_n, "x", ms=4, label="refinement enumerations")
    ax.set_xlabel("$\\gamma$")
    ax.set_ylabel("$N_s^p(\\gamma) / \\langle N_s^p \\rangle$")
    ax.set_title(f"N = {d['n']}: $\\langle N_s^p\\rangle$ = {mean_n:.2f}")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out("count"), dpi=150)
    plt.close(fig)

    # grid spacing against missed families
    b, en = d["gamma_begin"][real], d["gamma_end"][real]
    spacings = np.array([0.0025, 0.005, 0.01, 0.02, 0.025, 0.05, 0.1])
    missed = []
    for dg in spacings:
        grid = np.arange(g0, g1 + 1e-12, dg)
        hit = np.array([np.any((grid >= x - 1e-12) & (grid <= y + 1e-12)) for x, y in zip(b, en)])
        missed.append(1 - hit.mean() if hit.size else 0)
    fig, ax = plt.subplots(figsize=(6, 4.5))
    ax.plot(spacings, missed, "o-")
    ax.set_xscale("log")
    ax.set_xlabel("grid spacing $\\Delta\\gamma$")
    ax.set_ylabel("fraction of families no grid strain falls on")
    ax.set_title(f"N = {d['n']}: families invisible to the grid construction")
    fig.tight_layout()
    fig.savefig(out("grid_missed"), dpi=150)
    plt.close(fig)
    for dg, m in zip(spacings, missed):
        print(f"dgamma {dg:g}: missed fraction {m:.4f}")


if __name__ == "__main__":
    main()
