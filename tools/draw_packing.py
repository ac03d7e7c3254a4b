#!/usr/bin/env python3
"""Draw one catalog state at its jamming point: disks by species, the sheared cell and
the periodic images near its boundary, backbone contacts as lines of width ∝ force,
rattlers hatched.

Usage: draw_packing.py CAT.h5 --index I -o OUT.png|svg|pdf [--margin 0.35] [--dpi 150]

Reads the file with the Python package of this repository (python/msfam); uses Debian's
python3-matplotlib (Agg, no display needed).
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection, PatchCollection  # noqa: E402
from matplotlib.patches import Circle, Polygon  # noqa: E402

import msfam  # noqa: E402

SPECIES_COLOURS = ("#8fb8de", "#f4a261", "#90be6d", "#e76f51")


def draw(state, ax, margin=0.35, title=None):
    cell = state.cell
    a1, a2 = cell.a1, cell.a2
    corners = np.array([[0, 0], a1, a1 + a2, a2])
    pos = cell.wrap(state.positions)
    # Contact vectors in the file's gauge, drawn from the wrapped position of i.
    vec = state.contacts.vectors(state.positions, cell)
    f = state.contacts.force
    fmax = f.max() if len(f) else 1.0
    sizes = np.unique(state.diameters)
    # Bounding box of the view: the cell plus `margin` of its side on every side.
    lo = corners.min(axis=0) - margin * cell.L
    hi = corners.max(axis=0) + margin * cell.L
    disks_in, disks_out, rattlers, segs, widths, seg_alpha = [], [], [], [], [], []
    for a in (-2, -1, 0, 1, 2):
        for b in (-1, 0, 1):
            shift = a * a1 + b * a2
            home = a == 0 and b == 0
            for i, (p, d) in enumerate(zip(pos + shift, state.diameters)):
                r = d / 2
                if np.any(p + r < lo) or np.any(p - r > hi):
                    continue
                colour = SPECIES_COLOURS[int(np.searchsorted(sizes, d)) % len(SPECIES_COLOURS)]
                c = Circle(p, r)
                c.set_facecolor(colour)
                c.set_edgecolor("black")
                c.set_alpha(1.0 if home else 0.35)
                (disks_in if home else disks_out).append(c)
                if state.rattler[i]:
                    rattlers.append(Circle(p, r, fill=False, hatch="////", edgecolor="#444444",
                                           linewidth=0.8, alpha=1.0 if home else 0.4))
            for c in range(len(f)):
                p0 = pos[state.contacts.i[c]] + shift
                p1 = p0 + vec[c]
                if (np.all(p0 < lo) or np.all(p0 > hi)) and (np.all(p1 < lo) or np.all(p1 > hi)):
                    continue
                segs.append([p0, p1])
                widths.append(0.5 + 4.5 * f[c] / fmax)
                seg_alpha.append(1.0 if home else 0.35)
    for group in (disks_out, disks_in):
        pc = PatchCollection(group, match_original=True)
        ax.add_collection(pc)
    for r in rattlers:
        ax.add_patch(r)
    lc = LineCollection(segs, linewidths=widths, colors=[(0.75, 0.05, 0.05, al) for al in seg_alpha],
                        capstyle="round", zorder=3)
    ax.add_collection(lc)
    ax.add_patch(Polygon(corners, closed=True, fill=False, edgecolor="black", linewidth=1.6,
                         linestyle="--", zorder=4))
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal")
    ax.set_xlabel(r"$x/\sigma_s$")
    ax.set_ylabel(r"$y/\sigma_s$")
    if title:
        ax.set_title(title, fontsize=10)
    # Legend by proxy artists.
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch
    handles = [Patch(facecolor=SPECIES_COLOURS[k % len(SPECIES_COLOURS)], edgecolor="black",
                     label=rf"$\sigma = {d:g}$") for k, d in enumerate(sizes)]
    if state.rattler.any():
        handles.append(Patch(facecolor="white", edgecolor="#444444", hatch="////", label="rattler"))
    handles.append(Line2D([], [], color=(0.75, 0.05, 0.05), linewidth=3,
                          label=r"contact (width $\propto f$)"))
    handles.append(Line2D([], [], color="black", linestyle="--", label="cell"))
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("catalog")
    ap.add_argument("--index", type=int, default=0)
    ap.add_argument("-o", "--output", required=True)
    ap.add_argument("--margin", type=float, default=0.35,
                    help="periodic images shown this fraction of L beyond the cell")
    ap.add_argument("--dpi", type=int, default=150)
    a = ap.parse_args(argv)
    cat = msfam.load(a.catalog)
    if not isinstance(cat, msfam.Catalog):
        ap.error(f"{a.catalog} is not a catalog (stage {cat.provenance.stage})")
    if not 0 <= a.index < len(cat.states):
        ap.error(f"--index must be in 0 … {len(cat.states) - 1}")
    s = cat.states[a.index]
    title = (rf"state {s.index} of {os.path.basename(a.catalog)}: N = {s.n}, $\gamma$ = {s.cell.gamma:g}, "
             rf"$\phi_J$ = {s.phi_j:.6f}" "\n"
             rf"class {s.eigen_class}, polarization {s.polarization}; N' = {s.backbone_size}, "
             rf"{len(s.contacts)} contacts, {int(s.rattler.sum())} rattler(s)")
    fig, ax = plt.subplots(figsize=(7.2, 5.6))
    draw(s, ax, a.margin, title)
    fig.tight_layout()
    tmp = a.output + ".tmp"
    fig.savefig(tmp, dpi=a.dpi, bbox_inches="tight", format=os.path.splitext(a.output)[1].lstrip(".") or "png")
    os.replace(tmp, a.output)


if __name__ == "__main__":
    main()
