"""The synthetic Hoosier sessions: the Yeoh fit of the stabilised curves recovers the generator's
parameters within the specimen scatter the generator put in (dataset.toml [truth])."""

import tomllib

import numpy as np
import pytest
from conftest import ROOT

from workbench.catalogue.datasets import find_dataset, tensile_sessions
from workbench.materials.cyclic import stable_curves
from workbench.materials.fit import fit_hyperelastic


@pytest.fixture(scope="module")
def hoosier():
    ds = find_dataset("hoosier_lc0/tensile", ROOT / "lab_data")
    meta = tomllib.loads((ROOT / "lab_data/hoosier_lc0/tensile/dataset.toml").read_text())
    return ds, meta, stable_curves(tensile_sessions(ds.root, mode="uniaxial"))


def test_yeoh_recovers_generator_within_scatter(hoosier):
    ds, meta, curves = hoosier
    assert ds.synthetic
    truth, files = meta["truth"], meta["files"]
    large = [c for c in curves if c.stretch.max() > 1.3]
    assert len(large) == 2 and all(c.stretch.max() > 1.6 for c in large)       # TR-3, TR-4 to 70 %
    fit = fit_hyperelastic("yeoh", large)
    scale = np.mean([f["scale_factor"] for f in files if f["max_strain"] > 0.3])
    for k in ("C10", "C20", "C30"):
        value = fit.values[k]
        # within the specimen-to-specimen scatter of the generator
        assert value / truth[f"{k}_Pa"] == pytest.approx(1.0, abs=2 * truth["specimen_scale_sd"]), k
        # and, given the two specimens' scale factors, within 1 %
        assert value / (truth[f"{k}_Pa"] * scale) == pytest.approx(1.0, abs=0.01), k
    assert fit.stable


def test_session_scatter_matches_generator(hoosier):
    from workbench.materials.cyclic import session_scatter

    _, meta, curves = hoosier
    small = [c for c in curves if c.stretch.max() < 1.15]
    assert len(small) == 4                                                        # TR-1/2, sessions 2 and 3
    s = session_scatter(small)
    # sessions of one specimen differ by the session scale (0.5 %) plus noise
    assert 0.0 < s.within_specimen_relative_sd < 3 * meta["truth"]["session_scale_sd"]
    large = session_scatter([c for c in curves if c.stretch.max() > 1.3])
    sf = [f["scale_factor"] for f in meta["files"] if f["max_strain"] > 0.3]
    # two specimens: SD of their means = |a - b| / sqrt(2), relative to the mean
    expected = abs(sf[0] - sf[1]) / np.sqrt(2) / np.mean(sf)
    assert large.between_specimen_relative_sd == pytest.approx(expected, rel=0.1)
