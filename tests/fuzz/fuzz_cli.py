#!/usr/bin/env python3
"""Fuzzing harness of the msfam readers (issue 23; docs/methods.md §11 "Robustness").

Makes real files of every schema the CLI writes and reads (catalog, explored catalog,
transition map, shear trajectory, family map) with the msfam binary, then mutates them
with h5py and at the byte level and feeds each mutant to a subcommand that reads that
schema, under a timeout. Every run must end in

  * exit 0 with a sane result: the output file exists, is HDF5 (or the export text),
    no temporary file is left beside it; or
  * exit 1 or 2 with exactly one line "msfam: error: ..." on stderr (warnings aside);

and never in a signal, a timeout, another exit code, a sanitizer report, a temporary
file left behind or a changed input file.

Mutations (per dataset or root attribute, chosen at random from a seeded RNG):
truncate, extend, empty, reshape, dtype (float <-> int), delete, index (9999, -5, -1,
2^62, n, K), float (NaN, +-inf, +-1e300, 0, -3, 1e-300), scale (x 1.01 or x -1),
swap (two entries), attribute (delete, NaN, -1, 0, 9999, 2^62, a string, a float for
an int), flip (1-16 random bytes of the file), cut (the file truncated).

usage: fuzz_cli.py --msfam BIN --work DIR [--mutations N] [--seed S] [--timeout T]
                   [--jobs J] [--report FILE.json]
Exit status 0 if every run met the contract, 1 otherwise (failures listed).
"""
import argparse
import collections
import concurrent.futures as cf
import hashlib
import json
import os
import random
import shutil
import subprocess
import sys
import time
import warnings

import h5py
import numpy as np

warnings.filterwarnings("ignore", category=RuntimeWarning)  # NaN -> int casts of the dtype mutation

# ---------------------------------------------------------------------------------------
# Seed files: small real runs of the pipeline (N = 4 disks; a few seconds in all).

SEEDS = {
    # name: (command producing it, list of inputs it needs)
    "catalog": ["enumerate", "--n", "4", "--trials", "60", "--seed", "3", "--threads", "1", "-o", "{out}"],
    "explored": ["explore", "--catalog", "{catalog}", "--kicks", "3", "--max-rounds", "1", "--threads", "1",
                 "-o", "{out}"],
    "map": ["transitions", "--catalog", "{catalog}", "--threads", "1", "-o", "{out}"],
    "trajectory": ["shear", "--in", "{catalog}", "--all", "--gamma-max", "0.03", "--threads", "1", "-o", "{out}"],
    "families": ["families", "--n", "4", "--gamma-range", "0:0.03", "--dgamma", "0.01", "--trials", "40",
                 "--threads", "1", "-o", "{out}"],
}

# The readers of each schema: argv templates ({in} the mutant, {out} the output, {seeds}
# the directory of the good seed files), the expected stage of an HDF5 output (None: text).
CONSUMERS = {
    "catalog": [
        ("merge", ["merge", "{in}", "-o", "{out}.h5"], "merge"),
        ("explore", ["explore", "--catalog", "{in}", "--kicks", "1", "--max-rounds", "1", "--threads", "1",
                     "-o", "{out}.h5"], "explore"),
        ("transitions", ["transitions", "--catalog", "{in}", "--threads", "1", "--max-new", "2", "-o", "{out}.h5"],
         "transitions"),
        ("shear", ["shear", "--in", "{in}", "--index", "0", "--gamma-max", "0.01", "--threads", "1", "-o",
                   "{out}.h5"], "shear"),
        ("export", ["export", "--catalog", "{in}", "--index", "0", "--format", "extxyz", "-o", "{out}.xyz"], None),
    ],
    "explored": [
        ("explore", ["explore", "--catalog", "{in}", "--kicks", "1", "--max-rounds", "1", "--threads", "1",
                     "-o", "{out}.h5"], "explore"),
        ("shear", ["shear", "--in", "{in}", "--index", "0", "--gamma-max", "0.01", "--threads", "1", "-o",
                   "{out}.h5"], "shear"),
    ],
    "map": [
        ("orbits", ["orbits", "--map", "{in}", "-o", "{out}.h5"], "orbits"),
        ("master chain", ["master", "chain", "{in}", "-o", "{out}.h5"], None),
    ],
    "trajectory": [
        ("family-graph --shear", ["family-graph", "--families", "{seeds}/families.h5", "--shear", "{in}", "-o",
                                  "{out}.h5"], "family-graph"),
        # --resume continues the mutant in place (the seed run's parameters).
        ("shear --resume", ["shear", "--in", "{seeds}/catalog.h5", "--all", "--gamma-max", "0.03", "--threads",
                            "1", "--resume", "-o", "{in}"], "shear"),
    ],
    "families": [
        ("family-graph --families", ["family-graph", "--families", "{in}", "--shear", "{seeds}/trajectory.h5",
                                     "-o", "{out}.h5"], "family-graph"),
    ],
}

