"""The tire's vertical stiffness from its loaded radius against the load.

The loaded radius R_L falls with the normal load Fz along a straight line,
R_L = R0 - Fz / k_z, fitted by least squares: its intercept is the unloaded radius R0 and
k_z = -1 / slope the vertical stiffness (the ``.tir``'s UNLOADED_RADIUS and
[VERTICAL] VERTICAL_STIFFNESS). The same line serves the flat-track test's RL channel and the FE
tire's free-rolling loaded radii.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np


def loaded_radius_line(load_N: Sequence[float], loaded_radius_m: Sequence[float]) -> tuple[float, float]:
    """(R0 [m], k_z [N/m]) of R_L = R0 - Fz / k_z by least squares over the pairs
    (``load_N``, ``loaded_radius_m``); both NaN with fewer than two distinct loads."""
    load, radius = np.asarray(load_N, float), np.asarray(loaded_radius_m, float)
    if np.unique(load).size < 2:
        return float("nan"), float("nan")
    slope, intercept = np.polyfit(load, radius, 1)
    return float(intercept), float(-1.0 / slope)
