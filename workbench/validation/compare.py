"""Comparing two slip curves on the same condition: the study's table 6.4 and figs. 6.9 / 6.11.

Either curve may be measured, synthetic or simulated (test vs test now; the FE model's rolling
sweeps vs test later). ``compare(other, reference)`` computes, with the reference playing the
study's "test": the area error of eq. (6.1), the residual mean and standard deviation, the
stiffness at zero slip and the peak friction of both, and the pull forces and asymmetry of both
(section 6.6).
"""

from __future__ import annotations

import dataclasses
from typing import Sequence

import numpy as np

from ..errors import InputError
from ..metrics.curves import SlipSweep
from ..metrics.slip import (area_error_percent, cornering_stiffness_N_per_deg, longitudinal_stiffness_N,
                            peak_mu, pull_forces, residual_stats, residuals)
from ..records import Record


@dataclasses.dataclass(frozen=True)
class Comparison(Record):
    """Metrics of ``other`` against ``reference`` (the study's sim vs test), with both curves."""

    other: SlipSweep
    reference: SlipSweep
    area_error_percent: float
    residual_mean_N: float
    residual_sd_N: float
    residual_slip: np.ndarray
    residual_N: np.ndarray
    stiffness_other: float           # N/deg (cornering) or N per unit slip (drive/brake)
    stiffness_reference: float
    stiffness_unit: str
    peak_mu_other: float
    peak_mu_reference: float
    pull_other: dict[str, float]
    pull_reference: dict[str, float]


def stiffness(curve: SlipSweep) -> tuple[float, str]:
    """Cornering stiffness [N/deg] or longitudinal stiffness [N] of a curve, with its unit."""
    if curve.test == "cornering":
        return cornering_stiffness_N_per_deg(curve), "N/deg"
    return longitudinal_stiffness_N(curve), "N"


def compare(other: SlipSweep, reference: SlipSweep, rtol: float = 0.05) -> Comparison:
    """Table 6.4's metrics of ``other`` against ``reference``; both on the same condition."""
    if not other.same_condition(reference, rtol=rtol):
        raise InputError(
            f"curves are not on the same condition: {_describe(other)} vs {_describe(reference)}")
    mean, sd = residual_stats(other, reference)
    x, r = residuals(other, reference)
    k_o, unit = stiffness(other)
    k_r, _ = stiffness(reference)
    return Comparison(other=other, reference=reference,
                      area_error_percent=area_error_percent(other, reference),
                      residual_mean_N=mean, residual_sd_N=sd, residual_slip=x, residual_N=r,
                      stiffness_other=k_o, stiffness_reference=k_r, stiffness_unit=unit,
                      peak_mu_other=peak_mu(other), peak_mu_reference=peak_mu(reference),
                      pull_other=pull_forces(other), pull_reference=pull_forces(reference))


def pair_curves(others: Sequence[SlipSweep], references: Sequence[SlipSweep],
                rtol: float = 0.05) -> list[tuple[SlipSweep, SlipSweep]]:
    """Each reference with the first ``other`` on its condition (references without one are left
    out)."""
    pairs = []
    for ref in references:
        match = next((o for o in others if o.same_condition(ref, rtol=rtol)), None)
        if match is not None:
            pairs.append((match, ref))
    return pairs


def _describe(c: SlipSweep) -> str:
    return (f"{c.test} {c.slip_quantity} P={c.pressure_Pa / 1e3:.1f} kPa Fz={c.load_N:.0f} N "
            f"IA={c.ia_deg:.1f} deg SA={c.slip_angle_deg:.1f} deg")


def summary_row(c: Comparison) -> dict[str, float]:
    """The plain numbers of a comparison (for tables and JSON)."""
    return {"test": c.reference.test, "pressure_Pa": c.reference.pressure_Pa,
            "load_N": c.reference.load_N, "ia_deg": c.reference.ia_deg,
            "area_error_percent": c.area_error_percent, "residual_mean_N": c.residual_mean_N,
            "residual_sd_N": c.residual_sd_N, "stiffness_other": c.stiffness_other,
            "stiffness_reference": c.stiffness_reference, "stiffness_unit": c.stiffness_unit,
            "peak_mu_other": c.peak_mu_other, "peak_mu_reference": c.peak_mu_reference,
            "pull_force_other_N": c.pull_other["force_at_zero_slip_N"],
            "pull_force_reference_N": c.pull_reference["force_at_zero_slip_N"],
            "rms_residual_N": float(np.sqrt(np.mean(c.residual_N**2)))}