SANITIZER_MARKS = ("AddressSanitizer", "UndefinedBehaviorSanitizer", "runtime error:", "LeakSanitizer")


def run(msfam, argv, timeout, cwd=None):
    try:
        p = subprocess.run([msfam] + argv, capture_output=True, text=True, errors="replace", timeout=timeout,
                           cwd=cwd, env=dict(os.environ, OMP_NUM_THREADS="1"))
        return p.returncode, p.stdout, p.stderr
    except subprocess.TimeoutExpired:
        return "timeout", "", ""


def make_seeds(msfam, seeds_dir, timeout):
    os.makedirs(seeds_dir, exist_ok=True)
    for name, argv in SEEDS.items():
        out = os.path.join(seeds_dir, name + ".h5")
        if os.path.exists(out):
            continue
        argv = [a.format(out=out, catalog=os.path.join(seeds_dir, "catalog.h5")) for a in argv]
        rc, _, err = run(msfam, argv, timeout)
        if rc != 0:
            sys.exit(f"fuzz: cannot make the seed file {name}: exit {rc}: {err.strip()}")


# ---------------------------------------------------------------------------------------
# Mutations

def datasets(f):
    out = []
    f.visititems(lambda name, obj: out.append(name) if isinstance(obj, h5py.Dataset) else None)
    return sorted(out)


def rewrite(f, name, data):
    attrs = dict(f[name].attrs)
    del f[name]
    d = f.create_dataset(name, data=data)
    for k, v in attrs.items():
        d.attrs[k] = v


