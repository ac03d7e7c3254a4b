#!/usr/bin/env python3
"""Checks a drawn packing image: check_image.py FILE [--colour RRGGBB ...] [--min-size W H].

PNG: at least W × H pixels, a grey-level standard deviation above 20 (not blank or one
colour), at least 8 distinct colours, and for every --colour at least 30 pixels within 12
of it per channel (the contact red, the species fills, the lost/gained highlight: the
parts the drawing is meant to show). SVG/PDF: the file starts as one and is larger than
5 kB. Exit 1 with one line per failure.
"""
import argparse
import sys

import numpy as np


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("path")
    ap.add_argument("--colour", action="append", default=[])
    ap.add_argument("--min-size", type=int, nargs=2, default=(300, 300))
    a = ap.parse_args()
    data = open(a.path, "rb").read()
    fails = []
    if a.path.endswith(".svg"):
        if b"<svg" not in data[:2000] or len(data) < 5000:
            fails.append(f"{a.path}: not an SVG of more than 5 kB ({len(data)} bytes)")
    elif a.path.endswith(".pdf"):
        if not data.startswith(b"%PDF") or len(data) < 5000:
            fails.append(f"{a.path}: not a PDF of more than 5 kB ({len(data)} bytes)")
    else:
        from PIL import Image
        img = np.asarray(Image.open(a.path).convert("RGB")).astype(int)
        h, w, _ = img.shape
        if w < a.min_size[0] or h < a.min_size[1]:
            fails.append(f"{a.path}: {w}×{h} pixels, smaller than {a.min_size[0]}×{a.min_size[1]}")
        grey = img.mean(axis=2)
        if grey.std() < 20:
            fails.append(f"{a.path}: grey-level std {grey.std():.1f} < 20 (blank image)")
        colours = len(np.unique(img.reshape(-1, 3), axis=0))
        if colours < 8:
            fails.append(f"{a.path}: {colours} distinct colours")
        for c in a.colour:
            rgb = np.array([int(c[k:k + 2], 16) for k in (0, 2, 4)])
            hits = int(np.all(np.abs(img - rgb) <= 12, axis=2).sum())
            if hits < 30:
                fails.append(f"{a.path}: colour #{c} on {hits} pixels (< 30)")
        print(f"     {a.path}: {w}×{h}, grey std {grey.std():.1f}, {colours} colours")
    for f in fails:
        print("FAIL", f)
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main())
