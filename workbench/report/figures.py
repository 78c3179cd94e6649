"""What the report's figures share: matplotlib off-screen, saving a figure as a report
:class:`~workbench.report.Figure`, the SYNTHETIC tag of titles and captions, and the axis and
title texts of slip curves (SAE J670)."""

from __future__ import annotations

from pathlib import Path

from ..units import from_si
from . import Figure

#: axis label of each slip quantity of a :class:`~workbench.metrics.curves.SlipSweep`
SLIP_AXIS_LABEL = {"slip_angle_deg": "slip angle SA [deg]", "sr_loaded": "slip ratio SR (R_loaded)",
                   "sx_sae": "slip ratio S_X (R_e, SAE)"}


def pyplot():
    """matplotlib.pyplot on the off-screen Agg backend (imported here: matplotlib is heavy)."""
    import matplotlib  # heavy (about 1 s): only when a figure is drawn
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def save_figure(fig, out: Path, name: str, caption: str) -> Figure:
    """Save ``fig`` as ``out / name`` (110 dpi) and return it as a report figure."""
    fig.savefig(out / name, dpi=110)
    return Figure(path=name, caption=caption)


def synthetic_tag(synthetic: bool) -> str:
    """The prefix of a title or caption whose data are synthetic."""
    return "SYNTHETIC data: " if synthetic else ""


def load_text(load_N: float) -> str:
    """'150 lbf': a normal load in the lab's unit."""
    return f"{from_si(load_N, 'lbf'):.0f} lbf"


def condition_title(c) -> str:
    """'P = 10.0 psi, L = 150 lbf, IA = 0.0 deg' of a curve or condition (the lab's units)."""
    return f"P = {from_si(c.pressure_Pa, 'psi'):.1f} psi, L = {load_text(c.load_N)}, IA = {c.ia_deg:.1f} deg"