def mutate_h5(path, rng):
    """One structured mutation in place; returns its description."""
    with h5py.File(path, "r+") as f:
        names = [n for n in datasets(f) if f[n].dtype.kind in "fiub"]
        kind = rng.choice(["truncate", "extend", "empty", "reshape", "dtype", "delete", "index", "index",
                           "float", "float", "scale", "swap", "attribute", "attribute"])
        if kind == "attribute" or not names:
            keys = sorted(f["/"].attrs.keys())
            key = rng.choice(keys)
            how = rng.choice(["delete", "nan", "-1", "0", "9999", "huge", "string", "float"])
            if how == "delete":
                del f["/"].attrs[key]
            else:
                value = {"nan": np.nan, "-1": np.int64(-1), "0": np.int64(0), "9999": np.int64(9999),
                         "huge": np.int64(2 ** 62), "string": "x", "float": 2.5}[how]
                f["/"].attrs[key] = value
            return f"attribute {key} -> {how}"
        name = rng.choice(names)
        data = f[name][()]
        shape = data.shape
        flat = np.array(data).reshape(-1)
        if kind == "truncate" and flat.size:
            rewrite(f, name, data[: rng.randrange(0, shape[0])] if shape else data)
        elif kind == "extend":
            rewrite(f, name, np.concatenate([data, data[-1:]]) if shape and shape[0] else data)
        elif kind == "empty":
            rewrite(f, name, np.zeros((0,) + shape[1:], dtype=data.dtype))
        elif kind == "reshape":
            rewrite(f, name, flat if len(shape) > 1 else flat.reshape(-1, 1))
        elif kind == "dtype":
            rewrite(f, name, flat.reshape(shape).astype(np.int64 if data.dtype.kind == "f" else np.float64))
        elif kind == "delete":
            del f[name]
        elif kind == "index" and flat.size and data.dtype.kind in "iu":
            n = int(f["/"].attrs.get("n", 4))
            v = rng.choice([9999, -5, -1, 2 ** 62, n, shape[0] if shape else 1])
            i = rng.randrange(flat.size)
            flat = flat.astype(np.int64)
            flat[i] = v
            rewrite(f, name, flat.reshape(shape).astype(data.dtype) if data.dtype.kind == "i" or v >= 0 else flat.reshape(shape))
            return f"index {name}[{i}] = {v}"
        elif kind in ("float", "index") and flat.size and data.dtype.kind == "f":
            v = rng.choice([np.nan, np.inf, -np.inf, 1e300, -1e300, 0.0, -3.0, 1e-300])
            i = rng.randrange(flat.size)
            flat = flat.copy()
            flat[i] = v
            rewrite(f, name, flat.reshape(shape))
            return f"float {name}[{i}] = {v}"
        elif kind == "scale" and flat.size:
            factor = rng.choice([1.01, -1.0, 0.5])
            rewrite(f, name, (flat * factor).astype(data.dtype).reshape(shape))
            return f"scale {name} x {factor}"
        elif kind == "swap" and flat.size > 1:
            i, j = rng.randrange(flat.size), rng.randrange(flat.size)
            flat = flat.copy()
            flat[i], flat[j] = flat[j], flat[i]
            rewrite(f, name, flat.reshape(shape))
            return f"swap {name}[{i}] <-> [{j}]"
        else:
            return "none"
        return f"{kind} {name}"


def mutate_bytes(path, rng):
    size = os.path.getsize(path)
    if rng.random() < 0.3:
        cut = rng.randrange(size)
        with open(path, "r+b") as fh:
            fh.truncate(cut)
        return f"cut at byte {cut}"
    k = rng.randint(1, 16)
    with open(path, "r+b") as fh:
        where = []
        for _ in range(k):
            pos = rng.randrange(size)
            fh.seek(pos)
            b = fh.read(1)
            fh.seek(pos)
            fh.write(bytes([b[0] ^ (1 << rng.randrange(8))]))
            where.append(pos)
    return f"flip {k} bytes at {where[:4]}"


def sha(path):
    with open(path, "rb") as fh:
        return hashlib.sha256(fh.read()).hexdigest()


def is_hdf5(path):
    with open(path, "rb") as fh:
        return fh.read(8) == b"\x89HDF\r\n\x1a\n"


def check(case, rc, out, err, outfile, stage, workdir, mutant, before):
    """'' if the run met the contract, else what is wrong."""
    if rc == "timeout":
        return "timeout"
    if any(m in err for m in SANITIZER_MARKS):
        return "sanitizer report: " + next(l for l in err.splitlines() if any(m in l for m in SANITIZER_MARKS))
    if not isinstance(rc, int) or rc < 0:
        return f"killed by signal {-rc}"
    leftovers = [f for f in os.listdir(workdir) if ".tmp." in f]
    if leftovers:
        return f"temporary file left: {leftovers}"
    if case != "shear --resume" and os.path.exists(mutant) and sha(mutant) != before:
        return "input file changed"
    lines = [l for l in err.splitlines() if l.strip() and not l.startswith("msfam: warning:")]
    if rc == 0:
        if outfile and not os.path.exists(outfile):
            return "exit 0 without the output file"
        if outfile and stage and not is_hdf5(outfile):
            return "exit 0 with an output that is not HDF5"
        if outfile and stage:
            with h5py.File(outfile, "r") as f:
                got = f["/"].attrs.get("stage")
                got = got.decode() if isinstance(got, bytes) else got
                if got != stage:
                    return f"exit 0 with an output of stage {got!r}, expected {stage!r}"
        return ""
    if rc not in (1, 2):
        return f"exit code {rc}"
    if len(lines) != 1 or not lines[0].startswith("msfam: error: "):
        return f"exit {rc} without a one-line error: {lines[:3]}"
    return ""


