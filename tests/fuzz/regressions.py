#!/usr/bin/env python3
"""The cases of issue 23 as regression tests: each runs msfam and checks the exit code
and the one-line error (a regular expression), that no temporary file is left, and that
inputs are unchanged. Red on 5bffec1 (crashes, hangs, silent acceptance, destroyed input).

usage: regressions.py --msfam BIN --work DIR [--seeds DIR] [--only SUBSTRING] [--timeout T]
--seeds: a directory holding catalog.h5, map.h5, trajectory.h5 and families.h5 as made by
fuzz_cli.py (made here if absent). Prints one line per case; exit 1 if any case fails.
"""
import argparse
import hashlib
import os
import re
import resource
import shutil
import signal
import stat
import subprocess
import sys
import time

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fuzz_cli  # noqa: E402  (the seed files)

ONE_LINE = re.compile(r"^msfam: error: [^\n]+\n?$")


def sha(path):
    with open(path, "rb") as fh:
        return hashlib.sha256(fh.read()).hexdigest()


class Runner:
    def __init__(self, args):
        self.msfam, self.work, self.timeout = os.path.abspath(args.msfam), args.work, args.timeout
        self.only = args.only
        self.failures, self.passed = [], 0

    def path(self, name):
        return os.path.join(self.work, name)

    def run(self, argv, **kw):
        try:
            p = subprocess.run([self.msfam] + argv, stdout=kw.get("stdout") or subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True, errors="replace",
                               timeout=kw.get("timeout", self.timeout), cwd=self.work,
                               preexec_fn=kw.get("preexec"))
        except subprocess.TimeoutExpired:
            return "timeout", "", ""
        return p.returncode, p.stdout or "", p.stderr

    def case(self, name, argv, code, message, inputs=(), output=None, preexec=None, stdout=None,
             keep=None):
        """Run argv; expect exit `code` and, for 1/2, one error line matching `message`."""
        if self.only and self.only not in name:
            return
        before = {p: sha(p) for p in inputs}
        kind_before = os.stat(output).st_mode if output and os.path.exists(output) else None
        rc, out, err = self.run(argv, preexec=preexec, stdout=stdout)
        problems = []
        if rc != code:
            problems.append(f"exit {rc}, expected {code}")
        err_lines = [l for l in err.splitlines() if not l.startswith("msfam: warning:")]
        if code in (1, 2):
            if len(err_lines) != 1 or not ONE_LINE.match(err_lines[0] + "\n"):
                problems.append(f"not a one-line error: {err_lines[:3]}")
            elif not re.search(message, err_lines[0]):
                problems.append(f"message {err_lines[0]!r} does not match {message!r}")
        for p, h in before.items():
            if not os.path.exists(p) or sha(p) != h:
                problems.append(f"input {os.path.basename(p)} changed")
        if kind_before is not None and output and (not os.path.exists(output) or
                                                   stat.S_IFMT(os.stat(output).st_mode) != stat.S_IFMT(kind_before)):
            problems.append(f"{output} was replaced")
        left = [f for f in os.listdir(self.work) if ".tmp." in f]
        if left:
            problems.append(f"temporary files left: {left}")
            for f in left:
                os.remove(self.path(f))
        if problems:
            self.failures.append(name)
            print(f"FAIL {name}: {'; '.join(problems)}")
        else:
            self.passed += 1
            print(f"ok   {name}: exit {rc} {err_lines[0] if err_lines else ''}")


def corrupt(src, dst, edit):
    """Copy src to dst and apply edit(h5py.File) to it."""
    shutil.copy(src, dst)
    with h5py.File(dst, "r+") as f:
        edit(f)
    return dst


def setitem(name, index, value):
    def edit(f):
        d = f[name][()]
        d = np.array(d)
        d.reshape(-1)[index] = value
        del f[name]
        f[name] = d
    return edit


