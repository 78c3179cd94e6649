"""Cyclic analysis on synthetic runs of known cycles, set and stable cycle; scatter; monotonic data."""

import dataclasses
import tomllib

import numpy as np
import pytest
from conftest import ROOT, TRELOAR_FILES

from workbench.catalogue.datasets import find_dataset, tensile_sessions
from workbench.errors import InputError
from workbench.io.tensile import StressStretch, TensileTest, read_tensile
from workbench.materials.cyclic import (CyclicAnalysis, analyse_cycles, remove_set, session_scatter,
                                        stable_curve, stable_curves, turning_points, zero_stress_strain)
from workbench.synthetic.tensile import yeoh_stress

LAB = ROOT / "lab_data"
TENSILE = LAB / "hoosier_lc0" / "tensile"
TRUTH = {f["path"]: f for f in tomllib.loads((TENSILE / "dataset.toml").read_text())["files"]}


@pytest.fixture(scope="module")
def analyses():
    ds = find_dataset("hoosier_lc0/tensile", LAB)
    return {f.path: analyse_cycles(read_tensile(ds.path(f), ds)) for f in ds.files}


def test_turning_points_ignore_noise_inside_the_band(rng):
    x = np.concatenate([np.linspace(0, 1, 101), np.linspace(1, 0, 101)[1:]] * 3)
    noisy = x + 0.01 * rng.standard_normal(x.size)
    tp = turning_points(noisy, band=0.05)
    assert len(tp) == 7                       # start, 3 peaks, 2 valleys, end
    np.testing.assert_allclose(x[tp], [0, 1, 0, 1, 0, 1, 0], atol=0.03)


def test_cycle_count_stable_cycle_and_hysteresis(analyses):
    for name, a in analyses.items():
        assert len(a.cycles) == 6, name
        assert a.stable_cycle == 4 and a.chosen_cycle == 6, (name, a.loading_differences)
        d = a.loading_differences
        assert d[1] > 0.02 and d[2] < 0.01, (name, d)        # 3 % then 0.3 % put in
        loops = [c.hysteresis_J_per_m3 for c in a.cycles]
        assert all(w > 0 for w in loops) and loops[0] == max(loops)   # first cycle dissipates most
        assert a.cycles[0].peak_stress_Pa > 1.04 * a.cycles[-1].peak_stress_Pa   # first-cycle softening


def test_permanent_set_recovered(analyses):
    for name, a in analyses.items():
        truth = TRUTH[name]
        tol = 0.1 if truth["max_strain"] < 0.2 else 0.02     # relative; noise-limited at 10 % strain
        assert a.permanent_set == pytest.approx(truth["permanent_set_last_cycle"], rel=tol), name
        assert a.cycles[0].set_at_unload_end == pytest.approx(truth["permanent_set_first_cycle"],
                                                              rel=1.5 * tol)
        assert abs(a.cycles[0].set_at_load_start) < 5e-4        # virgin specimen: no set yet


def test_stable_curve_is_the_set_free_yeoh_curve(analyses):
    for name, a in analyses.items():
        c = a.curve
        assert c.stretch.min() > 1.0 and c.stretch.max() == pytest.approx(
            (1 + TRUTH[name]["max_strain"]) / (1 + a.permanent_set), rel=1e-3)
        ratio = c.nominal_stress_Pa / (TRUTH[name]["scale_factor"] * yeoh_stress(c.stretch))
        assert np.median(ratio) == pytest.approx(1.0, abs=0.012), name
        top = c.stretch > 1 + 0.5 * (c.stretch.max() - 1)
        assert np.median(ratio[top]) == pytest.approx(1.0, abs=0.006), name


def test_remove_set_equations():
    lam, T = remove_set(np.array([0.02, 0.10]), np.array([0.0, 1e5]), 0.02)
    np.testing.assert_allclose(lam, [1.0, 1.10 / 1.02])        # eq. C.1
    np.testing.assert_allclose(T, [0.0, 1.02e5])               # eq. C.2


def test_zero_stress_strain_of_a_known_branch():
    e = np.linspace(0, 0.1, 201)
    T = np.where(e > 0.013, 3.4e6 * (e - 0.013) * (1 - 2 * (e - 0.013)), 0.0)
    assert zero_stress_strain(e, T, zero=0.02 * T.max()) == pytest.approx(0.013, abs=2e-5)


