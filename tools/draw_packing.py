#!/usr/bin/env python3
"""Draw a packing: disks by species, the sheared cell and the periodic images near its
boundary, backbone contacts as lines of width ∝ force, rattlers hatched; for a pair of
states (a shear event, a transition of the map, two catalog states) both side by side
with the contacts lost (before) and gained (after) highlighted.

Usage (the `msfam draw` subcommand runs this script):
  draw_packing.py --catalog CAT.h5 --index I [--second J] -o OUT.png|svg|pdf
  draw_packing.py --trajectory TRAJ.h5 --frame F -o OUT      (row F of /frames)
  draw_packing.py --trajectory TRAJ.h5 --event E -o OUT      (row E of /events: frames k−1, k)
  draw_packing.py --map MAP.h5 --catalog CAT.h5 --index I -o OUT   (state I and dest[I])
  draw_packing.py CAT.h5 --index I -o OUT                    (older form of --catalog)

Catalog states are drawn at their exact jamming point with the file's contacts and
forces. Trajectory frames and the map's new states store positions only (protocol states
at V/N ~ 1e-16, data/schema/trajectory.md): their contacts are the overlapping pair
images, the force of a harmonic contact is proportional to its overlap δ = (σ_ij − r)/σ_ij
(docs/methods.md §1), and rattlers are the disks left with fewer than d + 1 = 3 contacts
when such disks are removed one after another (docs/methods.md §3).

Lost/gained contacts compare the two states' contacts by particle labels (i, j) and
contact vector (the same image: vectors within 0.5 σ_s), so they are defined where both
states share labels: the two frames of a shear event. A map transition or two catalog
states are different labelings of their networks; there the contacts are drawn without
highlights.

Exit status 2 for bad input (a one-line message), 1 for other failures. Reads through the
package of this repository (python/msfam); Debian's python3-matplotlib (Agg).
"""
import argparse
import os
import sys
from dataclasses import dataclass
from typing import Optional

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "python"))  # installed

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection, PatchCollection  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Circle, Patch, Polygon  # noqa: E402

import msfam  # noqa: E402

SPECIES_COLOURS = ("#8fb8de", "#f4a261", "#90be6d", "#e76f51")
CONTACT = (0.75, 0.05, 0.05)
LOST = "#1f5fbf"
GAINED = "#1a9e3f"
SAME_IMAGE = 0.5  # σ_s: two contacts of the same pair are the same image if their vectors differ less


@dataclass
class Snapshot:
    """What is drawn: positions, cell, backbone contacts (vector from i, force)."""

    positions: np.ndarray   # [N, 2]
    diameters: np.ndarray   # [N]
    cell: msfam.Cell
    ci: np.ndarray          # [C] particle i of each contact
    cj: np.ndarray          # [C] particle j
    vec: np.ndarray         # [C, 2] from x_i to the touching image of j
    force: np.ndarray       # [C], any positive scale
    rattler: np.ndarray     # bool [N]
    title: str


def from_state(s: "msfam.State", label: str) -> Snapshot:
    vec = s.contacts.vectors(s.positions, s.cell) if len(s.contacts) else np.zeros((0, 2))
    title = (rf"{label}: N = {s.n}, $\gamma$ = {s.cell.gamma:g}, $\phi_J$ = {s.phi_j:.6f}" "\n"
             rf"class {s.eigen_class}, polarization {s.polarization}; $N'$ = {s.backbone_size}, "
             rf"{len(s.contacts)} contacts, {int(s.rattler.sum())} rattler(s)")
    return Snapshot(s.positions, s.diameters, s.cell, s.contacts.i, s.contacts.j, vec,
                    s.contacts.force, s.rattler.astype(bool), title)


def overlap_contacts(positions, diameters, cell):
    """Overlapping pair images (i < j, any image within |m|, |n| ≤ 2): i, j, vectors, δ."""
    p = np.asarray(positions, float)
    n = len(p)
    ci, cj, vec, delta = [], [], [], []
    for i in range(n):
        for j in range(i + 1, n):
            sigma = 0.5 * (diameters[i] + diameters[j])
            for m in range(-2, 3):
                for k in range(-2, 3):
                    v = p[j] - p[i] + m * cell.a1 + k * cell.a2
                    r = np.hypot(*v)
                    if r < sigma:
                        ci.append(i), cj.append(j), vec.append(v), delta.append((sigma - r) / sigma)
    return (np.array(ci, int), np.array(cj, int), np.array(vec, float).reshape(-1, 2),
            np.array(delta, float))