def shorten(name):
    def edit(f):
        d = f[name][()]
        del f[name]
        f[name] = d[:-1]
    return edit


def limit_file_size(limit):
    """preexec_fn: files larger than `limit` bytes cannot be written (EFBIG, as a full disk:
    SIGXFSZ ignored, so the write fails instead of killing the process)."""
    def pre():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
    return pre


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--msfam", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("--seeds")
    ap.add_argument("--only")
    ap.add_argument("--timeout", type=float, default=60)
    args = ap.parse_args()
    args.msfam = os.path.abspath(args.msfam)
    args.work = os.path.abspath(args.work)
    shutil.rmtree(args.work, ignore_errors=True)
    os.makedirs(args.work)
    seeds = args.seeds or os.path.join(args.work, "seeds")
    fuzz_cli.make_seeds(args.msfam, seeds, 600)
    r = Runner(args)
    cat, mp, traj, fam = (os.path.join(seeds, f) for f in ("catalog.h5", "map.h5", "trajectory.h5", "families.h5"))
    out = r.path("out.h5")
    T = "must be in \\[0, \\d+\\]"

    # --- Crashes: --threads 100000 in every subcommand that has it ---------------------
    for name, argv in [
        ("enumerate", ["enumerate", "--n", "4", "--trials", "5", "-o", out]),
        ("explore", ["explore", "--catalog", cat, "-o", out]),
        ("transitions", ["transitions", "--catalog", cat, "-o", out]),
        ("shear", ["shear", "--in", cat, "--index", "0", "-o", out]),
        ("families", ["families", "--n", "4", "-o", out]),
        ("catalog", ["catalog", "--n", "4", "-o", out]),
        ("orbits", ["orbits", "--map", mp]),
        ("family-graph", ["family-graph", "--families", fam, "--shear", traj]),
        ("master tap", ["master", "tap", "-o", out]),
        ("master sweep", ["master", "sweep", "--grid", "steps=10", "-o", out]),
        ("master chain", ["master", "chain", mp, "-o", out]),
        ("bench saturation", ["bench", "saturation", "--n", "4"]),
        ("bench accuracy", ["bench", "accuracy", "-o", out]),
    ]:
        r.case(f"threads 100000: {name}", argv + ["--threads", "100000"], 2, "--threads " + T, inputs=[cat, mp])

    # --- Crashes: a write that fails (full disk, simulated by RLIMIT_FSIZE) -------------
    big = r.path("big.h5")
    for name, argv in [
        ("enumerate", ["enumerate", "--n", "4", "--trials", "20", "-o", big]),
        ("merge", ["merge", cat, "-o", big]),
        ("transitions", ["transitions", "--catalog", cat, "-o", big]),
        ("shear", ["shear", "--in", cat, "--index", "0", "--gamma-max", "0.01", "-o", big]),
        ("orbits", ["orbits", "--map", mp, "-o", big]),
        ("family-graph", ["family-graph", "--families", fam, "--shear", traj, "-o", big]),
        ("master chain", ["master", "chain", mp, "-o", big]),
        ("master tap", ["master", "tap", "-o", big]),
    ]:
        r.case(f"disk full: {name}", argv, 1, "cannot (write|create|finish|sync)", inputs=[cat, mp],
               preexec=limit_file_size(2048))
        if os.path.exists(big):
            r.failures.append(f"disk full: {name}: output exists")
            os.remove(big)

    # --- Crashes / out-of-bounds reads: out-of-range indices in a catalog ---------------
    for ds, idx, val in [("/contacts/packing", 0, 9999), ("/contacts/i", 0, 9999), ("/contacts/j", 0, -1),
                         ("/trials/state", 0, 9999), ("/classes/representative", 0, 9999),
                         ("/packings/eigen_class", 0, 9999), ("/packings/polarization", 0, 1 << 40)]:
        bad = corrupt(cat, r.path("bad.h5"), setitem(ds, idx, val))
        for cmd in (["merge", bad, "-o", out], ["explore", "--catalog", bad, "-o", out],
                    ["transitions", "--catalog", bad, "-o", out], ["shear", "--in", bad, "--index", "0", "-o", out]):
            r.case(f"catalog {ds}[{idx}] = {val}: {cmd[0]}", cmd, 2, re.escape(ds) + ": entry 0 = .* out of range",
                   inputs=[bad])
    bad = corrupt(cat, r.path("bad.h5"), shorten("/packings/count"))
    r.case("catalog /packings/count one short: merge", ["merge", bad, "-o", out], 2, "/packings/count: shape")

    # --- Corrupt catalogs that were accepted -------------------------------------------
    with h5py.File(cat, "r") as f:
        K, n = f["/packings/phi_j"].shape[0], int(f["/"].attrs["n"])
    every_rattler = lambda f: (f["/packings/rattler"].__setitem__(slice(None), 1))  # noqa: E731
    for label, edit, where in [
        ("NaN position", setitem("/packings/positions", 0, np.nan), "/packings/positions"),
        ("1e300 position", setitem("/packings/positions", 1, 1e300), "/packings/positions"),
        ("NaN phi_J", setitem("/packings/phi_j", 0, np.nan), "/packings/phi_j"),
        ("box length 0", setitem("/packings/box_length", 0, 0.0), "/packings/box_length"),
        ("box length -3", setitem("/packings/box_length", 0, -3.0), "/packings/box_length"),
        ("negative diameter", setitem("/packings/diameters", 0, -1.0), "/packings/diameters"),
        ("NaN diameter", setitem("/packings/diameters", 0, np.nan), "/packings/diameters"),
        ("every disk a rattler", every_rattler, "/packings/backbone_size"),
        ("phi_J stored as integers", lambda f: (f.__delitem__("/packings/phi_j"),
                                                f.create_dataset("/packings/phi_j", data=np.zeros(K, dtype=np.int64))),
         "/packings/phi_j: stored as integers"),
    ]:
        bad = corrupt(cat, r.path("bad.h5"), edit)
        r.case(f"catalog {label}: transitions", ["transitions", "--catalog", bad, "-o", out], 2, re.escape(where),
               inputs=[bad])
        r.case(f"catalog {label}: merge", ["merge", bad, "-o", out], 2, re.escape(where), inputs=[bad])

    # --- family-graph: bad family map and trajectories ---------------------------------
    for label, src, edit, where in [
        ("sample_offset[1] = -5", fam, setitem("/families/sample_offset", 1, -5), "/families/sample_offset"),
        ("gamma_begin one short", fam, shorten("/families/gamma_begin"), "/families/(key_hash|gamma_end|mean_phi_j): shape"),
        ("NaN family phi_J", fam, setitem("/families/samples/phi_j", 0, np.nan), "/families/samples/phi_j"),
        ("event trajectory 9999", traj, setitem("/events/trajectory", 0, 9999), "/events/trajectory"),
        ("event type 7", traj, setitem("/events/type", 0, 7), "/events/type"),
        ("NaN event strain", traj, setitem("/events/gamma_lo", 0, np.nan), "/events/gamma_lo"),
    ]:
        with h5py.File(src, "r") as f:
            ds = {"gamma_begin one short": "/families/gamma_begin"}.get(label, where.split(":")[0])
            if ds not in f or f[ds].size == 0:
                print(f"skip family-graph {label}: {ds} is empty in the seed file")
                continue
        bad = corrupt(src, r.path("bad.h5"), edit)
        argv = ["family-graph", "--families", bad if src == fam else fam, "--shear", bad if src == traj else traj]
        r.case(f"family-graph {label}", argv, 2, where if "(" in where else re.escape(where), inputs=[bad])

    # --- shear --resume of a corrupt trajectory (fuzz case: /state/gamma = 1e300 hung) ---
    for label, edit, where in [("state gamma 1e300", setitem("/state/gamma", 0, 1e300), "/state/gamma"),
                               ("state position NaN", setitem("/state/positions", 0, np.nan), "/state/positions")]:
        bad = corrupt(traj, r.path("resume.h5"), edit)
        r.case(f"shear --resume {label}", ["shear", "--in", cat, "--all", "--gamma-max", "0.03", "--threads", "1",
                                           "--resume", "-o", bad], 2, re.escape(where))

    # --- maps: orbits and master chain -------------------------------------------------
    bad = corrupt(mp, r.path("bad.h5"), setitem("/map/phi_j", 0, np.nan))
    r.case("map NaN phi_J: orbits", ["orbits", "--map", bad], 2, "/map/phi_j", inputs=[bad])
    bad = corrupt(mp, r.path("bad.h5"), lambda f: f["/"].attrs.__setitem__("states", np.int64(100)))
    r.case("map states = 100: master chain", ["master", "chain", bad, "-o", out], 2, "states = 100", inputs=[bad])
    r.case("map states = 100: orbits", ["orbits", "--map", bad], 2, "states = 100", inputs=[bad])

    # --- Hangs: validated at the door ----------------------------------------------------
    r.case("enumerate --gamma 1e300", ["enumerate", "--n", "4", "--gamma", "1e300", "-o", out], 2, "--gamma must be")
    r.case("explore --amplitude inf", ["explore", "--catalog", cat, "--amplitude", "inf", "-o", out], 2, "amplitude")
    r.case("bench saturation --gamma inf", ["bench", "saturation", "--n", "4", "--gamma", "inf"], 2, "--gamma must be")
    r.case("shear --dgamma 1e-300", ["shear", "--in", cat, "--index", "0", "--dgamma", "1e-300", "-o", out], 2, "steps")
    r.case("shear --gamma-max 1e300", ["shear", "--in", cat, "--index", "0", "--gamma-max", "1e300", "-o", out], 2,
           "--gamma-max must be")

    # --- Input destroyed: -o an input, a device, a FIFO, a directory ---------------------
    for name, argv_of in [
        ("merge", lambda c: ["merge", c, "-o", c]),
        ("explore", lambda c: ["explore", "--catalog", c, "-o", c]),
        ("transitions", lambda c: ["transitions", "--catalog", c, "-o", c]),
        ("shear", lambda c: ["shear", "--in", c, "--index", "0", "-o", c]),
    ]:
        c = r.path("own.h5")
        shutil.copy(cat, c)
        r.case(f"-o = input: {name}", argv_of(c), 2, "is the input file", inputs=[c])
    for name, src, argv_of in [
        ("orbits", mp, lambda m: ["orbits", "--map", m, "-o", m]),
        ("master chain", mp, lambda m: ["master", "chain", m, "-o", m]),
        ("family-graph", traj, lambda t: ["family-graph", "--families", fam, "--shear", t, "-o", t]),
    ]:
        c = r.path("own.h5")
        shutil.copy(src, c)
        r.case(f"-o = input: {name}", argv_of(c), 2, "is the input file", inputs=[c])
    link = r.path("link.h5")
    shutil.copy(cat, r.path("own.h5"))
    os.symlink(r.path("own.h5"), link)
    r.case("-o = a symlink to the input: merge", ["merge", r.path("own.h5"), "-o", link], 2, "is the input file",
           inputs=[r.path("own.h5")])
    os.remove(link)
    fifo = r.path("fifo")
    os.mkfifo(fifo)
    for name, argv in [("merge", ["merge", cat, "-o", fifo]), ("orbits", ["orbits", "--map", mp, "-o", fifo]),
                       ("master tap", ["master", "tap", "-o", fifo])]:
        r.case(f"-o FIFO: {name}", argv, 2, "FIFO", output=fifo)
    # A device node of our own (a copy of /dev/full, char 1:7): a binary that replaces the
    # device (as 5bffec1 did with -o /dev/full) then damages only the test directory.
    device = r.path("full-device")
    try:
        os.mknod(device, 0o666 | stat.S_IFCHR, os.makedev(1, 7))
    except OSError:
        device = None
        print("skip -o DEVICE: cannot create a device node (not root)")
    if device:
        for name, argv in [("merge", ["merge", cat, "-o", device]),
                           ("master chain", ["master", "chain", mp, "-o", device])]:
            r.case(f"-o a device: {name}", argv, 2, "device", output=device)
    os.makedirs(r.path("adir"), exist_ok=True)
    r.case("-o a directory: merge", ["merge", cat, "-o", r.path("adir")], 2, "directory")

    # --- Silently accepted nonsense ------------------------------------------------------
    for s in ["-1", str(2 ** 64), str(2 ** 70), "1.5"]:
        r.case(f"--seed {s}", ["enumerate", "--n", "4", "--trials", "5", "--seed", s, "-o", out], 2, "--seed")
    r.case("--trials 10 --trial-range 0:20", ["enumerate", "--n", "4", "--trials", "10", "--trial-range", "0:20",
                                              "-o", out], 2, "goes past --trials")
    for v in ["nan", "inf"]:
        r.case(f"families --check {v}", ["families", "--n", "4", "--check", v, "-o", out], 2, "--check must be")
    r.case("families --check-trials -1", ["families", "--n", "4", "--check-trials", "-1", "-o", out], 2,
           "--check-trials")
    for v in ["", "6,,10", "6x"]:
        r.case(f"bench protocols --n '{v}'", ["bench", "protocols", "--n", v], 2, "--n|empty item")
    r.case("bench protocols --gamma nan", ["bench", "protocols", "--gamma", "nan"], 2, "--gamma must be")
    r.case("enumerate --n 2000000000", ["enumerate", "--n", "2000000000", "-o", out], 2, "--n must be")
    s1, s2 = r.path("s1.h5"), r.path("s2.h5")
    for a, b, p in [(0, 10, s1), (15, 20, s2)]:
        r.run(["enumerate", "--n", "4", "--trials", "20", "--trial-range", f"{a}:{b}", "--threads", "1", "-o", p])
    r.case("merge slices 0:10 and 15:20", ["merge", s1, s2, "-o", out], 2, "gap")

    # --- Exit codes and messages ----------------------------------------------------------
    r.case("msfam bogus", ["bogus"], 2, "unknown subcommand 'bogus'")
    r.case("orbits on a missing file", ["orbits", "--map", r.path("missing.h5")], 2, "does not exist")
    r.case("orbits on a catalog", ["orbits", "--map", cat], 2, "/map/dest")
    r.case("master tap unwritable output", ["master", "tap", "-o", "/nonexistent/dir/x.h5"], 2, "does not exist")
    with open("/dev/full", "w") as full:
        r.case("--json to /dev/full: orbits", ["orbits", "--map", mp, "--json"], 1, "stdout", stdout=full)
    weird = os.path.join(r.work.encode(), b"caf\xe9.h5")
    shutil.copy(cat, weird)
    r.case("non-UTF-8 input name: merge --json", ["merge", weird.decode("utf-8", "surrogateescape"), "-o", out,
                                                  "--json"], 0, "")

    # --- SIGTERM / SIGINT mid-write: no temporary file, output absent or intact ---------
    for sig in (signal.SIGTERM, signal.SIGINT):
        if r.only and r.only not in "signal":
            break
        dst = r.path("killed.h5")
        p = subprocess.Popen([args.msfam, "shear", "--in", cat, "--all", "--gamma-max", "2", "--checkpoint", "1",
                              "--threads", "1", "-o", dst], cwd=r.work, stderr=subprocess.DEVNULL,
                             stdout=subprocess.DEVNULL)
        time.sleep(1.5)
        p.send_signal(sig)
        p.wait(timeout=30)
        left = [f for f in os.listdir(r.work) if ".tmp." in f]
        ok = p.returncode == -sig and not left and (not os.path.exists(dst) or fuzz_cli.is_hdf5(dst))
        name = f"{signal.Signals(sig).name} during shear --checkpoint 1"
        if ok:
            r.passed += 1
            print(f"ok   {name}: killed by {signal.Signals(sig).name}, no temporary file")
        else:
            r.failures.append(name)
            print(f"FAIL {name}: exit {p.returncode}, left {left}")
            for f in left:
                os.remove(r.path(f))

    # --- kill -9 mid-run: the output absent or intact; --resume gives the uninterrupted file
    if not r.only or r.only in "kill -9 resume":
        shear = ["shear", "--in", cat, "--all", "--gamma-max", "1", "--checkpoint", "1", "--threads", "1"]
        whole, resumed = r.path("whole.h5"), r.path("resumed.h5")
        r.run(shear + ["-o", whole], timeout=600)
        p = subprocess.Popen([args.msfam] + shear + ["-o", resumed], cwd=r.work, stderr=subprocess.DEVNULL,
                             stdout=subprocess.DEVNULL)
        time.sleep(1.0)
        p.kill()
        p.wait()
        intact = not os.path.exists(resumed) or fuzz_cli.is_hdf5(resumed)
        for f in os.listdir(r.work):
            if ".tmp." in f:
                os.remove(r.path(f))  # kill -9 cannot clean up; the final name is what matters
        rc, _, err = r.run(shear + ["--resume", "-o", resumed], timeout=600)
        same = rc == 0 and os.path.exists(whole)
        if same:
            with h5py.File(whole, "r") as a, h5py.File(resumed, "r") as b:
                for ds in ("/steps/phi_j", "/steps/gamma", "/steps/network_key", "/events/gamma_lo", "/events/type",
                           "/state/positions"):
                    same = same and a[ds].shape == b[ds].shape and np.array_equal(a[ds][()], b[ds][()], equal_nan=True)
        name = "kill -9 during shear, then --resume"
        if intact and same:
            r.passed += 1
            print(f"ok   {name}: output intact after the kill, resumed file identical to the uninterrupted one")
        else:
            r.failures.append(name)
            print(f"FAIL {name}: intact {intact}, identical {same}, resume exit {rc} {err.strip()[:200]}")

    # --- a real full disk (a 200 KB tmpfs; root only, skipped where mount is refused) ----
    tiny = r.path("tiny")
    os.makedirs(tiny)
    mounted = os.geteuid() == 0 and subprocess.run(["mount", "-t", "tmpfs", "-o", "size=200k", "tmpfs", tiny],
                                                   capture_output=True).returncode == 0
    if not mounted:
        print("skip full tmpfs: cannot mount (not root, or no permission)")
    else:
        try:
            for name, argv in [("enumerate", ["enumerate", "--n", "4", "--trials", "200", "-o"]),
                               ("merge", ["merge", cat, "-o"]), ("orbits", ["orbits", "--map", mp, "-o"]),
                               ("master chain", ["master", "chain", mp, "-o"])]:
                with open(os.path.join(tiny, "fill"), "wb") as fh:
                    fh.write(b"\0" * 190 * 1024)
                r.case(f"full tmpfs: {name}", argv + [os.path.join(tiny, "o.h5")], 1, "No space left on device")
                for f in os.listdir(tiny):
                    if f != "fill":
                        r.failures.append(f"full tmpfs: {name}: left {f}")
                    os.remove(os.path.join(tiny, f))
        finally:
            subprocess.run(["umount", tiny])

    print(f"regressions: {r.passed} passed, {len(r.failures)} failed")
    return 1 if r.failures else 0


if __name__ == "__main__":
    sys.exit(main())
