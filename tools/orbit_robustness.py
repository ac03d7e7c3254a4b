#!/usr/bin/python3
"""Robustness of an orbit table to the numerics of `msfam transitions` (issue 21 item 3).

Usage: tools/orbit_robustness.py --msfam BUILD/tools/msfam --catalog CAT.h5 --out DIR
           [--threads 2] [--max-new 20000] [--variant NAME='ARGS' ...] [--only NAME,...]
           [--markdown TABLE.md]
       tools/orbit_robustness.py … --refollow S[,S…] [--baseline-map MAP.h5]

Shears every state of CAT.h5 once with the default settings (`baseline`) and once per
variant, makes each map's orbit report (`msfam orbits -o`), and compares every variant's
orbits and basins with the baseline's. Default variants (docs/methods.md §5.1):
  half-step     --max-step 0.01 --dgamma 5e-4   (largest continuation step and the fixed
                                                 protocol step both halved)
  tight-events  --event-tolerance 1e-14         (event strains located 100x tighter)
  cg            --minimizer cg                  (re-jams with conjugate gradients, not LM)
A map DIR/NAME.map.h5 that exists is reused (delete it to re-run that variant), so the
script can be rerun after an interruption or with more variants.

How states are compared between runs: a catalog state (row < catalog_states of the map) by
its catalog index, which every run shares; a state found while shearing (not in the
catalog; numbered per run) by its φ_J rounded to 1e-9, which cannot tell polarization
images apart (they share φ_J) — such matches are marked `~` in the table. An orbit of a
variant matches a baseline orbit when its set of state keys is the same.

Output (stdout, and --markdown FILE): per baseline orbit, its period, states, ⟨φ_J⟩ and
basin_starts, and for each variant `=` (same states) or `✗` (no orbit with these states)
and the matched orbit's basin_starts; then per variant the starts whose destination or
whose orbit differs from the baseline, the variant's orbits that the baseline lacks, its
CPU seconds and its map's event tallies. DIR/robustness.json holds the same figures.

--refollow S,…: instead of the whole catalog, shear only state S (and the new states its
trajectory reaches: `transitions --state-range S:S+1`) per variant, DIR/NAME.sS.map.h5, one
more such slice for every other catalog state the trajectory enters, and compare its φ_J at γ = 0, 1, 2, … with the trajectory of S in the baseline map
(--baseline-map, default DIR/baseline.map.h5, a whole map): the first γ at which φ_J
differs by more than 1e-9, and the cycle the variant's trajectory closes (states keyed as
above; at most --refollow-limit units). For a look at single orbits where a whole map costs too
much (N = 14).
"""
import argparse
import json
import os
import resource
import shlex
import subprocess
import sys

import h5py
import numpy as np

DEFAULT_VARIANTS = [
    ("baseline", []),
    ("half-step", ["--max-step", "0.01", "--dgamma", "5e-4"]),
    ("tight-events", ["--event-tolerance", "1e-14"]),
    ("cg", ["--minimizer", "cg"]),
]
PHI_KEY_DIGITS = 9  # φ_J to 1e-9: the destination comparison of bench/RESULTS.md "Maps and orbits"


def children_cpu():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def run(cmd, log):
    with open(log, "w") as err:
        p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=err, text=True)
    if p.returncode != 0:
        sys.exit(f"orbit_robustness.py: {shlex.join(cmd)} failed with exit {p.returncode} (see {log})")
    return p.stdout


def load_report(path):
    """Orbits (period, state ids, basin_starts), each start's orbit and dest, and φ_J."""
    with h5py.File(path, "r") as f:
        k0 = int(f.attrs["catalog_states"])
        off = f["orbits/state_offsets"][()]
        ids = f["orbits/states"][()]
        orbits = [dict(period=int(p), states=[int(s) for s in ids[off[o]:off[o + 1]]], basin_starts=int(b),
                       mean_phi_j=float(m))
                  for o, (p, b, m) in enumerate(zip(f["orbits/period"][()], f["orbits/basin_starts"][()],
                                                     f["orbits/mean_phi_j"][()]))]
        return dict(catalog_states=k0, orbits=orbits, orbit_of=f["states/orbit"][()][:k0],
                    dest=f["states/dest"][()][:k0], phi_j=f["states/phi_j"][()],
                    undetermined=int(f.attrs["undetermined"]))


