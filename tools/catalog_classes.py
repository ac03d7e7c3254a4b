#!/usr/bin/python3
"""One CSV row per eigenvalue class of a catalog file (enumerate, merge or explore).

Usage: tools/catalog_classes.py CATALOG.h5 [-o CLASSES.csv] [--positions POSITIONS.csv]

Columns: class, phi_j (of the class's first state, the Newton-solved jamming point),
backbone_size (N'), contacts (backbone contacts), states (found), predicted_states
(lattice-symmetry images), trial_count (trials that reached the class), kick_hits
(exploration moves that reached it; 0 for enumerate/merge files), found_by (how the class
entered the catalog, from its earliest state: trial, image, or the exploration protocol
whose move added it — kick:NAME, break:NAME for contact-breaking moves, restart:NAME for
the random restarts of `msfam catalog`). Comment lines at the top give the file's
provenance (stage, command line, version, counts).

--positions: one representative packing per class (the class's representative state) at
its exact jamming point, one row per disk: class, disk, diameter, x, y (σ_s units,
/packings/positions_jamming), box_length_jamming (cell side L at jamming) and gamma,
repeated on every row so the file is one flat table. Rattlers are as stored there.
Schema of the input: data/schema/catalog.md.
"""
import argparse
import csv
import sys

import h5py
import numpy as np

FOUND_BY = {0: "trial", 1: "kick", 2: "image", 3: "break", 4: "restart"}
RANK = {0: 0, 1: 1, 3: 1, 4: 1, 2: 2}  # a class entered with its trial, else its move, else its image


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("catalog")
    ap.add_argument("-o", "--output", help="CSV file (default: stdout)")
    ap.add_argument("--positions", help="CSV of one representative packing per class at its jamming point")
    args = ap.parse_args()
    try:
        f = h5py.File(args.catalog, "r")
    except OSError as e:
        sys.exit(f"catalog_classes.py: cannot read {args.catalog}: {e}")
    with f:
        if f.attrs.get("stage") not in ("enumerate", "merge", "explore", "catalog"):
            sys.exit(f"catalog_classes.py: {args.catalog} is not a catalog file")
        p = f["packings"]
        cls = p["eigen_class"][()]
        hits = p["explore_hits"][()] if "explore_hits" in p else np.zeros(len(cls), dtype=np.int64)
        found = p["found_by"][()] if "found_by" in p else np.zeros(len(cls), dtype=np.uint8)
        rep = f["classes/representative"][()]
        fbp = p["found_by_protocol"][()] if "found_by_protocol" in p else np.full(len(cls), -1)
        names = [n.decode() if isinstance(n, bytes) else n for n in f["explore/protocols"][()]] \
            if "explore/protocols" in f else []

        def how(members):
            k = min(members, key=lambda m: (RANK[int(found[m])], m))
            kind, q = int(found[k]), int(fbp[k])
            if kind in (1, 3, 4) and 0 <= q < len(names) and names[q]:
                return names[q] if ":" in names[q] else f"kick:{names[q]}"
            return FOUND_BY[kind]
        out = open(args.output, "w", newline="") if args.output else sys.stdout
        for key in ("stage", "command_line", "msfam_version", "n", "gamma", "protocol", "seed", "trials",
                    "distinct", "distinct_polarized", "predicted_polarized", "explore_closed"):
            if key in f.attrs:
                value = f.attrs[key]
                out.write(f"# {key}: {value.decode() if isinstance(value, bytes) else value}\n")
        w = csv.writer(out, lineterminator="\n")
        w.writerow(["class", "phi_j", "backbone_size", "contacts", "states", "predicted_states",
                    "trial_count", "kick_hits", "found_by"])
        for c, r in enumerate(rep):
            members = np.where(cls == c)[0]
            w.writerow([c, f"{p['phi_j'][r]:.15f}", int(p["backbone_size"][r]), int(p["n_contacts"][r]),
                        int(f["classes/states"][c]), int(f["classes/predicted_states"][c]),
                        int(f["classes/count"][c]), int(hits[members].sum()), how(members)])
        if args.positions:
            x = p["positions_jamming"][()]
            diam = p["diameters"][()]
            L = p["box_length_jamming"][()]
            gamma = p["gamma"][()] if "gamma" in p else np.full(len(cls), f.attrs.get("gamma", 0.0))
            with open(args.positions, "w", newline="") as pos:
                pw = csv.writer(pos, lineterminator="\n")
                pw.writerow(["class", "disk", "diameter", "x", "y", "box_length_jamming", "gamma"])
                for c, r in enumerate(rep):
                    for i in range(x.shape[1]):
                        d = diam[r][i] if np.ndim(diam) == 2 else diam[i]
                        pw.writerow([c, i, f"{d:.17g}", f"{x[r, i, 0]:.17g}", f"{x[r, i, 1]:.17g}",
                                     f"{L[r]:.17g}", f"{gamma[r]:.17g}"])


if __name__ == "__main__":
    main()
