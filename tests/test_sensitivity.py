"""The sensitivity machinery on the Ishigami function (a = 7, b = 0.1), whose indices are
known in closed form (Ishigami & Homma 1990; Sobol' & Levitan 1999):

    f = sin x1 + a sin^2 x2 + b x3^4 sin x1,   x_i ~ U(-pi, pi)
    V = a^2/8 + b pi^4/5 + b^2 pi^8/18 + 1/2,  V1 = (1 + b pi^4/5)^2 / 2,  V2 = a^2/8,
    V13 = b^2 pi^8 (1/18 - 1/50),  S1 = (V1, V2, 0) / V,  ST = (V1 + V13, V2, V13) / V

plus a dummy input x4 that f ignores. Morris on SALib's 4-level grid (Delta = 2/3 of the unit
range) has closed forms too: every |EE_2| = a sin^2(pi/3) / Delta = 7.875, |EE_1| is
sin(pi/3) (1 + b x3^4) / Delta with x3^4 in {pi^4, (pi/3)^4} equally often (mean 7.70), |EE_3|
is b |sin x1| (pi^4 - (pi/3)^4) / Delta with sin x1 in {0, +-sin(pi/3)} (mean 6.25), EE_4 = 0.
"""

import math

import numpy as np
import pytest

from workbench.errors import InputError
from workbench.parallel import executor
from workbench.uncertainty.sensitivity import UncertainInput, lhs_band, morris, screen_with_sobol, sobol

A, B = 7.0, 0.1
PI = math.pi
V = A**2 / 8 + B * PI**4 / 5 + B**2 * PI**8 / 18 + 0.5
V1 = (1 + B * PI**4 / 5) ** 2 / 2
V13 = B**2 * PI**8 * (1 / 18 - 1 / 50)
S1_TRUE = np.array([V1, A**2 / 8, 0.0, 0.0]) / V
ST_TRUE = np.array([V1 + V13, A**2 / 8, V13, 0.0]) / V
INPUTS = [UncertainInput(f"x{i}", "uniform", (-PI, PI), "1", "Ishigami") for i in (1, 2, 3, 4)]


def ishigami(x: dict) -> float:
    return math.sin(x["x1"]) + A * math.sin(x["x2"]) ** 2 + B * x["x3"] ** 4 * math.sin(x["x1"])


def test_sobol_recovers_ishigami_indices_within_stated_confidence():
    res = sobol(ishigami, INPUTS, base_samples=2048, seed=15)
    print("S1", np.round(res.S1, 4), "+/-", np.round(res.S1_conf, 4), "true", np.round(S1_TRUE, 4))
    print("ST", np.round(res.ST, 4), "+/-", np.round(res.ST_conf, 4), "true", np.round(ST_TRUE, 4))
    assert res.runs == 2048 * (4 + 2)
    assert np.all(np.abs(res.S1 - S1_TRUE) <= res.S1_conf)
    assert np.all(np.abs(res.ST - ST_TRUE) <= res.ST_conf)
    assert np.all(res.S1_conf < 0.1) and np.all(res.ST_conf < 0.1)     # informative errors
    assert [r["input"] for r in res.ranking()] == ["x1", "x2", "x3", "x4"]


def test_morris_matches_grid_closed_forms_and_screens_out_the_dummy():
    res = morris(ishigami, INPUTS, trajectories=200, levels=4, seed=15)
    print("mu*", np.round(res.mu_star, 3), "+/-", np.round(res.mu_star_conf, 3), "sigma",
          np.round(res.sigma, 3))
    delta = 2 / 3
    s = math.sin(PI / 3)
    mu2 = A * s**2 / delta
    mu1 = s * (2 + B * (PI**4 + (PI / 3) ** 4)) / 2 / delta
    mu3 = B * s * (PI**4 - (PI / 3) ** 4) / 2 / delta
    assert res.runs == 200 * 5
    assert res.mu_star[1] == pytest.approx(mu2, rel=1e-9)      # every |EE_2| is the same
    assert abs(res.mu_star[0] - mu1) <= 2 * res.mu_star_conf[0]
    assert abs(res.mu_star[2] - mu3) <= 2 * res.mu_star_conf[2]
    assert res.mu_star[3] == 0.0 and res.sigma[3] == 0.0
    assert [r["input"] for r in res.ranking()][-1] == "x4"
    assert min(res.mu_star[:3]) > 5.0


