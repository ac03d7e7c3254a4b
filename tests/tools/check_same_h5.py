"""Compare two HDF5 files dataset for dataset, bit for bit (dtype, shape and bytes), and
their attributes (root, groups, datasets), except the timing ones: the attributes
`seconds` and `command_line`, and the datasets given with --skip (e.g. paths/seconds).
Prints the names that differ and exits 1, else exits 0. Used by tests/tools/test_mpi_cli.sh."""
import argparse
import sys

import h5py
import numpy as np

TIMING_ATTRS = {"seconds", "command_line"}


def objects(f):
    names = {"/": f}
    f.visititems(lambda n, o: names.__setitem__(n, o))
    return names


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--skip", action="append", default=[])
    args = ap.parse_args()
    a, b = h5py.File(args.a, "r"), h5py.File(args.b, "r")
    oa, ob = objects(a), objects(b)
    bad = [f"(only in one file: {n})" for n in sorted(set(oa) ^ set(ob))]
    datasets = 0
    for name in sorted(set(oa) & set(ob)):
        x, y = oa[name], ob[name]
        if isinstance(x, h5py.Dataset) != isinstance(y, h5py.Dataset):
            bad.append(f"(kind of {name})")
            continue
        if isinstance(x, h5py.Dataset) and name not in args.skip:
            datasets += 1
            u, v = x[()], y[()]
            if isinstance(u, np.ndarray) and u.dtype.kind == "O":  # strings
                same = u.shape == v.shape and list(u.ravel()) == list(v.ravel())
            else:
                u, v = np.asarray(u), np.asarray(v)
                same = u.dtype == v.dtype and u.shape == v.shape and u.tobytes() == v.tobytes()
            if not same:
                bad.append(name)
        for k in sorted(set(x.attrs) | set(y.attrs)):
            if k in TIMING_ATTRS:
                continue
            if k not in x.attrs or k not in y.attrs or not np.array_equal(x.attrs[k], y.attrs[k]):
                bad.append(f"{name}@{k}")
    if datasets == 0:
        bad.append("(no datasets compared)")
    print(" ".join(bad) if bad else f"{datasets} datasets equal")
    sys.exit(1 if bad else 0)


main()
