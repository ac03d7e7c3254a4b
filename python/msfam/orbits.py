"""Orbit reports of `msfam orbits -o` (data/schema/orbits.md)."""
from __future__ import annotations

from dataclasses import dataclass
from typing import List, Optional

import h5py
import numpy as np

from ._common import Provenance, arr, csr, expect_stage


@dataclass(frozen=True)
class Orbit:
    """One periodic orbit of the map and its basin (the orbit's own states included)."""

    index: int
    period: int            # T
    transient_max: int     # γ_t^max: longest transient in the basin (strain units)
    mean_phi_j: float      # ⟨φ_J⟩ over the orbit's states
    basin_size: int
    basin_starts: int      # catalog states in the basin
    mean_transient: float
    states: np.ndarray     # the orbit's states, map order from its smallest id
    basin: np.ndarray      # basin members, ascending


@dataclass(frozen=True)
class ClosedClass:
    index: int
    size: int
    period: int
    observed: bool
    mean_phi_j: float
    start_probability: float
    states: np.ndarray


@dataclass
class OrbitReport:
    path: str
    provenance: Provenance
    n: int
    states: int
    catalog_states: int
    repeats: int
    undetermined: int
    orbits: List[Orbit]
    dest: np.ndarray         # [K]
    phi_j: np.ndarray        # [K]
    orbit_of: np.ndarray     # [K] orbit index, −1 undetermined
    transient: np.ndarray    # [K]
    entry_position: np.ndarray
    contraction_strain: np.ndarray
    contraction_distinct: np.ndarray
    contraction_fraction: np.ndarray
    classes: Optional[List[ClosedClass]]   # stochastic part, when computed
    absorption: Optional[np.ndarray]       # [K, C]

    def table(self) -> List[dict]:
        """The orbit table as `msfam orbits --json` prints it (one dict per orbit)."""
        return [dict(period=o.period, transient_max=o.transient_max, mean_phi_j=o.mean_phi_j,
                     basin_size=o.basin_size, basin_starts=o.basin_starts,
                     mean_transient=o.mean_transient, states=[int(s) for s in o.states])
                for o in self.orbits]


def read_orbits(path: str) -> OrbitReport:
    with h5py.File(path, "r") as f:
        prov = Provenance.read(f)
        expect_stage(prov, ("orbits",), "an orbit report", path)
        a = prov.attrs
        o = f["orbits"]
        st = csr(arr(o, "states"), arr(o, "state_offsets"))
        basins = csr(arr(o, "basin_states"), arr(o, "basin_offsets"))
        cols = [arr(o, k) for k in ("period", "transient_max", "mean_phi_j", "basin_size",
                                     "basin_starts", "mean_transient")]
        orbits = [Orbit(k, int(cols[0][k]), int(cols[1][k]), float(cols[2][k]), int(cols[3][k]),
                        int(cols[4][k]), float(cols[5][k]), st[k], basins[k])
                  for k in range(len(st))]
        s = f["states"]
        c = f["contraction"] if "contraction" in f else None
        empty = np.zeros(0, dtype=np.int64)
        classes = absorption = None
        if "classes" in f:
            g = f["classes"]
            members = csr(arr(g, "states"), arr(g, "state_offsets"))
            classes = [ClosedClass(k, int(g["size"][k]), int(g["period"][k]), bool(g["observed"][k]),
                                   float(g["mean_phi_j"][k]), float(g["start_probability"][k]),
                                   members[k]) for k in range(len(members))]
            absorption = g["absorption"][()] if "absorption" in g else None
        return OrbitReport(
            path=path, provenance=prov, n=int(a.get("n", 0)), states=int(a.get("states", 0)),
            catalog_states=int(a.get("catalog_states", 0)), repeats=int(a.get("repeats", 1)),
            undetermined=int(a.get("undetermined", 0)), orbits=orbits,
            dest=arr(s, "dest"), phi_j=arr(s, "phi_j"), orbit_of=arr(s, "orbit"),
            transient=arr(s, "transient"), entry_position=arr(s, "entry_position", empty),
            contraction_strain=c["strain"][()] if c is not None else empty,
            contraction_distinct=c["distinct"][()] if c is not None else empty,
            contraction_fraction=c["fraction"][()] if c is not None else np.zeros(0),
            classes=classes, absorption=absorption)
