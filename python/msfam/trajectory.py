"""Shear trajectory files of `msfam shear` (data/schema/trajectory.md)."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, List

import h5py
import numpy as np

from ._common import Provenance, arr, expect_stage


@dataclass(frozen=True)
class Path:
    """One sheared start: its steps, events and frames (rows of the file's tables)."""

    index: int
    start: int               # catalog state
    gamma: np.ndarray        # strain per step
    phi_j: np.ndarray        # exact φ_J per step (NaN if the re-jam failed)
    ms: np.ndarray           # bool per step
    network_key: np.ndarray  # int64 per step
    steps: Dict[str, np.ndarray]   # every /steps column for this path
    events: Dict[str, np.ndarray]  # every /events column for this path
    frames: Dict[str, np.ndarray]  # /frames rows of this path (positions [F, N, 2], ...)


@dataclass
class Trajectory:
    path: str
    provenance: Provenance
    n: int
    complete: bool
    dgamma: float
    gamma_max: float
    diameters: np.ndarray
    paths: List[Path]
    event_contacts: Dict[str, np.ndarray]  # /events/contacts/{event, change, i, j, m, n}

    def __len__(self) -> int:
        return len(self.paths)


def _table(g: h5py.Group) -> Dict[str, np.ndarray]:
    return {k: v[()] for k, v in g.items() if isinstance(v, h5py.Dataset)}


def read_trajectory(path: str) -> Trajectory:
    with h5py.File(path, "r") as f:
        prov = Provenance.read(f)
        expect_stage(prov, ("shear",), "a shear trajectory", path)
        a = prov.attrs
        tr = _table(f["trajectories"])
        steps = _table(f["steps"])
        events = _table(f["events"]) if "events" in f else {}
        frames = _table(f["frames"]) if "frames" in f else {}
        econt = _table(f["events/contacts"]) if "events/contacts" in f else {}
        paths = []
        for t, start in enumerate(tr["start"]):
            def rows(tab, t=t):
                if "trajectory" not in tab:
                    return {}
                sel = tab["trajectory"] == t
                return {k: v[sel] for k, v in tab.items() if len(v) == len(sel)}
            s = rows(steps)
            paths.append(Path(index=t, start=int(start), gamma=s["gamma"], phi_j=s["phi_j"],
                              ms=s["ms"].astype(bool), network_key=s.get("network_key", np.zeros(0)),
                              steps=s, events=rows(events), frames=rows(frames)))
        return Trajectory(path=path, provenance=prov, n=int(a.get("n", 0)),
                          complete=bool(a.get("complete", 0)), dgamma=float(a.get("dgamma", 0)),
                          gamma_max=float(a.get("gamma_max", 0)),
                          diameters=arr(f, "diameters", np.zeros(0)), paths=paths,
                          event_contacts=econt)
