#!/usr/bin/python3
"""Discovery curves of a `msfam catalog` file: distinct classes and states against CPU time, per method.

Usage: tools/plot_catalog_discovery.py CATALOG.h5 -o FIGURE.png [--title TEXT] [--known C/S]

Reads the file's completeness record (root attribute `catalog_record`, data/schema/catalog.md):
`trial_chunks` (after every chunk of random trials: trials, classes, states, CPU seconds so
far) and `explore_rounds` (after every exploration round: classes, states, CPU seconds so far
and, per protocol of `explore_protocols` — break:NAME, kick protocols NAME, restart:NAME —
its moves, CPU seconds and the classes and states its moves added). Within a round the
methods ran in the order msfam runs them (sim/explore.hpp: contact-breaking move sets, then
kicks and restarts in protocol order, then the symmetry images), so the curve is drawn phase
by phase, each segment in its method's colour.

Left: classes (solid) and states (dashed) against the process's cumulative CPU seconds.
Right: per method, the classes it added against its own moves (jams; trials for the random
trials), log scale: the yield per jam of each method. --known C/S draws the known totals
as horizontal lines. Files of binaries before the per-protocol record have round totals only:
those rounds are drawn in one colour ("round").
"""
import argparse
import json
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def method_kind(name):
    if name.startswith("break:"):
        return "contact breaking " + name[len("break:"):]
    if name.startswith("restart:"):
        return "restarts " + name[len("restart:"):]
    return "kicks " + name


def phases(record):
    """(method, cpu, classes, states, moves) after every phase, in run order."""
    out = []
    names = record.get("explore_protocols", [])
    for c in record.get("trial_chunks", []):
        out.append(("trials", c["cpu_seconds"], c["classes"], c["states"], c["trials"]))
    cpu, classes, states = (out[-1][1], out[-1][2], out[-1][3]) if out else (0.0, 0, 0)
    for r in record.get("explore_rounds", []):
        qcpu = r.get("protocol_cpu_seconds")
        if not qcpu or not names:
            out.append(("round", r["cpu_seconds"], r["classes"], r["states"], r.get("kicks", 0)))
        else:
            order = [q for q, n in enumerate(names) if n.startswith("break:")] + \
                    [q for q, n in enumerate(names) if not n.startswith("break:")]
            for q in order:
                if r["protocol_kicks"][q] == 0:
                    continue  # paused or nothing to break this round
                cpu += qcpu[q]
                classes += r["protocol_new_classes"][q]
                states += r["protocol_new_states"][q]
                out.append((method_kind(names[q]), cpu, classes, states, r["protocol_kicks"][q]))
            # Images (states only) and the round's overhead close the round at its totals.
            out.append(("images", r["cpu_seconds"], r["classes"], r["states"], 0))
        cpu, classes, states = r["cpu_seconds"], r["classes"], r["states"]
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("catalog")
    ap.add_argument("-o", "--output", required=True)
    ap.add_argument("--title", default=None)
    ap.add_argument("--known", default=None, help="known classes/states, e.g. 165/612")
    args = ap.parse_args()
    try:
        with h5py.File(args.catalog, "r") as f:
            if f.attrs.get("stage") != "catalog" or "catalog_record" not in f.attrs:
                sys.exit(f"plot_catalog_discovery.py: {args.catalog} is not a `msfam catalog` file")
            record = json.loads(f.attrs["catalog_record"])
            n = int(f.attrs["n"])
            gamma = float(f.attrs["gamma"])
            closed = int(f.attrs.get("explore_closed", 0))
    except OSError as e:
        sys.exit(f"plot_catalog_discovery.py: cannot read {args.catalog}: {e}")
    ph = phases(record)
    if not ph:
        sys.exit(f"plot_catalog_discovery.py: {args.catalog} has no trial chunks or rounds in its record")
    methods = []
    for m, *_ in ph:
        if m not in methods:
            methods.append(m)
    colour = {m: plt.cm.tab10(k % 10) for k, m in enumerate(methods)}
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(12, 4.8))
    sx = ax.twinx()  # states on their own axis
    prev = (0.0, 0, 0)
    drawn = set()
    for m, cpu, classes, states, _ in ph:
        label = m if m not in drawn else None
        drawn.add(m)
        ax.plot([prev[0], cpu], [prev[1], classes], "-", color=colour[m], lw=2, label=label)
        sx.plot([prev[0], cpu], [prev[2], states], "--", color=colour[m], lw=1.2)
        prev = (cpu, classes, states)
    if args.known:
        kc, ks = (int(v) for v in args.known.split("/"))
        ax.axhline(kc, color="0.5", lw=0.8, ls=":")
        ax.text(0, kc, f" known {kc} classes", va="bottom", fontsize=8, color="0.4")
        sx.axhline(ks, color="0.7", lw=0.8, ls=":")
    ax.set_xlabel("CPU seconds (cumulative, all threads)")
    ax.set_ylabel("distinct classes (solid)")
    sx.set_ylabel("distinct states (dashed)")
    ax.set_ylim(0, None)
    sx.set_ylim(0, None)
    ax.legend(fontsize=8, loc="lower right")
    ax.grid(alpha=0.3)
    # Right: per method, classes it added against its own moves.
    per = {}
    for m, cpu, classes, states, moves in ph:
        per.setdefault(m, [])
    trial_points = [(moves, classes) for m, _, classes, _, moves in ph if m == "trials"]
    if trial_points:
        bx.plot([t for t, _ in trial_points], [c for _, c in trial_points], "o-", color=colour["trials"], ms=3,
                label="trials (classes found)")
    prev_classes = trial_points[-1][1] if trial_points else 0
    totals = {}
    last = prev_classes
    for m, _, classes, _, moves in ph:
        if m in ("trials", "images"):
            last = classes
            continue
        t = totals.setdefault(m, [0, 0, []])
        t[0] += moves
        t[1] += classes - last
        t[2].append((t[0], t[1]))
        last = classes
    for m, (_, _, pts) in totals.items():
        bx.plot([p[0] for p in pts], [max(p[1], 0.8) for p in pts], "o-", color=colour[m], ms=3, label=f"{m} (classes added)")
    bx.set_xscale("log")
    bx.set_yscale("log")
    bx.set_xlabel("moves of the method (jams; trials)")
    bx.set_ylabel("classes the method added (0 drawn at 0.8)")
    bx.legend(fontsize=8, loc="upper left")
    bx.grid(alpha=0.3, which="both")
    final = ph[-1]
    fig.suptitle(args.title or f"msfam catalog N = {n}, γ = {gamma:g}: {final[2]} classes / {final[3]} states, "
                 f"{'closed' if closed else 'NOT closed'}, {final[1]:.0f} CPU-s")
    fig.tight_layout()
    fig.savefig(args.output, dpi=120)


if __name__ == "__main__":
    main()
