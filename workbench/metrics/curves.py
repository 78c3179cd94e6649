"""Slip curves: the force against slip of one condition, measured or simulated.

A :class:`SlipSweep` is what every metric, comparison, fit and figure takes: flat-track curves
from :mod:`workbench.validation.segment`, synthetic truth curves, and (later) the FE model's
steady-state rolling sweeps all produce it. SAE J670 tire axes (section 2.1 of the study): for a
cornering curve Fy has the sign opposite to the slip angle; for a drive/brake curve Fx > 0 drives.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..records import Provenance, Record

KINDS = ("cornering", "drive-brake")
#: "up"/"down": one sweep direction; "mean": direction-averaged; "study": the single curve the
#: study validates against (section 6.4: the up sweep; section 6.5: up for SR < 0, down for SR > 0);
#: "steady": a steady-state simulation, which has no sweep direction.
DIRECTIONS = ("up", "down", "mean", "study", "steady")
SLIP_QUANTITIES = {"cornering": ("slip_angle_deg",), "drive-brake": ("sr_loaded", "sx_sae")}


@dataclasses.dataclass(frozen=True)
class SlipSweep(Record):
    """One force-slip curve at one condition (SI, SAE J670), sorted by slip.

    ``slip`` is in the unit its ``slip_quantity`` names (``slip_angle_deg`` in degrees, slip
    ratios dimensionless); ``force_N`` is Fy (cornering) or Fx (drive/brake); ``mz_Nm`` the
    aligning moment when known (else empty). ``source`` says measured, synthetic or simulated.
    """

    test: str
    pressure_Pa: float
    load_N: float
    ia_deg: float
    direction: str
    slip_quantity: str
    slip: np.ndarray
    force_N: np.ndarray
    mz_Nm: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(0))
    slip_angle_deg: float = 0.0     # the fixed slip angle of a drive/brake curve
    speed_m_per_s: float = float("nan")
    source: str = "measured"
    label: str = ""
    provenance: Provenance = dataclasses.field(default_factory=Provenance)

    def __post_init__(self):
        if self.test not in KINDS:
            raise ValueError(f"test must be one of {KINDS}, got {self.test!r}")
        if self.direction not in DIRECTIONS:
            raise ValueError(f"direction must be one of {DIRECTIONS}, got {self.direction!r}")
        if self.slip_quantity not in SLIP_QUANTITIES[self.test]:
            raise ValueError(f"slip of a {self.test} curve is one of {SLIP_QUANTITIES[self.test]}")
        if len(self.slip) != len(self.force_N):
            raise ValueError("slip and force_N differ in length")

    @property
    def force_quantity(self) -> str:
        return "fy_N" if self.test == "cornering" else "fx_N"

    def same_condition(self, other: "SlipSweep", rtol: float = 0.05, ia_tol_deg: float = 0.5) -> bool:
        """Same test, slip quantity and condition (pressure and load within ``rtol``, IA and SA)."""
        return (self.test == other.test and self.slip_quantity == other.slip_quantity
                and abs(self.pressure_Pa - other.pressure_Pa) <= rtol * abs(other.pressure_Pa)
                and abs(self.load_N - other.load_N) <= rtol * abs(other.load_N)
                and abs(self.ia_deg - other.ia_deg) <= ia_tol_deg
                and abs(self.slip_angle_deg - other.slip_angle_deg) <= ia_tol_deg)
