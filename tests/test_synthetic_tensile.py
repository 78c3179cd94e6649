"""Synthetic Hoosier tensile sessions: byte-identical regeneration, labelled truth, behaviour."""

import tomllib

import numpy as np
import pytest
from conftest import HOOSIER_YEOH, ROOT

from workbench.catalogue.datasets import find_dataset
from workbench.catalogue.ingest import check_dataset
from workbench.errors import InputError
from workbench.materials.cyclic import remove_set
from workbench.synthetic.tensile import (CYCLES, SAMPLES_PER_BRANCH, YEOH_PA, crosshead_strain, generate,
                                         main, nominal_stress, plan, yeoh_stress)

TENSILE = ROOT / "lab_data" / "hoosier_lc0" / "tensile"


def test_regeneration_is_byte_identical(tmp_path, capsys):
    assert main([str(tmp_path)]) == 0
    written = sorted(p.name for p in tmp_path.iterdir())
    assert written == sorted(p.name for p in TENSILE.iterdir())
    for name in written:
        assert (tmp_path / name).read_bytes() == (TENSILE / name).read_bytes(), name


def test_refuses_to_overwrite_a_different_file(tmp_path):
    generate(tmp_path)
    (tmp_path / "TR-1_session2.csv").write_text("changed\n")
    with pytest.raises(InputError, match="not overwritten"):
        generate(tmp_path)
    assert (tmp_path / "TR-1_session2.csv").read_text() == "changed\n"


def test_dataset_is_labelled_and_checks():
    ds = find_dataset("hoosier_lc0/tensile", ROOT / "lab_data")
    assert ds.synthetic and "seed" in ds.source and ds.format == "tensile"
    assert all(c.hash_ok and c.parsed for c in check_dataset(ds))
    runs = {(f.attributes["specimen"], f.attributes["session"]): f.attributes["max_strain"] for f in ds.files}
    assert runs == {("TR-1", "2"): 0.1, ("TR-2", "2"): 0.1, ("TR-1", "3"): 0.1, ("TR-2", "3"): 0.1,
                    ("TR-3", "4"): 0.7, ("TR-4", "4"): 0.7}
    truth = ds.extra["truth"]
    assert {k: truth[f"{k}_Pa"] for k in YEOH_PA} == HOOSIER_YEOH
    assert truth["specimen_scale_sd"] == 0.02
    scales = [f.attributes["scale_factor"] for f in ds.files]
    assert truth["mean_scale_factor"] == pytest.approx(np.mean(scales))


def test_stable_loading_is_scaled_yeoh_and_unloading_lies_below():
    for run in plan():
        _, e = crosshead_strain(run)
        T = nominal_stress(run, e)
        n = 2 * SAMPLES_PER_BRANCH
        last = slice((CYCLES - 1) * n, (CYCLES - 1) * n + SAMPLES_PER_BRANCH + 1)
        s = run.set_before(CYCLES)
        lam, Tf = remove_set(e[last], T[last], s)
        on = lam > 1
        np.testing.assert_allclose(Tf[on], run.scale * yeoh_stress(lam[on]), rtol=1e-5)
        for k in range(CYCLES):                 # hysteresis: unloading below loading at equal strain
            up = T[k * n:k * n + SAMPLES_PER_BRANCH + 1]
            down = T[k * n + SAMPLES_PER_BRANCH:(k + 1) * n + 1][::-1]
            assert np.all(down[1:-1] <= up[1:-1] + 1e-9) and np.any(down < 0.9 * up)
        first = T[:SAMPLES_PER_BRANCH + 1]
        assert first[-1] == pytest.approx(run.scale * run.softening(1) * yeoh_stress(1 + run.max_strain))


def test_truth_parameters_in_the_toml_match_the_generator():
    files = tomllib.loads((TENSILE / "dataset.toml").read_text())["files"]
    for f, run in zip(files, plan()):
        assert f["scale_factor"] == run.scale and f["permanent_set_last_cycle"] == run.set_before(CYCLES)
    scales = np.array([r.scale for r in plan()])
    assert 0.9 < scales.min() and scales.max() < 1.1
