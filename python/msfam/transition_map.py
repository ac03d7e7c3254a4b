"""Transition-map files of `msfam transitions` (data/schema/map.md)."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, Optional

import h5py
import numpy as np

from ._common import Provenance, arr, expect_stage


@dataclass
class TransitionMap:
    """Integer-strain map: dest[i] is the state reached from i after one unit of strain."""

    path: str
    provenance: Provenance
    n: int
    states: int            # K
    catalog_states: int    # the first catalog_states are the catalog's, in its order
    repeats: int
    dest: np.ndarray       # int64 [K], −1 unknown
    phi_j: np.ndarray      # [K]
    transitions_from: np.ndarray  # int64 [E]
    transitions_to: np.ndarray
    transitions_count: np.ndarray
    paths: Dict[str, np.ndarray]   # /paths/* (one row per sheared path), if written
    events: Dict[str, np.ndarray]  # /events/*
    new_states: Dict[str, np.ndarray]  # /new_states/*: states not in the catalog

    def __len__(self) -> int:
        return self.states

    def transition_matrix(self) -> np.ndarray:
        """Row-stochastic K×K matrix of the observed frequencies (rows without data are 0)."""
        P = np.zeros((self.states, self.states))
        np.add.at(P, (self.transitions_from, self.transitions_to), self.transitions_count)
        s = P.sum(axis=1, keepdims=True)
        return np.divide(P, s, out=np.zeros_like(P), where=s > 0)


def _group(f: h5py.File, name: str) -> Dict[str, np.ndarray]:
    if name not in f:
        return {}
    return {k: v[()] for k, v in f[name].items() if isinstance(v, h5py.Dataset)}


def read_map(path: str) -> TransitionMap:
    with h5py.File(path, "r") as f:
        prov = Provenance.read(f)
        expect_stage(prov, ("transitions",), "a transition map", path)
        a = prov.attrs
        m = f["map"]
        dest = arr(m, "dest")
        t = m["transitions"] if "transitions" in m else None
        empty = np.zeros(0, dtype=np.int64)
        return TransitionMap(
            path=path, provenance=prov, n=int(a.get("n", 0)), states=int(a.get("states", len(dest))),
            catalog_states=int(a.get("catalog_states", len(dest))), repeats=int(a.get("repeats", 1)),
            dest=dest, phi_j=arr(m, "phi_j"),
            transitions_from=t["from"][()] if t is not None else empty,
            transitions_to=t["to"][()] if t is not None else empty,
            transitions_count=t["count"][()] if t is not None else empty,
            paths=_group(f, "paths"), events=_group(f, "events"), new_states=_group(f, "new_states"))
