#!/usr/bin/env python3
"""Write one packing as a HOOMD-blue GSD file (frame 0); called by `msfam export --format gsd`.

Usage: export_gsd.py FRAME.json OUT.gsd

FRAME.json (written by tools/cmd_export.cpp) holds the frame already in HOOMD's
conventions: box [Lx, Ly, Lz, xy, xz, yz] (2D: Lz = 0, xy = gamma), positions wrapped
into the centred box, diameters, typeid, types, rattler, phi_j, gamma. The hoomd schema
stores position, diameter and box as float32; the float64 values go into the log chunks
log/msfam/position ([N, 3]), log/msfam/diameter, log/msfam/box, so that a reader can
round-trip them exactly. Uses Debian's python3-gsd (2.x).
"""
import json
import sys


def main():
    if len(sys.argv) != 3:
        print("usage: export_gsd.py FRAME.json OUT.gsd", file=sys.stderr)
        return 2
    try:
        import numpy as np
        import gsd.hoomd
    except ImportError as e:
        print(f"python3-gsd and python3-numpy are needed ({e}); apt-get install python3-gsd",
              file=sys.stderr)
        return 3
    with open(sys.argv[1]) as f:
        d = json.load(f)
    pos = np.zeros((len(d["positions"]), 3), dtype=np.float64)
    pos[:, :2] = np.asarray(d["positions"], dtype=np.float64)
    box = np.asarray(d["box"], dtype=np.float64)
    diam = np.asarray(d["diameters"], dtype=np.float64)
    snap = gsd.hoomd.Snapshot()
    snap.configuration.step = 0
    snap.configuration.dimensions = 2
    snap.configuration.box = box
    snap.particles.N = len(pos)
    snap.particles.types = list(d["types"])
    snap.particles.typeid = np.asarray(d["typeid"], dtype=np.uint32)
    snap.particles.position = pos
    snap.particles.diameter = diam
    snap.log["msfam/position"] = pos
    snap.log["msfam/diameter"] = diam
    snap.log["msfam/box"] = box
    snap.log["msfam/rattler"] = np.asarray(d["rattler"], dtype=np.uint8)
    snap.log["msfam/phi_j"] = np.asarray([d["phi_j"]], dtype=np.float64)
    with gsd.hoomd.open(name=sys.argv[2], mode="wb") as f:
        f.append(snap)
    return 0


if __name__ == "__main__":
    sys.exit(main())
