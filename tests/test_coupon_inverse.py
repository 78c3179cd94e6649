"""Inverse cord-modulus estimation on synthetic curves (heavy: about 15 virtual tests).

Truth: the study's cord modulus (3415 MPa). The test curves are virtual tests at the truth on a
coarse mesh with seeded load noise; the fit must recover E within 2 % at 1 % noise, and with
5 % noise the truth must lie inside the reported 95 % interval. The analytic dL/dE of the
virtual test must agree with a finite difference.
"""

import dataclasses

import numpy as np
import pytest

from workbench.coupon.inverse import CouponCurve, fit_cord_modulus, model_force
from workbench.coupon.model import read_coupon
from workbench.coupon.virtual import simulate

pytestmark = pytest.mark.heavy
REFINE = 0.5
TRUTH = 3.415e9


@pytest.fixture(scope="module")
def setup():
    models = {c: read_coupon(f"fe_models/coupons/{f}.toml").refined(REFINE)
              for c, f in (("TC0D", "tc0d"), ("TC90D", "tc90d"))}
    truth = {c: simulate(m, sensitivity=True) for c, m in models.items()}
    return models, truth


def _curves(truth, noise, seed):
    rng = np.random.default_rng(seed)
    out = []
    for c, res in truth.items():
        d = np.linspace(0, res.displacement_m[-1], 81)
        f = model_force(res, d)
        for k in range(3):
            out.append(CouponCurve(c, f"{c}-{k + 1}", d, f + rng.normal(0, noise * np.abs(f) + 0.02),
                                   synthetic=True))
    return out


def test_force_sensitivity_matches_finite_difference(setup):
    models, truth = setup
    res = truth["TC90D"]
    other = simulate(models["TC90D"], TRUTH * 1.02)
    fd = (other.force_N - res.force_N) / (0.02 * TRUTH)
    assert np.allclose(res.dforce_dmodulus_N_per_Pa[1:], fd[1:], rtol=0.03)


def test_modulus_recovered_within_2_percent(setup):
    models, truth = setup
    fit = fit_cord_modulus(models, _curves(truth, 0.01, seed=7))
    print(f"1 % noise: E = {fit.cord_modulus_Pa / 1e6:.1f} +/- {fit.cord_modulus_stderr_Pa / 1e6:.2f}"
          f" MPa (between curves +/- {fit.between_curve_stderr_Pa / 1e6:.2f}), "
          f"{fit.n_simulations} virtual tests, {fit.wall_s:.0f} s")
    assert abs(fit.cord_modulus_Pa / TRUTH - 1) < 0.02
    assert 0 < fit.cord_modulus_stderr_Pa < 0.02 * TRUTH
    assert len(fit.curve_fits) == 6
    # per-curve estimates scatter around the joint one by about the noise
    alone = np.array([f.modulus_estimate_Pa for f in fit.curve_fits])
    assert np.all(np.abs(alone / TRUTH - 1) < 0.1)
    assert 0 < fit.between_curve_stderr_Pa < 0.03 * TRUTH


def test_truth_inside_95_percent_interval_at_5_percent_noise(setup):
    models, truth = setup
    fit = fit_cord_modulus(models, _curves(truth, 0.05, seed=11))
    lo, hi = fit.interval95_Pa()
    print(f"5 % noise: E = {fit.cord_modulus_Pa / 1e6:.1f} MPa, 95 % [{lo / 1e6:.1f}, {hi / 1e6:.1f}]")
    assert lo < TRUTH < hi


def test_joint_fit_of_modulus_and_ply_thickness_reports_correlation():
    models = {c: read_coupon(f"fe_models/coupons/{f}.toml").refined(0.3)
              for c, f in (("TC0D", "tc0d"), ("TC90D", "tc90d"))}
    truth = {c: simulate(m) for c, m in models.items()}
    fit = fit_cord_modulus(models, _curves(truth, 0.01, seed=3), fit_ply_thickness=True)
    assert abs(fit.cord_modulus_Pa / TRUTH - 1) < 0.05
    assert abs(fit.ply_thickness_m / 0.65e-3 - 1) < 0.05
    assert np.isfinite(fit.ply_thickness_stderr_m)
    assert -1 <= fit.correlation["E_cord/t_ply"] <= 1


def test_virtual_tests_on_a_dask_cluster_give_the_serial_fit():
    """The inverse fit's independent virtual tests (both coupon types per evaluation, the
    specimens, the turned angles, the predictions) on a 2-worker LocalCluster: the serial
    result to round-off (issue 14)."""
    from workbench.coupon.inverse import predict
    from workbench.parallel import SweepOptions

    models = {c: read_coupon(f"fe_models/coupons/{f}.toml").refined(0.3)
              for c, f in (("TC0D", "tc0d"), ("TC90D", "tc90d"), ("TC45D", "tc45d"))}
    truth = {c: simulate(models[c], sensitivity=True) for c in ("TC0D", "TC90D")}
    curves = [dataclasses.replace(c, angle_tolerance_deg=2.0) for c in _curves(truth, 0.02, seed=3)]
    fits = {s: fit_cord_modulus(models, curves, sweep=SweepOptions(serial=s)) for s in (True, False)}
    a, b = fits[True], fits[False]
    assert b.cord_modulus_Pa == pytest.approx(a.cord_modulus_Pa, rel=1e-10)
    assert b.specimen_modulus_Pa == pytest.approx(a.specimen_modulus_Pa, rel=1e-10)
    assert b.specimen_stderr_Pa == pytest.approx(a.specimen_stderr_Pa, rel=1e-8)
    assert b.n_simulations == a.n_simulations
    p = {s: predict(models, a, curves, coupons=("TC45D",), sweep=SweepOptions(serial=s)) for s in (True, False)}
    np.testing.assert_allclose(p[False]["TC45D"].force_N, p[True]["TC45D"].force_N, rtol=1e-10)