def one_case(args, seeds_dir, k, schema, consumer):
    rng = random.Random(f"{args.seed}:{k}")
    workdir = os.path.join(args.work, f"case{k}")
    shutil.rmtree(workdir, ignore_errors=True)
    os.makedirs(workdir)
    mutant = os.path.join(workdir, "mutant.h5")
    shutil.copy(os.path.join(seeds_dir, schema + ".h5"), mutant)
    try:
        what = mutate_bytes(mutant, rng) if rng.random() < 0.15 else mutate_h5(mutant, rng)
    except Exception as e:  # h5py refused the mutation itself: count it, run the original
        what = f"mutation failed ({type(e).__name__})"
    name, argv, stage = consumer
    out = os.path.join(workdir, "out")
    argv = [a.format(**{"in": mutant, "out": out, "seeds": seeds_dir}) for a in argv]
    before = sha(mutant)
    t0 = time.monotonic()
    rc, so, se = run(args.msfam, argv, args.timeout, cwd=workdir)
    seconds = time.monotonic() - t0
    outfile = None
    for a in argv:
        if a.startswith(out):
            outfile = a
    if name == "shear --resume":
        outfile = mutant
    problem = check(name, rc, so, se, outfile, stage, workdir, mutant, before)
    outcome = "ok" if rc == 0 else (f"exit {rc}" if isinstance(rc, int) else str(rc))
    if args.keep is None:
        shutil.rmtree(workdir, ignore_errors=True)
    return {"case": k, "schema": schema, "reader": name, "mutation": what, "outcome": outcome,
            "problem": problem, "seconds": round(seconds, 3), "stderr": se.strip().splitlines()[-1:] if se else []}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--msfam", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("--mutations", type=int, default=2000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--timeout", type=float, default=60)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--report")
    ap.add_argument("--keep", type=int, help="re-run only case K and keep its mutant (a reproducer)")
    args = ap.parse_args()
    args.msfam = os.path.abspath(args.msfam)
    args.work = os.path.abspath(args.work)
    os.makedirs(args.work, exist_ok=True)
    seeds_dir = os.path.join(args.work, "seeds")
    make_seeds(args.msfam, seeds_dir, 600)
    # Readers in turn; `transitions` (0.6 s a run, ~6x the others: it shears every state to
    # gamma = 1) only every third turn, so the default run stays near two minutes.
    cycle = []
    for turn in range(3):
        cycle += [(s, c) for s, cs in CONSUMERS.items() for c in cs if c[0] != "transitions" or turn == 0]
    plan = [(k,) + cycle[k % len(cycle)] for k in ([args.keep] if args.keep is not None else range(args.mutations))]
    results = []
    with cf.ThreadPoolExecutor(max_workers=args.jobs) as ex:
        for r in ex.map(lambda p: one_case(args, seeds_dir, *p), plan):
            results.append(r)
    table = collections.defaultdict(collections.Counter)
    failures = [r for r in results if r["problem"]]
    for r in results:
        table[f"{r['schema']}: {r['reader']}"][r["outcome"]] += 1
    print(f"fuzz: {len(results)} mutations, {len(failures)} contract violations")
    for reader, c in sorted(table.items()):
        print(f"  {reader:40s} {sum(c.values()):6d}  " + "  ".join(f"{k}: {v}" for k, v in sorted(c.items())))
    for r in failures[:50]:
        print(f"FAIL case {r['case']} {r['schema']} / {r['reader']}: {r['mutation']}: {r['problem']} {r['stderr']}")
    if args.report:
        with open(args.report, "w") as fh:
            json.dump({"mutations": len(results), "violations": len(failures),
                       "per_reader": {k: dict(v) for k, v in table.items()}, "failures": failures,
                       "results": results}, fh, indent=1)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
