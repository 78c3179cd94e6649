"""Shared test fixtures: paths to the public reference data beside the project."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

ROOT = Path(__file__).resolve().parents[1]
SHARED_DATA = ROOT.parent / "shared" / "data"
TRELOAR = SHARED_DATA / "treloar_1944"
TRELOAR_FILES = {"uniaxial": TRELOAR / "treloar1944_uniaxial_tension.csv",
                 "planar": TRELOAR / "treloar1944_pure_shear.csv",
                 "equibiaxial": TRELOAR / "treloar1944_equibiaxial_tension.csv"}

# The study's Yeoh parameters for the Hoosier tread rubber (table 4.1), Pa
HOOSIER_YEOH = {"C10": 0.566e6, "C20": -0.422e6, "C30": 0.229e6}


@pytest.fixture(scope="session")
def treloar_curves():
    """Treloar (1944) as StressStretch curves, read directly (independent of the readers)."""
    from workbench.io.tensile import StressStretch

    out = {}
    for mode, path in TRELOAR_FILES.items():
        d = pd.read_csv(path)
        out[mode] = StressStretch(mode, d["stretch"].to_numpy(), d["nominal_stress_MPa"].to_numpy() * 1e6,
                                  label=f"Treloar {mode}")
    return out


@pytest.fixture
def rng():
    return np.random.default_rng(12345)