def state_key(rep, s):
    if s < 0:
        return ("unknown",)
    if s < rep["catalog_states"]:
        return ("catalog", int(s))
    return ("phi", round(float(rep["phi_j"][s]), PHI_KEY_DIGITS))


def orbit_key(rep, o):
    return frozenset(state_key(rep, s) for s in rep["orbits"][o]["states"])


def describe_states(rep, o):
    parts = []
    for s in rep["orbits"][o]["states"]:
        k = state_key(rep, s)
        parts.append(str(k[1]) if k[0] == "catalog" else f"new φ_J {k[1]:.9f}")
    return " ↔ ".join(parts)


def compare(base, var):
    """Matches of the baseline's orbits in the variant and the starts that move."""
    if base["catalog_states"] != var["catalog_states"]:
        sys.exit("orbit_robustness.py: the maps do not start from the same catalog")
    var_index = {orbit_key(var, o): o for o in range(len(var["orbits"]))}
    match = [var_index.get(orbit_key(base, o), -1) for o in range(len(base["orbits"]))]
    base_keys = {orbit_key(base, o) for o in range(len(base["orbits"]))}
    extra = [o for o in range(len(var["orbits"])) if orbit_key(var, o) not in base_keys]
    dest_moved = [i for i in range(base["catalog_states"])
                  if state_key(base, base["dest"][i]) != state_key(var, var["dest"][i])]
    orbit_moved = []
    for i in range(base["catalog_states"]):
        ob, ov = int(base["orbit_of"][i]), int(var["orbit_of"][i])
        if not (ob >= 0 and ov >= 0 and match[ob] == ov) and not (ob < 0 and ov < 0):
            orbit_moved.append(i)
    return dict(match=match, extra=extra, dest_moved=dest_moved, orbit_moved=orbit_moved)


def trajectory(dest, s, limit=10000):
    """States from s under the map until a repeat or an unknown destination.
    Returns (states, cycle_start) with cycle_start the index where the cycle begins, or -1."""
    seen, states = {}, []
    while s >= 0 and s not in seen and len(states) < limit:
        seen[s] = len(states)
        states.append(int(s))
        s = int(dest[s])
    return states, (seen[s] if s >= 0 and s in seen else -1)


def refollow_map(args, name, extra, s):
    """The variant's slice map of catalog state s (sheared unless it exists): dest, φ_J, CPU s."""
    path = os.path.join(args.out, f"{name}.s{s}.map.h5")
    cpu = 0.0
    if not os.path.exists(path):
        t0 = children_cpu()
        run([args.msfam, "transitions", "--catalog", args.catalog, "--state-range", f"{s}:{s + 1}",
             "--threads", args.threads, "--max-new", args.max_new, *extra, "-o", path], path[:-3] + ".err")
        cpu = children_cpu() - t0
    with h5py.File(path, "r") as f:
        return f["map/dest"][()], f["map/phi_j"][()], cpu


def chained_trajectory(args, name, extra, s, k0, limit):
    """φ_J at γ = 0, 1, … of catalog state s under the variant, shearing one slice per catalog
    state the trajectory enters (a slice shears its start and the new states it reaches).
    States are keyed as in the orbit comparison (catalog index; new states by φ_J).
    Returns (φ_J list, index where the cycle starts or -1, CPU s)."""
    dest, phi, cpu = refollow_map(args, name, extra, s)
    here, cur, seen, seq = s, s, {}, []
    while len(seq) < limit:
        if cur < k0 and cur != here and dest[cur] < 0:  # a catalog state this slice did not shear
            dest, phi, c = refollow_map(args, name, extra, cur)
            cpu += c
            here = cur
        key = ("catalog", cur) if cur < k0 else ("phi", round(float(phi[cur]), PHI_KEY_DIGITS))
        if key in seen:
            return seq, seen[key], cpu
        seen[key] = len(seq)
        seq.append(float(phi[cur]))
        if dest[cur] < 0:
            return seq, -1, cpu
        cur = int(dest[cur])
    return seq, -1, cpu


