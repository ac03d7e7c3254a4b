"""Catalog files of `msfam enumerate`, `merge`, `explore` (data/schema/catalog.md)."""
from __future__ import annotations

from dataclasses import dataclass
from typing import List, Optional

import h5py
import numpy as np

from ._common import Provenance, arr, expect_stage

CATALOG_STAGES = ("enumerate", "merge", "explore", "catalog")


@dataclass(frozen=True)
class Cell:
    """Shear-periodic cell: lattice vectors a1 = (L, 0), a2 = (gamma L, L)."""

    L: float
    gamma: float

    @property
    def a1(self) -> np.ndarray:
        return np.array([self.L, 0.0])

    @property
    def a2(self) -> np.ndarray:
        return np.array([self.gamma * self.L, self.L])

    @property
    def matrix(self) -> np.ndarray:
        """2×2 matrix with columns a1, a2."""
        return np.array([[self.L, self.gamma * self.L], [0.0, self.L]])

    @property
    def area(self) -> float:
        return self.L * self.L

    def wrap(self, positions: np.ndarray) -> np.ndarray:
        """Positions wrapped into the cell (fractional coordinates in [0, 1))."""
        frac = np.linalg.solve(self.matrix, np.asarray(positions, float).T).T
        frac -= np.floor(frac)
        return frac @ self.matrix.T


@dataclass(frozen=True)
class Contacts:
    """Backbone contacts of one state: j's image at x_j + m a1 + n a2, seen from i (i < j)."""

    i: np.ndarray      # int64 [C]
    j: np.ndarray      # int64 [C]
    m: np.ndarray      # int64 [C]
    n: np.ndarray      # int64 [C]
    force: np.ndarray  # float64 [C], normalised so that sum_c f_c dr_c/dL = 1

    def __len__(self) -> int:
        return len(self.i)

    def vectors(self, positions: np.ndarray, cell: Cell) -> np.ndarray:
        """Contact vectors r_j + m a1 + n a2 − r_i, [C, 2]."""
        p = np.asarray(positions)
        return (p[self.j] + np.outer(self.m, cell.a1) + np.outer(self.n, cell.a2) - p[self.i])


@dataclass(frozen=True)
class State:
    """One distinct MS packing (a row of /packings) at its exact jamming point."""

    index: int
    positions: np.ndarray          # [N, 2] at the jamming point (positions_jamming)
    diameters: np.ndarray          # [N]
    cell: Cell                     # L = box_length_jamming, gamma
    phi_j: float
    contacts: Contacts
    rattler: np.ndarray            # bool [N]
    eigen_class: int
    polarization: int
    count: int                     # trials that reached it
    first_trial: int
    backbone_size: int
    fingerprint: np.ndarray        # [2N], NaN-padded
    positions_protocol: np.ndarray  # [N, 2], the protocol's final state (box_length)
    box_length_protocol: float
    phi_protocol: float
    uncertain: bool

    @property
    def n(self) -> int:
        return len(self.diameters)

    @property
    def packing_fraction(self) -> float:
        """φ of `positions` in `cell`: Σ π d²/4 / L² (equals phi_j up to rounding)."""
        return float(np.pi * np.sum(self.diameters ** 2) / 4 / self.cell.area)


@dataclass(frozen=True)
class EigenClass:
    count: int
    states: int
    predicted_states: int
    representative: int


@dataclass
class Catalog:
    """A catalog file: `states` (K, polarizations told apart) in /packings order."""

    path: str
    provenance: Provenance
    n: int
    gamma: float
    protocol: str
    trials: int
    ms_packings: int
    distinct: int              # N_s (eigenvalue classes)
    distinct_polarized: int    # N_s^p (states)
    complete: Optional[int]
    states: List[State]
    classes: List[EigenClass]
    trial_state: np.ndarray    # /trials/state: state reached by each trial (−1: none)

    def __len__(self) -> int:
        return len(self.states)

    def __getitem__(self, k: int) -> State:
        return self.states[k]

    @property
    def phi_j(self) -> np.ndarray:
        return np.array([s.phi_j for s in self.states])

    @property
    def counts(self) -> np.ndarray:
        return np.array([s.count for s in self.states], dtype=np.int64)


def read_catalog(path: str) -> Catalog:
    with h5py.File(path, "r") as f:
        prov = Provenance.read(f)
        expect_stage(prov, CATALOG_STAGES, "a catalog", path)
        a = prov.attrs
        p = f["packings"]
        pos_j = arr(p, "positions_jamming")
        K = pos_j.shape[0]
        diam = arr(p, "diameters")
        box_j = arr(p, "box_length_jamming")
        gam = arr(p, "gamma")
        phi = arr(p, "phi_j")
        rat = arr(p, "rattler").astype(bool)
        zeros = np.zeros(K, dtype=np.int64)
        eig = arr(p, "eigen_class", zeros)
        pol = arr(p, "polarization", zeros)
        cnt = arr(p, "count", zeros)
        first = arr(p, "first_trial", zeros)
        bb = arr(p, "backbone_size", zeros)
        fp = arr(p, "fingerprint", np.full((K, 2 * pos_j.shape[1]), np.nan))
        pos = arr(p, "positions", pos_j)
        box = arr(p, "box_length", box_j)
        phip = arr(p, "phi_protocol", phi)
        unc = arr(p, "uncertain", np.zeros(K, dtype=np.uint8)).astype(bool)
        c = f["contacts"] if "contacts" in f else None
        if c is not None and len(c["packing"]) > 0:
            cp = c["packing"][()]
            # Contacts are concatenated packing by packing; sort stably to be safe.
            order = np.argsort(cp, kind="stable")
            cp = cp[order]
            ci, cj, cm, cn, cf = (c[k][()][order] for k in ("i", "j", "m", "n", "force"))
            offsets = np.searchsorted(cp, np.arange(K + 1))
        else:
            ci = cj = cm = cn = np.zeros(0, dtype=np.int64)
            cf = np.zeros(0)
            offsets = np.zeros(K + 1, dtype=np.int64)
        states = []
        for k in range(K):
            sl = slice(offsets[k], offsets[k + 1])
            states.append(State(
                index=k, positions=pos_j[k], diameters=diam[k],
                cell=Cell(float(box_j[k]), float(gam[k])), phi_j=float(phi[k]),
                contacts=Contacts(ci[sl], cj[sl], cm[sl], cn[sl], cf[sl]),
                rattler=rat[k], eigen_class=int(eig[k]), polarization=int(pol[k]),
                count=int(cnt[k]), first_trial=int(first[k]), backbone_size=int(bb[k]),
                fingerprint=fp[k], positions_protocol=pos[k], box_length_protocol=float(box[k]),
                phi_protocol=float(phip[k]), uncertain=bool(unc[k])))
        classes = []
        if "classes" in f:
            g = f["classes"]
            for row in zip(*(g[k][()] for k in ("count", "states", "predicted_states", "representative"))):
                classes.append(EigenClass(*(int(v) for v in row)))
        trial_state = f["trials/state"][()] if "trials/state" in f else np.zeros(0, dtype=np.int64)
        return Catalog(
            path=path, provenance=prov, n=int(a.get("n", pos_j.shape[1])),
            gamma=float(a.get("gamma", gam[0] if K else 0.0)), protocol=str(a.get("protocol", "")),
            trials=int(a.get("trials", 0)), ms_packings=int(a.get("ms_packings", 0)),
            distinct=int(a.get("distinct", len(classes))),
            distinct_polarized=int(a.get("distinct_polarized", K)),
            complete=None if "complete" not in a else int(a["complete"]),
            states=states, classes=classes, trial_state=trial_state)
