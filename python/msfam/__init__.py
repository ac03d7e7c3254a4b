"""msfam — typed readers for the HDF5 files of the msfam command line.

`msfam.load(path)` reads the file's `stage` attribute (written by every stage,
data/SCHEMA.md) and returns the matching object:

| stage | object |
|---|---|
| enumerate, merge, explore | `Catalog` (`.states`: positions, diameters, cell, phi_j, contacts) |
| transitions | `TransitionMap` |
| orbits | `OrbitReport` (`.orbits`, `.table()`) |
| shear | `Trajectory` (`.paths`) |
| families | `FamilyMap` (`.families`, each with its samples) |
| anything else | `RawFile` (provenance plus every dataset as numpy arrays) |

`msfam.core` holds the bindings to the simulator (energy, gradient, Hessian, jamming,
analysis) when the compiled module msfam._core was built (`msfam.core.available`).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, Union

import h5py
import numpy as np

from ._common import MsfamFileError, Provenance, read_stage
from .catalog import CATALOG_STAGES, Catalog, Cell, Contacts, EigenClass, State, read_catalog
from .families import Family, FamilyEnd, FamilyMap, read_families
from .orbits import ClosedClass, Orbit, OrbitReport, read_orbits
from .trajectory import Path, Trajectory, read_trajectory
from .transition_map import TransitionMap, read_map
from . import core  # noqa: E402  (bindings; core.available says whether they were built)

__version__ = "0.1.0"


@dataclass
class RawFile:
    """A file of a stage without a typed reader (master, family-graph, bench)."""

    path: str
    provenance: Provenance
    datasets: Dict[str, np.ndarray]


def read_raw(path: str) -> RawFile:
    data: Dict[str, np.ndarray] = {}
    with h5py.File(path, "r") as f:
        prov = Provenance.read(f)
        f.visititems(lambda name, obj: data.__setitem__(name, obj[()])
                     if isinstance(obj, h5py.Dataset) else None)
    return RawFile(path, prov, data)


_READERS = {"transitions": read_map, "orbits": read_orbits, "shear": read_trajectory,
            "families": read_families}
_READERS.update({s: read_catalog for s in CATALOG_STAGES})

AnyFile = Union[Catalog, TransitionMap, OrbitReport, Trajectory, FamilyMap, RawFile]


def load(path: str) -> AnyFile:
    """Read any msfam file; the type follows the stage that wrote it."""
    stage = read_stage(path)
    return _READERS.get(stage, read_raw)(path)


__all__ = ["load", "read_catalog", "read_map", "read_orbits", "read_trajectory", "read_families",
           "read_raw", "Catalog", "State", "Cell", "Contacts", "EigenClass", "TransitionMap",
           "OrbitReport", "Orbit", "ClosedClass", "Trajectory", "Path", "FamilyMap", "Family",
           "FamilyEnd", "RawFile", "Provenance", "MsfamFileError", "core"]