def test_band_process_executor_and_merge():
    """An LHS band through two worker processes equals the serial one; Sobol on a subset (the
    rest held fixed: with x3 = 0, f = sin x1 + a sin^2 x2, so ST = (1/2, a^2/8) / V') merges
    into the Morris screen by name."""
    serial = lhs_band(ishigami, INPUTS, n=64, seed=3)
    with executor("local", workers=2) as ex:
        parallel = lhs_band(ishigami, INPUTS, n=64, seed=3, executor=ex)
    assert np.array_equal(serial.values, parallel.values)
    assert serial.p05 < serial.p50 < serial.p95
    # the band of f is within its range [-1 - b pi^4, 1 + a + b pi^4]
    assert -1 - B * PI**4 <= serial.p05 and serial.p95 <= 1 + A + B * PI**4
    screen = morris(ishigami, INPUTS, trajectories=4, seed=1)
    sub = sobol(ishigami, INPUTS[:2], base_samples=64, seed=1, fixed={"x3": 0.0, "x4": 0.0})
    both = screen_with_sobol(screen, sub)
    assert np.isnan(both.ST[2]) and both.ST[0] == sub.ST[0] and both.runs == screen.runs + sub.runs
    v = 0.5 + A**2 / 8
    assert np.all(np.abs(sub.ST - np.array([0.5, A**2 / 8]) / v) <= np.maximum(sub.ST_conf, 0.05))


def test_student_t_and_normal_inputs_map_quantiles():
    t_in = UncertainInput("E", "student_t", (3.4e9, 16e6, 2.0), "Pa", "coupons")
    n_in = UncertainInput("h", "normal", (1.0, 0.1), "m", "x")
    from scipy import stats

    assert t_in.value(0.5) == pytest.approx(3.4e9)
    assert t_in.value(1.0) == pytest.approx(stats.t.ppf(0.995, 2.0, 3.4e9, 16e6))
    assert n_in.value(0.0) == pytest.approx(stats.norm.ppf(0.005, 1.0, 0.1))
    with pytest.raises(InputError, match="spread"):
        UncertainInput("bad", "uniform", (2.0, 1.0), "m", "x")
    with pytest.raises(InputError, match="unknown"):
        UncertainInput("bad", "beta", (2.0, 1.0), "m", "x")


UNIT = [UncertainInput(f"u{i}", "uniform", (0.0, 1.0), "1", "test") for i in (1, 2)]


def _below_diagonal(x: dict) -> bool:
    return x["u1"] + x["u2"] <= 1.0


def test_band_under_a_joint_constraint_is_the_conditioned_distribution():
    """u1, u2 ~ U(0, 1) restricted to u1 + u2 <= 1: u1 then has the density 2 (1 - u1), so its
    5 / 50 / 95 % quantiles are 1 - sqrt(0.95), 1 - sqrt(0.5), 1 - sqrt(0.05); about half of
    the square is rejected and every run lies inside."""
    band = lhs_band(lambda x: x["u1"], UNIT, n=800, seed=4, feasible=_below_diagonal)
    assert band.runs == 800 and np.all(band.samples.sum(axis=1) <= 1.0)
    assert band.p05 == pytest.approx(1 - math.sqrt(0.95), abs=0.01)
    assert band.p50 == pytest.approx(1 - math.sqrt(0.5), abs=0.03)
    assert band.p95 == pytest.approx(1 - math.sqrt(0.05), abs=0.03)
    assert 0.35 < band.rejected / (band.rejected + band.runs) < 0.65
    with pytest.raises(InputError, match="joint constraint"):
        lhs_band(lambda x: x["u1"], UNIT, n=50, seed=4, oversample=1, feasible=_below_diagonal)


def test_morris_keeps_whole_feasible_trajectories_and_sobol_refuses_infeasible_points():
    seen = []

    def f(x):
        seen.append((x["u1"], x["u2"]))
        return 3.0 * x["u1"] + x["u2"]

    screen = morris(f, UNIT, trajectories=6, seed=2, feasible=_below_diagonal, oversample=8)
    assert screen.runs == 6 * 3 and len(seen) == 18 and all(a + b <= 1.0 for a, b in seen)
    assert screen.rejected > 0
    np.testing.assert_allclose(screen.mu_star, [3.0, 1.0], rtol=1e-9)     # linear: exact effects
    with pytest.raises(InputError, match="Sobol design"):
        sobol(f, UNIT, base_samples=16, seed=1, feasible=_below_diagonal)
    assert morris(f, UNIT, trajectories=3, seed=2).rejected == 0