def backbone(n, ci, cj):
    """Rattlers: disks with fewer than 3 contacts, removed one after another (2D: d + 1)."""
    rattler = np.zeros(n, bool)
    while True:
        keep = ~rattler[ci] & ~rattler[cj]
        z = np.bincount(ci[keep], minlength=n) + np.bincount(cj[keep], minlength=n)
        new = ~rattler & (z < 3)
        if not new.any():
            return rattler, keep
        rattler |= new


def from_positions(positions, diameters, cell, title_head):
    ci, cj, vec, delta = overlap_contacts(positions, diameters, cell)
    rattler, keep = backbone(len(diameters), ci, cj)
    phi = float(np.pi * np.sum(np.asarray(diameters) ** 2) / 4 / cell.area)
    title = (rf"{title_head}: N = {len(diameters)}, $\gamma$ = {cell.gamma:.6g}, "
             rf"$\phi$ = {phi:.6f} (protocol state)" "\n"
             rf"$N'$ = {int((~rattler).sum())}, {int(keep.sum())} contacts (overlaps), "
             rf"{int(rattler.sum())} rattler(s)")
    return Snapshot(np.asarray(positions, float), np.asarray(diameters, float), cell, ci[keep], cj[keep],
                    vec[keep], delta[keep], rattler, title)


def unmatched(a: Snapshot, b: Snapshot):
    """Contacts of a with no contact of b between the same particles through the same image."""
    out = []
    for c in range(len(a.ci)):
        same = (b.ci == a.ci[c]) & (b.cj == a.cj[c])
        if not same.any() or np.min(np.hypot(*(b.vec[same] - a.vec[c]).T)) > SAME_IMAGE:
            out.append(c)
    return np.array(out, int)


def draw(snap: Snapshot, ax, margin=0.35, highlight=None, highlight_colour=LOST, highlight_label=""):
    """One snapshot on `ax`; `highlight` = indices of contacts drawn in `highlight_colour`."""
    cell = snap.cell
    a1, a2 = cell.a1, cell.a2
    corners = np.array([[0, 0], a1, a1 + a2, a2])
    pos = cell.wrap(snap.positions)
    f = snap.force
    fmax = f.max() if len(f) else 1.0
    marked = np.zeros(len(f), bool)
    if highlight is not None and len(highlight):
        marked[highlight] = True
    sizes = np.unique(snap.diameters)
    # Bounding box of the view: the cell plus `margin` of its side on every side.
    lo = corners.min(axis=0) - margin * cell.L
    hi = corners.max(axis=0) + margin * cell.L
    disks_in, disks_out, rattlers, segs, widths, colours = [], [], [], [], [], []
    reach = int(np.ceil(abs(cell.gamma))) + 2
    for a in range(-reach, reach + 1):
        for b in (-1, 0, 1):
            shift = a * a1 + b * a2
            home = a == 0 and b == 0
            alpha = 1.0 if home else 0.35
            for i, (p, d) in enumerate(zip(pos + shift, snap.diameters)):
                r = d / 2
                if np.any(p + r < lo) or np.any(p - r > hi):
                    continue
                c = Circle(p, r)
                c.set_facecolor(SPECIES_COLOURS[int(np.searchsorted(sizes, d)) % len(SPECIES_COLOURS)])
                c.set_edgecolor("black")
                c.set_alpha(alpha)
                (disks_in if home else disks_out).append(c)
                if snap.rattler[i]:
                    rattlers.append(Circle(p, r, fill=False, hatch="////", edgecolor="#444444",
                                           linewidth=0.8, alpha=1.0 if home else 0.4))
            for c in range(len(f)):
                p0 = pos[snap.ci[c]] + shift
                p1 = p0 + snap.vec[c]
                if (np.all(p0 < lo) or np.all(p0 > hi)) and (np.all(p1 < lo) or np.all(p1 > hi)):
                    continue
                segs.append([p0, p1])
                widths.append(0.5 + 4.5 * f[c] / fmax)
                rgb = matplotlib.colors.to_rgb(highlight_colour) if marked[c] else CONTACT
                colours.append((*rgb, alpha))
    for group in (disks_out, disks_in):
        ax.add_collection(PatchCollection(group, match_original=True))
    for r in rattlers:
        ax.add_patch(r)
    ax.add_collection(LineCollection(segs, linewidths=widths, colors=colours, capstyle="round", zorder=3))
    ax.add_patch(Polygon(corners, closed=True, fill=False, edgecolor="black", linewidth=1.6,
                         linestyle="--", zorder=4))
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal")
    ax.set_xlabel(r"$x/\sigma_s$")
    ax.set_ylabel(r"$y/\sigma_s$")
    ax.set_title(snap.title, fontsize=9)
    handles = [Patch(facecolor=SPECIES_COLOURS[k % len(SPECIES_COLOURS)], edgecolor="black",
                     label=rf"$\sigma = {d:g}$") for k, d in enumerate(sizes)]
    if snap.rattler.any():
        handles.append(Patch(facecolor="white", edgecolor="#444444", hatch="////", label="rattler"))
    handles.append(Line2D([], [], color=CONTACT, linewidth=3, label=r"contact (width $\propto f$)"))
    if marked.any():
        handles.append(Line2D([], [], color=highlight_colour, linewidth=3,
                              label=f"{highlight_label} ({int(marked.sum())})"))
    handles.append(Line2D([], [], color="black", linestyle="--", label="cell"))
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(0.0, -0.12), ncol=3, fontsize=7,
              frameon=False)


