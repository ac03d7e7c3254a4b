#!/usr/bin/python3
"""One CSV row per eigenvalue class of a catalog file (enumerate, merge or explore).

Usage: tools/catalog_classes.py CATALOG.h5 [-o CLASSES.csv]

Columns: class, phi_j (of the class's first state, the Newton-solved jamming point),
backbone_size (N'), contacts (backbone contacts), states (found), predicted_states
(lattice-symmetry images), trial_count (trials that reached the class), kick_hits
(explore kicks that reached it; 0 for enumerate/merge files), found_by (how the class
entered the catalog: trial, kick or image, from its earliest state). Comment lines at the
top give the file's provenance (stage, command line, version, counts).
Schema of the input: data/schema/catalog.md.
"""
import argparse
import csv
import sys

import h5py
import numpy as np

FOUND_BY = {0: "trial", 1: "kick", 2: "image"}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("catalog")
    ap.add_argument("-o", "--output", help="CSV file (default: stdout)")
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
                        int(f["classes/count"][c]), int(hits[members].sum()), FOUND_BY[int(found[members].min())]])


if __name__ == "__main__":
    main()