def _cycles(factors, e_max=0.5, n=100):
    """A clean run: cycle k loads along factors[k] x Yeoh, unloads at 0.7 x that, no set."""
    e, T = [], []
    up = np.linspace(0, e_max, n + 1)
    for k, f in enumerate(factors):
        load = f * yeoh_stress(1 + up)
        e += [up[1:] if k else up, up[-2::-1]]
        T += [load[1:] if k else load, 0.7 * load[-2::-1]]
    e, T = np.concatenate(e), np.concatenate(T)
    return TensileTest("C", "1", "uniaxial", None, e * 0.033, T * 12e-6, None, None, 0.033, 6e-3,
                       2e-3, float("nan"), True)


def test_stable_cycle_detection_and_tolerance():
    run = _cycles([1.2, 1.06, 1.01, 1.002, 1.0])
    a = analyse_cycles(run)
    assert a.stable_cycle == 4 and a.chosen_cycle == 5 and a.permanent_set == pytest.approx(0, abs=1e-4)
    np.testing.assert_allclose(a.loading_differences, [0.14 / 1.2, 0.05 / 1.06, 0.008 / 1.01, 0.002 / 1.002],
                               rtol=0.05)
    assert analyse_cycles(run, tolerance=0.06).stable_cycle == 3
    with pytest.raises(InputError, match="do not stabilise"):
        analyse_cycles(_cycles([1.3, 1.2, 1.1]))


def test_monotonic_files_are_their_own_curve():
    t = read_tensile(TRELOAR_FILES["uniaxial"], mode="uniaxial")
    c = stable_curve(t)
    np.testing.assert_array_equal(c.stretch, t.stretch)
    (only,) = stable_curves(tensile_sessions(TRELOAR_FILES["uniaxial"], mode="uniaxial"))
    np.testing.assert_array_equal(only.nominal_stress_Pa, t.nominal_stress_Pa)


def test_stable_curves_of_a_dataset_id_and_the_session_scatter():
    curves = stable_curves(tensile_sessions("hoosier_lc0/tensile", lab_data=LAB))
    assert [c.specimen for c in curves] == ["TR-1", "TR-2", "TR-1", "TR-2", "TR-3", "TR-4"]
    assert all(c.provenance.synthetic for c in curves)
    s = session_scatter(curves)
    assert s.stretch.max() == pytest.approx(min(c.stretch.max() for c in curves))
    # sessions of one specimen differ by 0.5 % (session factor) + noise; specimens by 2 % SD
    assert s.within_specimen_relative_sd < 0.015
    assert s.between_specimen_relative_sd > 2 * s.within_specimen_relative_sd
    scales = np.array([TRUTH[f"{c.specimen}_session{c.session}.csv"]["scale_factor"] for c in curves])
    assert s.mean_relative_sd == pytest.approx(np.std(scales, ddof=1) / np.mean(scales), rel=0.15)


def test_session_scatter_of_known_factors():
    lam = np.linspace(1.0, 1.5, 51)
    base = yeoh_stress(lam)
    curves = [StressStretch("uniaxial", lam, f * base, label=f"c{k}", specimen=s, session=str(k))
              for k, (f, s) in enumerate([(0.98, "A"), (1.0, "A"), (1.02, "B")])]
    s = session_scatter(curves)
    np.testing.assert_allclose(s.relative_sd, 0.02, rtol=1e-9)
    np.testing.assert_allclose(s.mean_stress_Pa, np.interp(s.stretch, lam, base), rtol=1e-9)
    np.testing.assert_allclose(s.curve_deviation, [-0.02, 0.0, 0.02], atol=1e-12)
    assert s.within_specimen_relative_sd == pytest.approx(np.std([0.98, 1.0], ddof=1), rel=1e-9)
    with pytest.raises(InputError, match="different modes"):
        session_scatter([curves[0], dataclasses.replace(curves[1], mode="planar")])


def test_analysis_json_round_trip(analyses):
    a = analyses["TR-3_session4.csv"]
    b = CyclicAnalysis.from_json(a.to_json())
    assert b.cycles[2] == a.cycles[2] and b.stable_cycle == a.stable_cycle
    np.testing.assert_allclose(b.curve.nominal_stress_Pa, a.curve.nominal_stress_Pa)