class BadInput(Exception):
    """Input the user can fix: exit status 2."""


def load(path, kind, types):
    if not os.path.isfile(path):
        raise BadInput(f"{kind} {path} does not exist")
    try:
        obj = msfam.load(path)
    except (OSError, msfam.MsfamFileError) as e:
        raise BadInput(f"{path} is not an msfam file ({e})")
    if not isinstance(obj, types):
        raise BadInput(f"{path} is not a {kind} (stage {obj.provenance.stage})")
    return obj


def catalog_state(cat, index, path):
    if not 0 <= index < len(cat.states):
        raise BadInput(f"--index must be in 0 … {len(cat.states) - 1} (states of {path}), got {index}")
    return cat.states[index]


def snapshots(a):
    """The snapshots and highlights asked for: [(Snapshot, highlight, colour, label)], suptitle."""
    if a.trajectory:
        traj = load(a.trajectory, "shear trajectory", msfam.Trajectory)
        rows = [(p, k) for p in traj.paths for k in range(len(p.frames.get("step", [])))]
        rows.sort(key=lambda pk: (pk[0].index, int(pk[0].frames["step"][pk[1]])))
        if not rows:
            raise BadInput(f"{a.trajectory} has no frames (shear with --frame-stride K > 0)")

        def snap(p, k, head):
            cell = msfam.Cell(float(p.frames["box_length"][k]), float(p.frames["gamma"][k]))
            return from_positions(p.frames["positions"][k], traj.diameters, cell, head)

        if a.frame is not None:
            if not 0 <= a.frame < len(rows):
                raise BadInput(f"--frame must be in 0 … {len(rows) - 1} (frames of {a.trajectory}), got {a.frame}")
            p, k = rows[a.frame]
            step = int(p.frames["step"][k])
            return [(snap(p, k, f"trajectory {p.index} (start {p.start}), step {step}"), None, None, "")], None
        events = [(p, e) for p in traj.paths for e in range(len(p.events.get("step", [])))]
        if not 0 <= a.event < len(events):
            raise BadInput(f"--event must be in 0 … {len(events) - 1} (events of {a.trajectory}), got {a.event}")
        p, e = events[a.event]
        step = int(p.events["step"][e])
        at = {int(s): k for k, s in enumerate(p.frames.get("step", []))}
        if step - 1 not in at or step not in at:
            raise BadInput(f"event {a.event} (trajectory {p.index}, step {step - 1} → {step}) has no frames on "
                           f"both sides: shear with --frame-stride 1")
        before = snap(p, at[step - 1], f"before: step {step - 1}")
        after = snap(p, at[step], f"after: step {step}")
        kind = {0: "jump", 1: "kink", 2: "continuous change"}.get(int(p.events["type"][e]), "event")
        sup = (rf"event {a.event} of {os.path.basename(a.trajectory)}: {kind} at $\gamma$ = "
               rf"{p.events['gamma'][e]:.9g}, $\phi_J$ {p.events['phi_before'][e]:.6f} → "
               rf"{p.events['phi_after'][e]:.6f}; recorded {int(p.events['n_lost'][e])} lost, "
               rf"{int(p.events['n_gained'][e])} gained")
        return [(before, unmatched(before, after), LOST, "lost"),
                (after, unmatched(after, before), GAINED, "gained")], sup
    if not a.catalog:
        raise BadInput("give --catalog CAT.h5 (with --index) or --trajectory TRAJ.h5 (with --frame or --event)")
    cat = load(a.catalog, "catalog", msfam.Catalog)
    if a.index is None:
        raise BadInput("--catalog needs --index I")
    s = catalog_state(cat, a.index, a.catalog)
    first = from_state(s, f"state {s.index} of {os.path.basename(a.catalog)}")
    if a.map:
        tmap = load(a.map, "transition map", msfam.TransitionMap)
        if tmap.catalog_states != len(cat.states):
            raise BadInput(f"{a.map} was not made from {a.catalog} ({tmap.catalog_states} catalog states, "
                           f"not {len(cat.states)})")
        d = int(tmap.dest[a.index])
        if d < 0:
            raise BadInput(f"state {a.index} has no destination in {a.map} (dest = -1)")
        if d < tmap.catalog_states:
            second = from_state(cat.states[d], f"after one strain unit: state {d}")
        else:
            ns = tmap.new_states
            k = d - tmap.catalog_states
            cell = msfam.Cell(float(ns["box_length"][k]), 0.0)
            second = from_positions(ns["positions"][k], s.diameters, cell, f"after one strain unit: new state {d}")
        sup = (f"transition {a.index} → {d} of {os.path.basename(a.map)} (the two states are labelled "
               f"independently: no lost/gained contacts drawn)")
        return [(first, None, None, ""), (second, None, None, "")], sup
    if a.second is not None:
        t = catalog_state(cat, a.second, a.catalog)
        second = from_state(t, f"state {t.index}")
        return [(first, None, None, ""), (second, None, None, "")], None
    return [(first, None, None, "")], None


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("catalog_positional", nargs="?", metavar="CAT.h5", help="older form of --catalog")
    ap.add_argument("--catalog")
    ap.add_argument("--index", type=int)
    ap.add_argument("--second", type=int, help="a second catalog state drawn beside the first")
    ap.add_argument("--map", help="transition map: draw --index and its destination")
    ap.add_argument("--trajectory")
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--frame", type=int, help="row of /frames")
    g.add_argument("--event", type=int, help="row of /events (frames k−1 and k must exist)")
    ap.add_argument("-o", "--output", required=True)
    ap.add_argument("--margin", type=float, default=0.35,
                    help="periodic images shown this fraction of L beyond the cell")
    ap.add_argument("--dpi", type=int, default=150)
    a = ap.parse_args(argv)
    a.catalog = a.catalog or a.catalog_positional
    fmt = os.path.splitext(a.output)[1].lstrip(".").lower()
    try:
        if fmt not in ("png", "svg", "pdf"):
            raise BadInput(f"-o {a.output}: the file name must end in .png, .svg or .pdf")
        if a.trajectory and (a.catalog or a.map or a.second is not None):
            raise BadInput("--trajectory does not combine with --catalog, --map or --second")
        if a.trajectory and a.frame is None and a.event is None:
            raise BadInput("--trajectory needs --frame F or --event E")
        if not a.trajectory and (a.frame is not None or a.event is not None):
            raise BadInput("--frame and --event need --trajectory")
        if a.map and a.second is not None:
            raise BadInput("--map draws the destination of --index: no --second")
        if not (0 <= a.margin <= 2) or not (10 <= a.dpi <= 1200):
            raise BadInput("--margin must be in [0, 2] and --dpi in [10, 1200]")
        panels, sup = snapshots(a)
    except BadInput as e:
        print(f"draw_packing.py: error: {e}", file=sys.stderr)
        return 2
    fig, axes = plt.subplots(1, len(panels), figsize=(6.4 * len(panels), 6.4), squeeze=False)
    for ax, (snap, hl, colour, label) in zip(axes[0], panels):
        draw(snap, ax, a.margin, hl, colour or LOST, label)
    if sup:
        fig.suptitle(sup, fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.93) if sup else (0, 0, 1, 1))
    tmp = f"{a.output}.tmp.{os.getpid()}"
    try:
        fig.savefig(tmp, dpi=a.dpi, bbox_inches="tight", format=fmt)
        os.replace(tmp, a.output)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
    return 0


if __name__ == "__main__":
    sys.exit(main())
