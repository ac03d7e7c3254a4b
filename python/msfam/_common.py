"""Shared pieces of the readers: provenance, attribute and dataset helpers."""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any, Dict, Optional

import h5py
import numpy as np


class MsfamFileError(ValueError):
    """The file is not an msfam file of the expected kind."""


def _str(v: Any) -> str:
    if isinstance(v, bytes):
        return v.decode()
    if isinstance(v, np.ndarray) and v.shape == ():
        return _str(v[()])
    return str(v)


def _scalar(v: Any) -> Any:
    if isinstance(v, (bytes, str)):
        return _str(v)
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, np.ndarray) and v.shape in ((), (1,)):
        return v.reshape(()).item()
    return v


@dataclass(frozen=True)
class Provenance:
    """Root attributes every msfam file carries (data/SCHEMA.md)."""

    stage: str
    msfam_version: str
    command_line: str
    parameters: Dict[str, Any]
    seed: Optional[int] = None
    git_describe: str = ""   # `git describe` of the build (msfam_git_describe; absent before 2026-12-19)
    attrs: Dict[str, Any] = field(default_factory=dict, repr=False)  # every root attribute

    @classmethod
    def read(cls, f: h5py.File) -> "Provenance":
        attrs = {k: _scalar(v) for k, v in f.attrs.items()}
        if "stage" not in attrs:
            raise MsfamFileError(f"{f.filename}: no 'stage' attribute (not written by msfam)")
        try:
            params = json.loads(attrs.get("parameters", "{}"))
        except json.JSONDecodeError:
            params = {}
        seed = attrs.get("seed")
        return cls(stage=attrs["stage"], msfam_version=attrs.get("msfam_version", ""),
                   command_line=attrs.get("command_line", ""), parameters=params,
                   seed=None if seed is None else int(seed),
                   git_describe=attrs.get("msfam_git_describe", ""), attrs=attrs)


def read_stage(path: str) -> str:
    with h5py.File(path, "r") as f:
        return Provenance.read(f).stage


def arr(g: h5py.Group, name: str, default: Any = None) -> Any:
    """Dataset `name` of `g` as a numpy array (`default` if absent)."""
    if name in g:
        return g[name][()]
    if default is not None:
        return default
    raise MsfamFileError(f"{g.file.filename}: missing dataset {g.name.rstrip('/')}/{name}")


def csr(values: np.ndarray, offsets: np.ndarray):
    """Split a CSR array: [values[offsets[k]:offsets[k+1]] for k]."""
    offsets = np.asarray(offsets, dtype=np.int64)
    return [values[offsets[k]:offsets[k + 1]] for k in range(len(offsets) - 1)]


def expect_stage(prov: Provenance, stages, what: str, path: str) -> None:
    if prov.stage not in stages:
        raise MsfamFileError(f"{path}: stage '{prov.stage}' is not {what} ({', '.join(stages)})")
