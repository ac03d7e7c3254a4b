"""The simulator from Python: bindings (msfam._core, pybind11) to msfam::sim.

Built by CMake when pybind11 is found (python/CMakeLists.txt); the build tree's package
is `build/python/msfam` (use PYTHONPATH=build/python), the installed one
`share/msfam/python/msfam`. Without the compiled module, `available` is False and the
functions raise ImportError; the file readers work either way.

    from msfam import core
    c = core.Configuration(positions, diameters, L, gamma)   # positions [N, 2], σ_s = 1
    c.energy(), c.gradient(), c.hessian()                     # V, ∂V/∂x [N, 2], 2N × 2N
    a = core.analyze(positions, diameters, L, gamma)          # a protocol's stop → Analysis
    a = core.jam(positions, diameters, L, gamma, protocol="fast")  # run the protocol first
    a.phi_j, a.contacts.force, a.rattler, a.mechanically_stable

Units and conventions: docs/methods.md §1 (cell a1 = (L, 0), a2 = (γL, L); pair law
V2 = (1/α)(1 − r/σ_ij)^α), §2 (protocols, exact jamming point), §3 (backbone, MS test),
§4 (fingerprint).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

from .catalog import Contacts

try:
    from . import _core  # type: ignore[attr-defined]
    available = True
except ImportError:  # not built (no pybind11) or not on this path
    _core = None
    available = False


def _need():
    if _core is None:
        raise ImportError("msfam._core is not built: configure msfam with pybind11 (Debian pybind11-dev, "
                          "python3-dev) and use the package in build/python or the installed one")
    return _core


@dataclass(frozen=True)
class Analysis:
    """A jammed state analysed as sim::analyze does (docs/methods.md §2–§4)."""

    mechanically_stable: bool
    failure: str                  # why not MS ('' if MS)
    L: float                      # cell of the analysed state
    gamma: float
    positions: np.ndarray         # [N, 2], wrapped
    phi_protocol: float
    energy_per_particle: float
    rattler: np.ndarray           # bool [N]
    backbone_size: int            # N'
    positive_modes: int           # dynamical-matrix eigenvalues above threshold · λ_max
    expected_modes: int           # 2(N' − 1)
    eigenvalues: np.ndarray       # ascending
    phi_j: float                  # exact jamming point (0 if not reached)
    L_jamming: float
    positions_jamming: Optional[np.ndarray]
    jamming_residual: float
    fingerprint: np.ndarray
    contacts: Contacts            # backbone contacts (force at the jamming point when MS, else NaN)
    minimizations: int
    evaluations: int

    @classmethod
    def from_dict(cls, d) -> "Analysis":
        c = d["contacts"]
        force = np.asarray(c["force"]) if "force" in c else np.full(len(c["i"]), np.nan)
        contacts = Contacts(i=np.asarray(c["i"]), j=np.asarray(c["j"]), m=np.asarray(c["m"]),
                            n=np.asarray(c["n"]), force=force)
        pj = d["positions_jamming"]
        return cls(mechanically_stable=bool(d["mechanically_stable"]), failure=str(d["failure"]),
                   L=float(d["L"]), gamma=float(d["gamma"]), positions=np.asarray(d["positions"]),
                   phi_protocol=float(d["phi_protocol"]), energy_per_particle=float(d["energy_per_particle"]),
                   rattler=np.asarray(d["rattler"]).astype(bool), backbone_size=int(d["backbone_size"]),
                   positive_modes=int(d["positive_modes"]), expected_modes=int(d["expected_modes"]),
                   eigenvalues=np.asarray(d["eigenvalues"]), phi_j=float(d["phi_j"]),
                   L_jamming=float(d["L_jamming"]), positions_jamming=None if pj is None else np.asarray(pj),
                   jamming_residual=float(d["jamming_residual"]), fingerprint=np.asarray(d["fingerprint"]),
                   contacts=contacts, minimizations=int(d["minimizations"]), evaluations=int(d["evaluations"]))


class Configuration:
    """Disks at `positions` [N, 2] (diameters, small = 1) in the cell (L, gamma) with the
    pair law V2 = (1/alpha)(1 − r/σ_ij)^alpha (docs/methods.md §1)."""

    def __init__(self, positions, diameters, L: float, gamma: float = 0.0, alpha: float = 2.0):
        self._c = _need().Configuration(np.asarray(positions, float), list(map(float, diameters)), float(L),
                                        float(gamma), float(alpha))

    n = property(lambda self: self._c.n)
    L = property(lambda self: self._c.L)
    gamma = property(lambda self: self._c.gamma)
    positions = property(lambda self: self._c.positions)
    phi = property(lambda self: self._c.phi, doc="packing fraction Σ π d²/4 / L²")

    def energy(self) -> float:
        """V = Σ over overlapping pair images of V2 (units of ε)."""
        return self._c.energy()

    def gradient(self) -> np.ndarray:
        """∂V/∂x as [N, 2]."""
        return self._c.gradient()

    def hessian(self) -> np.ndarray:
        """2N × 2N Hessian in the order (x0, y0, x1, y1, …)."""
        return self._c.hessian()

    def contacts(self) -> dict:
        """Every overlapping pair image: i < j, image offsets m, n, distance r, σ_ij."""
        return self._c.contacts()

    def analyze(self, ms_threshold: float = 1e-10) -> "Analysis":
        """This state as a protocol's stop (inside 1e-16 < V/N < 2e-16): contacts, rattlers,
        MS test, exact φ_J, forces, fingerprint."""
        return Analysis.from_dict(self._c.analyze(ms_threshold))

    def jam(self, protocol: str = "fast", from_start: bool = True, ms_threshold: float = 1e-10) -> "Analysis":
        """Run the protocol ("reference", "fast", …, optionally ":cg|fire|lm|gn") from these
        positions at the cell's φ and analyse its stop. from_start: the random-start
        schedule (jam_from_start); else a re-jam of a nearby state (jam_from)."""
        return Analysis.from_dict(self._c.jam(protocol, from_start, ms_threshold))


def analyze(positions, diameters, L: float, gamma: float = 0.0, alpha: float = 2.0,
            ms_threshold: float = 1e-10) -> Analysis:
    """Configuration(...).analyze()."""
    return Configuration(positions, diameters, L, gamma, alpha).analyze(ms_threshold)


def jam(positions, diameters, L: float, gamma: float = 0.0, protocol: str = "fast", from_start: bool = True,
        alpha: float = 2.0, ms_threshold: float = 1e-10) -> Analysis:
    """Configuration(...).jam(protocol, from_start)."""
    return Configuration(positions, diameters, L, gamma, alpha).jam(protocol, from_start, ms_threshold)


def from_state(state, protocol_state: bool = True):
    """A Configuration of a catalog State: its protocol stop (positions_protocol,
    box_length_protocol; what analyze() expects) or its exact jamming point."""
    if protocol_state:
        return Configuration(state.positions_protocol, state.diameters, state.box_length_protocol, state.cell.gamma)
    return Configuration(state.positions, state.diameters, state.cell.L, state.cell.gamma)


def protocol_names():
    return list(_need().protocol_names())
