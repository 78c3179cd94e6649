"""Comparing two slip curves on the same condition: the study's table 6.4 and figs. 6.9 / 6.11.

Either curve may be measured, synthetic or simulated (a test against a test, the Magic Formula
against the test it was fitted to, the FE model's rolling sweeps against the flat-track test).
``compare(model, test)`` computes, ``model`` playing the study's "simulation" and ``test`` its
"test": the area error of eq. (6.1), the residual mean and standard deviation, the stiffness at
zero slip and the peak friction of both, and the pull forces and asymmetry of both (section 6.6).
"""

from __future__ import annotations

import dataclasses
from typing import Sequence

import numpy as np

from ..errors import InputError
from ..metrics.curves import SlipSweep
from ..metrics.slip import (area_error_percent, cornering_stiffness_N_per_deg, longitudinal_stiffness_N,
                            peak_mu, pull_forces, residual_stats, residuals, rms)
from ..records import Record


@dataclasses.dataclass(frozen=True)
class Comparison(Record):
    """Metrics of ``model`` against ``test`` (the study's sim vs test), with both curves."""

    model: SlipSweep
    test: SlipSweep
    area_error_percent: float
    residual_mean_N: float
    residual_sd_N: float
    residual_slip: np.ndarray
    residual_N: np.ndarray
    stiffness_model: float           # N/deg (cornering) or N per unit slip (drive/brake)
    stiffness_test: float
    stiffness_unit: str
    peak_mu_model: float
    peak_mu_test: float
    pull_model: dict[str, float]
    pull_test: dict[str, float]


def stiffness(curve: SlipSweep) -> tuple[float, str]:
    """Cornering stiffness [N/deg] or longitudinal stiffness [N] of a curve, with its unit."""
    if curve.test == "cornering":
        return cornering_stiffness_N_per_deg(curve), "N/deg"
    return longitudinal_stiffness_N(curve), "N"


def compare(model: SlipSweep, test: SlipSweep, rtol: float = 0.05) -> Comparison:
    """Table 6.4's metrics of ``model`` against ``test``; both on the same condition."""
    if not model.same_condition(test, rtol=rtol):
        raise InputError(
            f"curves are not on the same condition: {condition_text(model)} vs {condition_text(test)}")
    mean, sd = residual_stats(model, test)
    x, r = residuals(model, test)
    k_model, unit = stiffness(model)
    k_test, _ = stiffness(test)
    return Comparison(model=model, test=test,
                      area_error_percent=area_error_percent(model, test),
                      residual_mean_N=mean, residual_sd_N=sd, residual_slip=x, residual_N=r,
                      stiffness_model=k_model, stiffness_test=k_test, stiffness_unit=unit,
                      peak_mu_model=peak_mu(model), peak_mu_test=peak_mu(test),
                      pull_model=pull_forces(model), pull_test=pull_forces(test))


def pair_curves(models: Sequence[SlipSweep], tests: Sequence[SlipSweep],
                rtol: float = 0.05) -> list[tuple[SlipSweep, SlipSweep]]:
    """(model, test): each test curve with the first of ``models`` on its condition (test curves
    without one are left out)."""
    pairs = []
    for test in tests:
        match = next((m for m in models if m.same_condition(test, rtol=rtol)), None)
        if match is not None:
            pairs.append((match, test))
    return pairs


def condition_text(c: SlipSweep) -> str:
    """'cornering slip_angle_deg at 68.9 kPa, 667 N, IA 0.0 deg' (SA too for drive/brake)."""
    sa = f", SA {c.slip_angle_deg:.1f} deg" if c.test == "drive-brake" else ""
    return f"{c.test} {c.slip_quantity} at {c.pressure_Pa / 1e3:.1f} kPa, {c.load_N:.0f} N, IA {c.ia_deg:.1f} deg{sa}"


def summary_row(c: Comparison) -> dict[str, float]:
    """The plain numbers of a comparison (for tables and JSON)."""
    return {"test": c.test.test, "pressure_Pa": c.test.pressure_Pa,
            "load_N": c.test.load_N, "ia_deg": c.test.ia_deg,
            "area_error_percent": c.area_error_percent, "residual_mean_N": c.residual_mean_N,
            "residual_sd_N": c.residual_sd_N, "stiffness_model": c.stiffness_model,
            "stiffness_test": c.stiffness_test, "stiffness_unit": c.stiffness_unit,
            "peak_mu_model": c.peak_mu_model, "peak_mu_test": c.peak_mu_test,
            "pull_force_model_N": c.pull_model["force_at_zero_slip_N"],
            "pull_force_test_N": c.pull_test["force_at_zero_slip_N"],
            "rms_residual_N": rms(c.residual_N)}
