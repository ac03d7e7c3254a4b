#!/usr/bin/python3
"""The reference jamming protocol (docs/methods.md §2) driven through LAMMPS's own minimizer.

Bench-only (bench/lammps/README.md). Needs the Debian packages `lammps`
and `python3-lammps` (and, because Debian ships only liblammps.so.0, a directory with a
liblammps.so symlink on LD_LIBRARY_PATH: run_bench.sh makes one).

One LAMMPS instance (serial, one process) runs every trial:
  1. N/2 small (σ = 1) and N/2 large (σ = 1.4) disks at uniform random positions in an
     L×L periodic cell at φ0 = 0.50 (numpy's PCG64 seeded with (seed, trial); not msfam's
     streams, so the packings differ from msfam's, the protocol does not);
  2. `minimize` with LAMMPS's minimizer (min_style, line search, stop tolerances below);
  3. V/N > 2e-16: decompress, V/N < 1e-16: compress by Δφ (cell and positions scaled,
     `change_box ... remap`), Δφ = 1e-4 halved at each change of direction;
  4. stop when 1e-16 < V/N < 2e-16 after a minimization that met the force criterion
     (max per-atom |F| <= ftol) and did not hit maxiter.
With --skip-free-steps, compression steps that create no overlap are skipped as msfam's
reference protocol skips them (docs/methods.md §10.8, sim/jamming.cpp skip_free_steps): from a state
with V = 0 the first pair touches at φ ρ², ρ = min r_ij/σ_ij, and every grid step below
that is taken without a minimization. Off by default: the numpy check costs more than
it saves, because the minimizers leave relieved contacts just touching (README).

V/N is LAMMPS's own pair energy (compute pair) per particle; every stop is checked
again with the exact harmonic energy V = Σ ½(1 − r/σ_ij)² recomputed from LAMMPS's
positions in numpy (`harmonic_e_per_particle`, over all periodic images), and only
trials whose LAMMPS energy reached the window count as packings.

Prints one JSON object per trial on stdout and a summary object last; CPU times are
thread CPU seconds (time.thread_time) of the one thread that runs LAMMPS and Python.
"""
import argparse
import json
import math
import os
import sys
import tempfile
import time

import numpy as np

SIGMA_S, SIGMA_L = 1.0, 1.4


def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--n", type=int, required=True, help="number of disks (even)")
    p.add_argument("--trials", type=int, default=1)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--first-trial", type=int, default=0)
    p.add_argument("--cpu-cap", type=float, default=120.0,
                   help="CPU seconds per trial before it is abandoned (counted as failed)")
    p.add_argument("--total-cap", type=float, default=1e9,
                   help="stop starting trials after this many CPU seconds")
    p.add_argument("--pair", choices=["soft", "table"], default="soft")
    p.add_argument("--table-points", type=int, default=20001)
    p.add_argument("--min-style", default="cg")
    p.add_argument("--line", default="forcezero", help="cg/sd line search (min_modify line)")
    p.add_argument("--norm", default="max", help="min_modify norm (two, max, inf)")
    p.add_argument("--etol", type=float, default=0.0, help="minimize etol")
    p.add_argument("--ftol", type=float, default=1e-14, help="minimize ftol (force units)")
    p.add_argument("--maxiter", type=int, default=20000)
    p.add_argument("--dt", type=float, default=0.0, help="timestep for fire/quickmin (0: LAMMPS default)")
    p.add_argument("--dmax", type=float, default=0.0, help="min_modify dmax (0: LAMMPS default)")
    p.add_argument("--tmax", type=float, default=0.0, help="fire: min_modify tmax (0: default 10)")
    p.add_argument("--min-modify", default="", help="extra min_modify keywords, e.g. 'initialdelay no'")
    p.add_argument("--energy-offset", type=float, default=0.0,
                   help="constant energy added through fix external (works around the "
                        "forcezero line search's endless loop at E = 0, see README)")
    p.add_argument("--zero-halt", action="store_true",
                   help="fix halt ends a minimization once V/N < 1e-16 (msfam's ZeroEnergy stop)")
    p.add_argument("--skip-free-steps", action="store_true",
                   help="skip compression steps that create no overlap (numpy closest approach)")
    p.add_argument("--max-minimizations", type=int, default=200000)
    p.add_argument("--lammps-log", default="none", help="LAMMPS log file (debugging)")
    p.add_argument("--verbose", action="store_true", help="one line per minimization on stderr")
    a = p.parse_args(argv)
    if a.n < 2 or a.n % 2:
        p.error("--n must be even and >= 2")
    return a