def refollow(args, variants):
    with h5py.File(args.baseline_map or os.path.join(args.out, "baseline.map.h5"), "r") as f:
        base_dest, base_phi, k0 = f["map/dest"][()], f["map/phi_j"][()], int(f.attrs["catalog_states"])
    lines = ["| state | variant | default map | first γ with another φ_J | variant's trajectory | CPU s |",
             "|---|---|---|---|---|---|"]
    results = []
    for s in (int(x) for x in args.refollow.split(",")):
        if not 0 <= s < k0:
            sys.exit(f"orbit_robustness.py: --refollow state {s} is not a catalog state (0 … {k0 - 1})")
        b_states, b_cycle = trajectory(base_dest, s)
        if b_cycle < 0:
            sys.exit(f"orbit_robustness.py: state {s} has no orbit in the baseline map")
        b_period = len(b_states) - b_cycle
        for name, extra in variants.items():
            if name == "baseline":
                continue
            seq, cycle, cpu = chained_trajectory(args, name, extra, s, k0, args.refollow_limit)

            def base_at(g):  # the baseline's φ_J at γ = g, its cycle repeated
                return base_phi[b_states[g] if g < len(b_states) else b_states[b_cycle + (g - b_cycle) % b_period]]
            differs = next((g for g, v in enumerate(seq) if abs(v - base_at(g)) > 10 ** -PHI_KEY_DIGITS), None)
            if cycle >= 0:
                base_cycle = sorted(round(float(base_phi[x]), PHI_KEY_DIGITS) for x in b_states[b_cycle:])
                back = sorted(round(v, PHI_KEY_DIGITS) for v in seq[cycle:]) == base_cycle
                end = f"T = {len(seq) - cycle} after a transient of {cycle}" + (
                    " (back on the default map's orbit, by φ_J)" if back else "")
            else:
                end = f"no cycle within γ = {len(seq) - 1} (unknown destination or --refollow-limit)"
            same = differs is None and cycle >= 0 and len(seq) - cycle == b_period
            results.append(dict(state=s, variant=name, baseline_period=b_period, baseline_transient=b_cycle,
                                first_gamma_differs=differs, cycle_start=cycle, states=len(seq),
                                back_on_orbit=cycle >= 0 and back,
                                same_orbit=same, cpu_seconds=cpu))
            lines.append(f"| {s} | {name} | T = {b_period}, transient {b_cycle} | "
                         f"{'none' if differs is None else differs} | {'same orbit' if same else end} | {cpu:.1f} |")
    emit_table(lines, args.markdown)
    with open(os.path.join(args.out, "refollow.json"), "w") as f:
        json.dump(results, f, indent=1)


def emit_table(lines, markdown):
    """The markdown table on stdout and, with --markdown, in that file."""
    table = "\n".join(lines) + "\n"
    sys.stdout.write(table)
    if markdown:
        with open(markdown, "w") as f:
            f.write(table)


