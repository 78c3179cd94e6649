"""Tensile-frame exports -> :class:`TensileTest` records (SI), and :class:`StressStretch` curves.

Homogeneous modes (incompressible, loading direction 1):
``uniaxial`` (lambda, lambda^-1/2, lambda^-1/2), ``planar`` pure shear (lambda, 1, 1/lambda),
``equibiaxial`` (lambda, lambda, lambda^-2). Nominal stress is force over the undeformed
cross-section (width x thickness); stretch is 1 + extension / gauge length, or 1 + extensometer
strain when the file carries one.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..records import Provenance, Record

MODES = ("uniaxial", "planar", "equibiaxial")


@dataclasses.dataclass(frozen=True)
class StressStretch(Record):
    """A nominal-stress / stretch curve in one homogeneous mode: what a hyperelastic fit takes."""

    mode: str
    stretch: np.ndarray
    nominal_stress_Pa: np.ndarray
    label: str = ""
    provenance: Provenance = dataclasses.field(default_factory=Provenance)

    def __post_init__(self):
        if self.mode not in MODES:
            raise ValueError(f"mode must be one of {MODES}, got {self.mode!r}")
