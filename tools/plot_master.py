#!/usr/bin/python3
"""Plots for `msfam master` output files (data/schema/tapping.md). PNG via matplotlib.

    plot_master.py tap RUN.h5 -o tap.png        phi against lambda for every ramp: the first
                                                 up ramp (irreversible branch I) and the
                                                 last cycle (reversible branch R), plus the
                                                 per-step time series of phi and entropy
    plot_master.py sweep SWEEP.h5 -o sweep.png  the sweep metrics (gap, hysteresis area,
                                                 reversible slope, steps to R) as heat maps
                                                 over a 2-axis grid, or as curves over a
                                                 1-axis grid / a list
"""
import argparse
import json
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def plot_tap(path, out):
    with h5py.File(path, "r") as f:
        lam = f["/tap/branch/lambda"][()]
        phi = f["/tap/branch/phi"][()]  # [ramps][n], lambda ascending
        direction = f["/tap/branch/direction"][()]
        step_phi = f["/tap/step/phi"][()]
        step_s = f["/tap/step/entropy"][()]
        step_lam = f["/tap/step/lambda"][()]
        attrs = {k: f["/tap"].attrs[k] for k in ("gap", "hysteresis_area", "reversible_slope",
                                                 "steps_to_reversible", "steps")}
        params = json.loads(f.attrs["parameters"])
    ramps = phi.shape[0]
    # Left: phi against lambda per ramp. Right: the time series, phi and entropy on top
    # (twin axes, one legend), the forcing lambda(t) below on its own ticked axis.
    fig = plt.figure(figsize=(12, 5.2))
    gs = fig.add_gridspec(2, 2, width_ratios=(1, 1), height_ratios=(2, 1), hspace=0.08)
    ax = fig.add_subplot(gs[:, 0])
    ax2 = fig.add_subplot(gs[0, 1])
    ax4 = fig.add_subplot(gs[1, 1], sharex=ax2)
    for r in range(ramps):
        if r == 0:
            style = dict(color="C3", lw=2.2, marker="o", ms=3, label="first up ramp (branch I)")
        elif r == ramps - 2:
            style = dict(color="C0", lw=2.2, marker="^", ms=3, label="last up ramp (branch R)")
        elif r == ramps - 1:
            style = dict(color="C2", lw=2.2, marker="v", ms=3, label="last down ramp (branch R)")
        else:
            style = dict(color="0.6", lw=0.8, label="intermediate ramps" if r == 1 else None)
        ax.plot(lam, phi[r], **style)
    ax.set_xlabel(r"forcing $\lambda$")
    ax.set_ylabel(r"$\phi$ (end of each $\lambda$ plateau)")
    ax.set_title("tapping model: gap = {:.4g}, loop area = {:.3g}, slope = {:.3g}".format(
        attrs["gap"], attrs["hysteresis_area"], attrs["reversible_slope"]), fontsize=9)
    ax.legend(fontsize=8)
    t = np.arange(1, len(step_phi) + 1)
    h1, = ax2.plot(t, step_phi, color="C0", lw=0.8, label=r"$\phi$")
    ax2.set_ylabel(r"$\phi$", color="C0")
    ax3 = ax2.twinx()
    h2, = ax3.plot(t, step_s / params["subdomains"], color="C1", lw=0.6, alpha=0.8,
                   label="entropy per subdomain")
    ax3.set_ylabel("entropy per subdomain (nats)", color="C1")
    ax2.legend(handles=[h1, h2], fontsize=8, loc="lower right")
    plt.setp(ax2.get_xticklabels(), visible=False)
    ax4.plot(t, step_lam, color="0.3", lw=0.8, label=r"forcing $\lambda(t)$")
    ax4.set_ylabel(r"$\lambda$")
    ax4.set_xlabel("master-equation step $t$")
    ax4.legend(fontsize=8, loc="upper right")
    ax2.set_title("m={m}, subdomains={subdomains}, {steps_per_lambda} steps/lambda, {cycles} cycles".format(
        **params), fontsize=9)
    fig.savefig(out, dpi=130, bbox_inches="tight")


def plot_sweep(path, out):
    metrics = [("gap", "gap  (phi_R - phi_I)"), ("hysteresis_area", "hysteresis area of R"),
               ("reversible_slope", "dphi/dlambda on R"), ("steps_to_reversible", "steps to reach R")]
    with h5py.File(path, "r") as f:
        keys = [k.decode() if isinstance(k, bytes) else k for k in f["/sweep/keys"][()]]
        values = f["/sweep/values"][()]
        shape = tuple(int(s) for s in f["/sweep/grid_shape"][()])
        data = {k: f["/sweep/" + k][()].astype(float) for k, _ in metrics}
    fig, axes = plt.subplots(1, 4, figsize=(17, 4))
    for ax, (k, title) in zip(axes, metrics):
        z = data[k]
        if len(shape) == 2:
            z = z.reshape(shape)
            x = values[:, 1].reshape(shape)[0]
            y = values[:, 0].reshape(shape)[:, 0]
            im = ax.pcolormesh(np.arange(len(x) + 1) - 0.5, np.arange(len(y) + 1) - 0.5, z, shading="flat",
                               cmap="viridis")
            ax.set_xticks(range(len(x)), ["{:.3g}".format(v) for v in x], rotation=60, fontsize=7)
            ax.set_yticks(range(len(y)), ["{:.3g}".format(v) for v in y], fontsize=7)
            ax.set_xlabel(keys[1])
            ax.set_ylabel(keys[0])
            fig.colorbar(im, ax=ax)
        else:
            if len(shape) == 1 and np.all(np.isfinite(values[:, 0])):
                ax.plot(values[:, 0], z, "o-")
                ax.set_xlabel(keys[0])
            else:
                ax.plot(np.arange(len(z)), z, "o-")
                ax.set_xlabel("run")
        ax.set_title(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(out, dpi=130)


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("kind", choices=["tap", "sweep"])
    ap.add_argument("input")
    ap.add_argument("-o", "--output", required=True, help="PNG file")
    a = ap.parse_args(argv)
    (plot_tap if a.kind == "tap" else plot_sweep)(a.input, a.output)


if __name__ == "__main__":
    main(sys.argv[1:])