def diameters(n):
    return np.array([SIGMA_S] * (n // 2) + [SIGMA_L] * (n // 2))


def side_for_phi(sig, phi):
    """L with φ = Σ π σ_i² / (4 L²)."""
    return math.sqrt(float(np.sum(np.pi * sig * sig / 4.0)) / phi)


def pair_images(x, sig, L):
    """r_ij and σ_ij for all pairs i<j (and self pairs) over the images k ∈ {-1,0,1}²
    of the minimum-image separation; cells here are wider than the largest σ."""
    n = len(sig)
    iu, ju = np.triu_indices(n, 0)
    d = x[iu] - x[ju]
    d -= L * np.round(d / L)
    s = 0.5 * (sig[iu] + sig[ju])
    rs, ss, selfs = [], [], []
    same = iu == ju
    for kx in (-1, 0, 1):
        for ky in (-1, 0, 1):
            dd = d + np.array([kx * L, ky * L])
            keep = ~(same & (kx == 0) & (ky == 0))  # not a disk with itself
            rs.append(np.hypot(dd[:, 0], dd[:, 1])[keep])
            ss.append(s[keep])
            selfs.append(same[keep])
    return np.concatenate(rs), np.concatenate(ss), np.concatenate(selfs)


def closest_approach(x, sig, L):
    r, s, _ = pair_images(x, sig, L)
    return float(np.min(r / s))


def harmonic_energy(x, sig, L):
    """V = Σ_{i<j, images} ½(1 − r/σ_ij)² (docs/methods.md §1, α = 2, ε = 1); a disk and its own
    image count ½ each way, i.e. ½ of the ordered self-image sum."""
    r, s, self_pair = pair_images(x, sig, L)
    d = np.where(r < s, 1.0 - r / s, 0.0)
    w = np.where(self_pair, 0.5, 1.0)
    # i<j pairs over all 9 images are each counted once (the image set of j relative to
    # i covers every periodic copy within reach exactly once).
    return float(np.sum(w * 0.5 * d * d))


def mechanically_stable(x, sig, L, rel_tol=1e-6):
    """MS test of a packing under the harmonic law (docs/methods.md §1-2): drop rattlers (fewer
    than 3 contacts, repeatedly), then the backbone Hessian must have exactly the two
    zero modes of translation and every other eigenvalue > rel_tol × the largest.
    Pair block K = V'' n nᵀ + (V'/r)(I − n nᵀ), V' = −(1 − r/σ)/σ, V'' = 1/σ²."""
    n = len(sig)
    iu, ju = np.triu_indices(n, 1)
    d0 = x[iu] - x[ju]
    d0 -= L * np.round(d0 / L)
    s0 = 0.5 * (sig[iu] + sig[ju])
    contacts = []  # (i, j, separation vector, sigma)
    for kx in (-1, 0, 1):
        for ky in (-1, 0, 1):
            dd = d0 + np.array([kx * L, ky * L])
            r = np.hypot(dd[:, 0], dd[:, 1])
            for m in np.nonzero(r < s0)[0]:
                contacts.append((int(iu[m]), int(ju[m]), dd[m], float(s0[m])))
    alive = np.ones(n, dtype=bool)
    while True:
        z = np.zeros(n, dtype=int)
        for i, j, _, _ in contacts:
            if alive[i] and alive[j]:
                z[i] += 1
                z[j] += 1
        drop = alive & (z < 3)
        if not drop.any():
            break
        alive &= ~drop
    back = np.nonzero(alive)[0]
    if len(back) < 2:
        return False, 0, 0
    pos = {int(p): k for k, p in enumerate(back)}
    H = np.zeros((2 * len(back), 2 * len(back)))
    nc = 0
    for i, j, dd, s in contacts:
        if not (alive[i] and alive[j]):
            continue
        nc += 1
        r = math.hypot(dd[0], dd[1])
        u = dd / r
        v1, v2 = -(1.0 - r / s) / s, 1.0 / (s * s)
        K = v2 * np.outer(u, u) + (v1 / r) * (np.eye(2) - np.outer(u, u))
        a, b = 2 * pos[i], 2 * pos[j]
        H[a:a + 2, a:a + 2] += K
        H[b:b + 2, b:b + 2] += K
        H[a:a + 2, b:b + 2] -= K
        H[b:b + 2, a:a + 2] -= K
    ev = np.linalg.eigvalsh(H)
    ok = bool(np.sum(ev > rel_tol * ev[-1]) == 2 * len(back) - 2)
    return ok, len(back), nc


def write_table(path, npoints, rlo, rhi_rel):
    """Harmonic V = ½(1 − r/σ)² and F = −dV/dr = (1 − r/σ)/σ tabulated at exactly the
    points LAMMPS's spline table uses (N, RSQ, uniform in r²), so the values are taken
    as given (no re-spline of the file). The outer cutoff is σ(1 + rhi_rel), slightly
    beyond contact, with V = F = 0 there (see README)."""
    with open(path, "w") as fh:
        for key, sig in (("SS", SIGMA_S), ("SL", 0.5 * (SIGMA_S + SIGMA_L)), ("LL", SIGMA_L)):
            lo, hi = rlo * sig, sig * (1.0 + rhi_rel)
            fh.write(f"{key}\nN {npoints} RSQ {lo!r} {hi!r}\n\n")
            lo2, hi2 = lo * lo, hi * hi
            delta = (hi2 - lo2) / (npoints - 1)
            for i in range(npoints):
                r = math.sqrt(lo2 + i * delta)
                dd = max(0.0, 1.0 - r / sig)
                fh.write(f"{i + 1} {r!r} {0.5 * dd * dd!r} {dd / sig!r}\n")
            fh.write("\n")


class Driver:
    def __init__(self, a):
        from lammps import lammps
        self.a = a
        self.lmp = lammps(cmdargs=["-log", a.lammps_log, "-screen", "none", "-nocite"])
        self.sig = diameters(a.n)
        self.disk_area = float(np.sum(np.pi * self.sig * self.sig / 4.0))
        self.tabdir = tempfile.mkdtemp(prefix="lammps_jam_")
        self.table = os.path.join(self.tabdir, "harmonic.table")
        if a.pair == "table":
            write_table(self.table, a.table_points, 1e-3, 1e-12)

    def cmd(self, s):
        self.lmp.command(s)

    def setup(self, x, L):
        a, n = self.a, self.a.n
        for s in ["clear", "units lj", "dimension 2", "atom_style atomic", "boundary p p p",
                  "atom_modify map array",
                  f"region box block 0 {L!r} 0 {L!r} -0.5 0.5", "create_box 2 box"]:
            self.cmd(s)
        for i in range(n):
            t = 1 if i < n // 2 else 2
            self.cmd(f"create_atoms {t} single {x[i, 0]!r} {x[i, 1]!r} 0.0 units box")
        self.cmd("mass * 1.0")
        if a.pair == "soft":
            # V = A[1 + cos(π r/σ)], A = 1/π²: (1/2) d² [1 − (π d)²/12 + …], d = 1 − r/σ
            A = 1.0 / math.pi ** 2
            self.cmd("pair_style soft 1.4")
            self.cmd(f"pair_coeff 1 1 {A!r} 1.0")
            self.cmd(f"pair_coeff 1 2 {A!r} 1.2")
            self.cmd(f"pair_coeff 2 2 {A!r} 1.4")
        else:
            self.cmd(f"pair_style table spline {a.table_points}")
            for ij, key, sig in (("1 1", "SS", 1.0), ("1 2", "SL", 1.2), ("2 2", "LL", 1.4)):
                self.cmd(f"pair_coeff {ij} {self.table} {key} {sig * (1 + 1e-12)!r}")
        self.cmd("neighbor 0.3 bin")
        self.cmd("neigh_modify every 1 delay 0 check yes")
        self.cmd("thermo_modify norm no")
        self.cmd("thermo 0")
        self.cmd("timer off")  # no per-section timing: ~15 us less per minimize call
        self.cmd(f"min_style {a.min_style}")
        if a.min_style in ("cg", "sd"):
            self.cmd(f"min_modify line {a.line}")
        self.cmd(f"min_modify norm {a.norm}")
        if a.dmax > 0:
            self.cmd(f"min_modify dmax {a.dmax!r}")
        if a.tmax > 0:
            self.cmd(f"min_modify tmax {a.tmax!r}")
        if a.min_modify:
            self.cmd(f"min_modify {a.min_modify}")
        if a.dt > 0:
            self.cmd(f"timestep {a.dt!r}")
        if a.energy_offset > 0:
            self.cmd("fix eoff all external pf/array 1")
            self.cmd("fix_modify eoff energy yes")
            self.lmp.fix_external_set_energy_global("eoff", a.energy_offset)
            # pf/array adds its per-atom force array every step; it is not zeroed on
            # creation (uninitialised memory pushed the disks around: runs differed)
            fext = self.lmp.fix_external_get_force("eoff")
            for i in range(n):
                for k in range(3):
                    fext[i][k] = 0.0
        # V = the pair energy alone (compute pair), without the offset
        self.cmd(f"compute vpair all pair {a.pair}")
        self.cmd("thermo_style custom step pe c_vpair")
        self.cmd("thermo_modify norm no")
        if a.zero_halt:
            self.cmd("variable epp equal pe/atoms")
            self.cmd("fix zh all halt 1 v_epp < 1e-16 error continue message no")

    def positions(self):
        x = np.array(self.lmp.numpy.extract_atom("x")[: self.a.n, :2], dtype=float)
        ids = np.array(self.lmp.numpy.extract_atom("id")[: self.a.n])
        out = np.empty_like(x)
        out[ids - 1] = x
        return out

    def max_force(self):
        """max_i |F_i| of the current state (LAMMPS's per-atom forces)."""
        f = np.array(self.lmp.numpy.extract_atom("f")[: self.a.n, :2], dtype=float)
        return float(np.max(np.hypot(f[:, 0], f[:, 1])))

    def energy(self):
        return self.lmp.extract_compute("vpair", 0, 0)  # LMP_STYLE_GLOBAL, LMP_TYPE_SCALAR

    def set_phi(self, phi):
        L = math.sqrt(self.disk_area / phi)
        self.lmp.command(f"change_box all x final 0 {L!r} y final 0 {L!r} remap units box")
        return L

    def trial(self, t):
        a, n = self.a, self.a.n
        t0 = time.thread_time()
        rng = np.random.default_rng([a.seed, t])
        phi, dphi, direction = 0.50, 1e-4, +1
        L = side_for_phi(self.sig, phi)
        self.setup(rng.uniform(0.0, L, size=(n, 2)), L)
        mins = iters = skipped = 0
        # CPU inside LAMMPS's minimize and change_box commands (the rest: driver, setup)
        in_minimize = in_change_box = 0.0
        minimize = f"minimize {a.etol!r} {a.ftol!r} {a.maxiter} {10 * a.maxiter}"
        step0 = self.lmp.extract_global("ntimestep")
        res = {"trial": t, "success": False}
        lo, hi = 1e-16, 2e-16
        while mins < a.max_minimizations:
            c1 = time.thread_time()
            if c1 - t0 > a.cpu_cap:
                res["failure"] = "cpu cap"
                break
            self.lmp.command(minimize)
            in_minimize += time.thread_time() - c1
            step1 = self.lmp.extract_global("ntimestep")
            it, step0 = step1 - step0, step1
            mins += 1
            iters += it
            e = self.energy() / n
            if a.verbose:
                print(f"min {mins} phi {phi:.12f} dphi {dphi:.3g} iters {it} V/N {e:.4g}",
                      file=sys.stderr)
            if lo < e < hi and it < a.maxiter:
                # a minimum only if the force criterion was met (the energy-based line
                # searches stop at V/N ~ 1e-16 far below jamming when they stall)
                fmax = self.max_force()
                if fmax <= a.ftol * (1 + 1e-9):
                    res.update(success=True)
                    break
                res["stalled_in_window"] = res.get("stalled_in_window", 0) + 1
            want = +1 if e <= lo else -1
            if want != direction:
                dphi *= 0.5
                direction = want
            if dphi < 1e-15 * phi:
                res["failure"] = "dphi underflow"
                break
            if direction > 0 and a.skip_free_steps:
                rho = closest_approach(self.positions(), self.sig, L)
                phi_touch = phi * rho * rho * (1.0 - 1e-9)
                while phi + dphi < phi_touch:
                    phi += dphi
                    skipped += 1
            phi += direction * dphi
            c1 = time.thread_time()
            L = self.set_phi(phi)
            in_change_box += time.thread_time() - c1
        else:
            res["failure"] = "max minimizations"
        cpu = time.thread_time() - t0  # the protocol only, not the checks below
        e = self.energy() / n
        xs = self.positions()
        eh = harmonic_energy(xs, self.sig, L) / n
        ms, nback, ncont = mechanically_stable(xs, self.sig, L)
        res.update(mechanically_stable=ms, backbone=nback, contacts=ncont)
        res.update(phi=phi, e_per_particle=e, max_force=self.max_force(), harmonic_e_per_particle=eh,
                   harmonic_in_window=bool(lo < eh < hi), minimizations=mins,
                   iterations=iters, skipped_steps=skipped,
                   cpu_seconds=cpu, cpu_seconds_in_minimize=in_minimize,
                   cpu_seconds_in_change_box=in_change_box)
        return res


def main(argv):
    a = parse_args(argv)
    c0 = time.thread_time()
    drv = Driver(a)
    c_init = time.thread_time() - c0
    rows = []
    for t in range(a.first_trial, a.first_trial + a.trials):
        if time.thread_time() - c0 > a.total_cap:
            break
        r = drv.trial(t)
        rows.append(r)
        print(json.dumps(r), flush=True)
    ok = [r for r in rows if r["success"]]
    cpu = sum(r["cpu_seconds"] for r in rows)
    summary = {
        "code": "lammps", "n": a.n, "pair": a.pair, "min_style": a.min_style,
        "line": a.line, "norm": a.norm, "etol": a.etol, "ftol": a.ftol, "maxiter": a.maxiter,
        "skip_free_steps": a.skip_free_steps, "zero_halt": a.zero_halt,
        "trials_done": len(rows), "in_window": len(ok),
        "harmonic_in_window": sum(r["harmonic_in_window"] for r in ok),
        "mechanically_stable": sum(r["mechanically_stable"] for r in ok),
        "cpu_seconds_trials": cpu, "cpu_seconds_init": c_init,
        "cpu_share_in_minimize": sum(r["cpu_seconds_in_minimize"] for r in rows) / cpu if cpu else None,
        "cpu_share_in_change_box": sum(r["cpu_seconds_in_change_box"] for r in rows) / cpu if cpu else None,
        "cpu_seconds_per_packing": cpu / len(ok) if ok else None,
        "cpu_seconds_per_ms_packing": (cpu / sum(r["mechanically_stable"] for r in ok)
                                       if any(r["mechanically_stable"] for r in ok) else None),
        "minimizations_per_packing": sum(r["minimizations"] for r in rows) / len(ok) if ok else None,
        "iterations_per_packing": sum(r["iterations"] for r in rows) / len(ok) if ok else None,
        "phi_mean": float(np.mean([r["phi"] for r in ok])) if ok else None,
    }
    print(json.dumps(summary), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