def map_tallies(map_json):
    try:
        j = json.load(open(map_json))
    except (OSError, ValueError):
        return {}
    return {k: j.get(k) for k in ("total_states", "new_states", "jumps", "kinks", "rejams", "stepping_steps",
                                   "not_ms_at_end", "unidentified", "jump_phi_violations")}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--msfam", required=True)
    ap.add_argument("--catalog", required=True)
    ap.add_argument("--out", required=True, help="directory for the maps, reports and robustness.json")
    ap.add_argument("--threads", default="2")
    ap.add_argument("--max-new", default="20000")
    ap.add_argument("--variant", action="append", default=[], metavar="NAME=ARGS",
                    help="add (or replace) a variant: NAME='--option value ...' (transitions options)")
    ap.add_argument("--only", help="comma-separated variant names to run and compare (baseline always)")
    ap.add_argument("--markdown", help="also write the table to this file")
    ap.add_argument("--refollow", help="comma-separated catalog states: shear only these per variant (see above)")
    ap.add_argument("--baseline-map", help="with --refollow: the whole default map (default DIR/baseline.map.h5)")
    ap.add_argument("--refollow-limit", type=int, default=200, help="with --refollow: follow at most this many strain units")
    args = ap.parse_args()
    variants = dict(DEFAULT_VARIANTS)
    for v in args.variant:
        name, eq, rest = v.partition("=")
        if not eq or not name:
            sys.exit(f"orbit_robustness.py: --variant must be NAME=ARGS, got '{v}'")
        variants[name] = shlex.split(rest)
    if args.only:
        keep = {"baseline", *args.only.split(",")}
        unknown = keep - set(variants)
        if unknown:
            sys.exit(f"orbit_robustness.py: unknown variant(s) {', '.join(sorted(unknown))}")
        variants = {k: v for k, v in variants.items() if k in keep}
    if not os.path.isfile(args.catalog):
        sys.exit(f"orbit_robustness.py: catalog {args.catalog} does not exist")
    os.makedirs(args.out, exist_ok=True)
    if args.refollow:
        return refollow(args, variants)

    reports, cpu = {}, {}
    for name, extra_args in variants.items():
        base = os.path.join(args.out, name)
        if not os.path.exists(base + ".map.h5"):
            t0 = children_cpu()
            out = run([args.msfam, "transitions", "--catalog", args.catalog, "--threads", args.threads,
                       "--max-new", args.max_new, "--json", *extra_args, "-o", base + ".map.h5"], base + ".map.err")
            cpu[name] = children_cpu() - t0
            with open(base + ".map.json", "w") as f:
                f.write(out)
            with open(base + ".cpu", "w") as f:
                f.write(f"{cpu[name]:.1f}\n")
        elif os.path.exists(base + ".cpu"):
            cpu[name] = float(open(base + ".cpu").read())
        run([args.msfam, "orbits", "--map", base + ".map.h5", "--json", "-o", base + ".orbits.h5"], base + ".orbits.err")
        reports[name] = load_report(base + ".orbits.h5")

    base = reports["baseline"]
    others = [n for n in variants if n != "baseline"]
    comparisons = {n: compare(base, reports[n]) for n in others}
    lines = ["| orbit | T | states | ⟨φ_J⟩ | basin starts | " + " | ".join(others) + " |",
             "|---|---|---|---|---|" + "---|" * len(others)]
    for o, orb in enumerate(base["orbits"]):
        approx = any(state_key(base, s)[0] == "phi" for s in orb["states"])
        cells = []
        for n in others:
            m = comparisons[n]["match"][o]
            cells.append("✗" if m < 0 else ("~" if approx else "=") + f" {reports[n]['orbits'][m]['basin_starts']}")
        lines.append(f"| {o} | {orb['period']} | {describe_states(base, o)} | {orb['mean_phi_j']:.6f} | "
                     f"{orb['basin_starts']} | " + " | ".join(cells) + " |")
    lines.append("")
    lines.append("| variant | options | starts with another destination | starts on another orbit | "
                 "orbits the baseline lacks | undetermined starts | CPU s |")
    lines.append("|---|---|---|---|---|---|---|")
    k0 = base["catalog_states"]
    lines.append(f"| baseline | (defaults) | — | — | — | "
                 f"{int(np.sum(base['orbit_of'] < 0))} | {cpu.get('baseline', float('nan')):.0f} |")
    for n in others:
        c, r = comparisons[n], reports[n]
        extra = "; ".join(f"T = {r['orbits'][o]['period']} ({describe_states(r, o)}, {r['orbits'][o]['basin_starts']} starts)"
                          for o in c["extra"]) or "none"
        lines.append(f"| {n} | `{shlex.join(variants[n])}` | {len(c['dest_moved'])} of {k0} | "
                     f"{len(c['orbit_moved'])} | {extra} | {int(np.sum(r['orbit_of'] < 0))} | "
                     f"{cpu.get(n, float('nan')):.0f} |")
    emit_table(lines, args.markdown)
    summary = {"catalog": args.catalog, "starts": k0,
               "variants": {n: {"options": variants[n], "cpu_seconds": cpu.get(n),
                                "map": map_tallies(os.path.join(args.out, n + ".map.json")),
                                "orbits": [dict(o, key=sorted(map(list, orbit_key(reports[n], k))))
                                           for k, o in enumerate(reports[n]["orbits"])]}
                            for n in variants}}
    for n in others:
        summary["variants"][n]["comparison"] = comparisons[n]
    with open(os.path.join(args.out, "robustness.json"), "w") as f:
        json.dump(summary, f, indent=1, default=int)


if __name__ == "__main__":
    main()
