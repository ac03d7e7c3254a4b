#!/usr/bin/python3
"""phi_J(gamma) of `msfam shear` trajectories with family-switch events marked (PNG).

    tools/plot_shear.py TRAJ.h5 -o phi_gamma.png [--trajectory T ...]

Jumps (red triangles) are drawn at gamma_hi on the new branch, kinks (blue circles) and
other continuous changes (grey crosses) at the event strain. Non-MS steps are left out of
the curve (their phi is the protocol's, not phi_J). Schema: data/schema/trajectory.md.
Uses Debian's python3 (numpy, h5py, matplotlib)."""
import argparse

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("traj")
    ap.add_argument("-o", "--output", required=True)
    ap.add_argument("--trajectory", type=int, action="append", help="trajectories to draw (default: all)")
    a = ap.parse_args()
    with h5py.File(a.traj, "r") as f:
        st = {k: f["steps"][k][()] for k in ("trajectory", "gamma", "phi_j", "ms")}
        ev = {k: f["events"][k][()] for k in ("trajectory", "type", "gamma", "gamma_hi", "phi_before", "phi_after")}
        starts = f["trajectories/start"][()]
        n = int(f.attrs["n"])
        dgamma = float(f.attrs["dgamma"])
        protocol = f.attrs["protocol"]
        protocol = protocol.decode() if isinstance(protocol, bytes) else protocol
    which = a.trajectory if a.trajectory else list(range(len(starts)))
    fig, ax = plt.subplots(figsize=(9, 4.8))
    labelled = set()
    for t in which:
        m = (st["trajectory"] == t) & (st["ms"] == 1)
        g, phi = st["gamma"][m], st["phi_j"][m]
        # break the line at jumps so a discontinuity is not drawn as a steep segment
        breaks = np.where(np.diff(g) > 1.5 * dgamma)[0]
        jm = (ev["trajectory"] == t) & (ev["type"] == 0)
        jump_steps = np.searchsorted(g, ev["gamma_hi"][jm])
        cut = np.unique(np.concatenate([breaks + 1, jump_steps]))
        for seg_g, seg_p in zip(np.split(g, cut), np.split(phi, cut)):
            ax.plot(seg_g, seg_p, "-", lw=1, color=f"C{t % 10}")
        for typ, style, name in ((0, "r^", "jump"), (1, "bo", "kink"), (2, "x", "other continuous")):
            sel = (ev["trajectory"] == t) & (ev["type"] == typ)
            if not sel.any():
                continue
            x = ev["gamma_hi"][sel] if typ == 0 else ev["gamma"][sel]
            y = ev["phi_after"][sel] if typ == 0 else ev["phi_before"][sel]
            kw = {"color": "0.4"} if typ == 2 else {}
            ax.plot(x, y, style, ms=4, label=None if name in labelled else name, **kw)
            labelled.add(name)
    ax.set_xlabel(r"strain $\gamma$")
    ax.set_ylabel(r"$\phi_J$")
    ax.set_title(f"N = {n}, starts {', '.join(str(starts[t]) for t in which[:8])}"
                 f"{' ...' if len(which) > 8 else ''}; $\\delta\\gamma$ = {dgamma:g}, protocol {protocol}")
    ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    fig.savefig(a.output, dpi=130)
    print(a.output)


if __name__ == "__main__":
    main()
