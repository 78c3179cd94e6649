"""Viscoelastic test data: relaxation (``time_s, relaxation_ratio``) and DMA
(``frequency_Hz, storage_modulus_MPa, loss_modulus_MPa``) as plain unit-suffixed CSV."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..records import Provenance, Record
from ..textfile import read_text
from .columns import read_unit_columns, split_unit


@dataclasses.dataclass(frozen=True)
class RelaxationData(Record):
    time_s: np.ndarray
    ratio: np.ndarray                 # G(t) / G0
    provenance: Provenance = dataclasses.field(default_factory=Provenance)


@dataclasses.dataclass(frozen=True)
class DMAData(Record):
    frequency_Hz: np.ndarray
    storage_modulus_Pa: np.ndarray
    loss_modulus_Pa: np.ndarray
    provenance: Provenance = dataclasses.field(default_factory=Provenance)


def read_viscoelastic(path: str | Path, dataset=None) -> RelaxationData | DMAData:
    """Relaxation or DMA data, told apart by their columns."""
    path = Path(path)
    lines = read_text(path, "viscoelastic CSV file").splitlines()
    if not lines or not lines[0].strip():
        raise InputError("empty file (expected a header line of unit-suffixed columns)", path=path)
    header = lines[0]
    quantities = {split_unit(h)[0] for h in header.split(",")}
    prov = Provenance.of_files([path], synthetic=bool(dataset and dataset.synthetic))
    if "frequency" in quantities:
        d = read_unit_columns(path, {"frequency": "frequency", "storage_modulus": "pressure",
                                     "loss_modulus": "pressure"})
        if np.any(d["frequency"] <= 0) or np.any(d["storage_modulus"] <= 0):
            raise InputError("frequencies and storage moduli must be positive", path=path)
        if np.any(d["loss_modulus"] < 0):   # a passive material dissipates: tan delta >= 0
            raise InputError("loss moduli must be >= 0", path=path)
        return DMAData(d["frequency"], d["storage_modulus"], d["loss_modulus"], prov)
    if "time" in quantities:
        d = read_unit_columns(path, {"time": "time", "relaxation_ratio": "1"})
        if np.any(d["time"] < 0) or np.any(d["relaxation_ratio"] <= 0) or np.any(d["relaxation_ratio"] > 1.0001):
            raise InputError("relaxation data needs time >= 0 and 0 < G(t)/G0 <= 1", path=path)
        return RelaxationData(d["time"], d["relaxation_ratio"], prov)
    raise InputError("expected relaxation columns time_s,relaxation_ratio or DMA columns "
                     "frequency_Hz,storage_modulus_MPa,loss_modulus_MPa", path=path, line=1)
