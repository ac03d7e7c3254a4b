"""Family maps of `msfam families` (data/schema/families.md)."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, List

import h5py
import numpy as np

from ._common import Provenance, arr, csr, expect_stage

END_TYPES = ("range", "kink", "jump", "continuous", "failed")
END_CAUSES = ("range", "force", "contact", "unstable", "no_solution")
JUNCTION_LENGTH = 1e-7


@dataclass(frozen=True)
class FamilyEnd:
    type: str
    cause: str
    gamma: float
    phi_end: float
    phi_next: float
    neighbour: int


@dataclass(frozen=True)
class Family:
    """One backbone contact network followed in γ, with its samples φ_J(γ)."""

    index: int
    gamma_begin: float
    gamma_end: float
    length: float
    mean_phi_j: float
    mean_curvature: float
    n_contacts: int
    backbone_size: int
    valid: bool
    key_hash: int
    contacts: np.ndarray   # [C, 4] (i, j, m, n)
    samples: Dict[str, np.ndarray]  # gamma, phi_j, dphi_dgamma, min_force, min_gap, L
    lower: FamilyEnd
    upper: FamilyEnd


@dataclass
class FamilyMap:
    path: str
    provenance: Provenance
    families: List[Family]
    events: Dict[str, np.ndarray]   # /events: from_family, to_family, type, direction, ...
    grid: Dict[str, np.ndarray]
    curve: Dict[str, np.ndarray]

    def __len__(self) -> int:
        return len(self.families)

    @property
    def valid(self) -> List[Family]:
        """Records that are families (not invalid seeds); junctions included."""
        return [f for f in self.families if f.valid]

    @property
    def proper(self) -> List[Family]:
        """Families of non-zero length (what `n_families` of the --json summary counts)."""
        return [f for f in self.families if f.valid and f.length >= JUNCTION_LENGTH]

    @property
    def junctions(self) -> List[Family]:
        """Zero-length records (length < 1e-7): junctions between families."""
        return [f for f in self.families if f.valid and f.length < JUNCTION_LENGTH]


def _table(f: h5py.File, name: str) -> Dict[str, np.ndarray]:
    if name not in f:
        return {}
    return {k: v[()] for k, v in f[name].items() if isinstance(v, h5py.Dataset)}


def _ends(g: h5py.Group, F: int) -> List[FamilyEnd]:
    t, c = arr(g, "type"), arr(g, "cause")
    ga, pe, pn, nb = (arr(g, k) for k in ("gamma", "phi_end", "phi_next", "neighbour"))
    name = lambda names, v: names[v] if 0 <= v < len(names) else str(v)
    return [FamilyEnd(name(END_TYPES, int(t[k])), name(END_CAUSES, int(c[k])), float(ga[k]),
                      float(pe[k]), float(pn[k]), int(nb[k])) for k in range(F)]


def read_families(path: str) -> FamilyMap:
    with h5py.File(path, "r") as f:
        prov = Provenance.read(f)
        expect_stage(prov, ("families",), "a family map", path)
        g = f["families"]
        gb = arr(g, "gamma_begin")
        F = len(gb)
        cols = {k: arr(g, k) for k in ("gamma_end", "length", "mean_phi_j", "mean_curvature",
                                        "n_contacts", "backbone_size", "valid", "key_hash")}
        contacts = csr(arr(g, "contacts").reshape(-1, 4), arr(g, "contact_offset"))
        sample_cols = {k: v[()] for k, v in g["samples"].items()}
        so = arr(g, "sample_offset")
        lower, upper = _ends(g["lower"], F), _ends(g["upper"], F)
        fams = []
        for k in range(F):
            sl = slice(so[k], so[k + 1])
            fams.append(Family(
                index=k, gamma_begin=float(gb[k]), gamma_end=float(cols["gamma_end"][k]),
                length=float(cols["length"][k]), mean_phi_j=float(cols["mean_phi_j"][k]),
                mean_curvature=float(cols["mean_curvature"][k]),
                n_contacts=int(cols["n_contacts"][k]), backbone_size=int(cols["backbone_size"][k]),
                valid=bool(cols["valid"][k]), key_hash=int(cols["key_hash"][k]),
                contacts=contacts[k], samples={n: v[sl] for n, v in sample_cols.items()},
                lower=lower[k], upper=upper[k]))
        return FamilyMap(path=path, provenance=prov, families=fams, events=_table(f, "events"),
                         grid=_table(f, "grid"), curve=_table(f, "curve"))
