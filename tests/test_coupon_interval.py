"""The cord-modulus interval with specimen scatter (issue 15).

Fast: the combination of per-specimen moduli against closed forms, and its coverage in a Monte
Carlo of the synthetic coupons' scatter (cord angles U(-2, +2) deg, whose stiffening is
quadratic: coupon/inverse.py's docstring). Heavy: the interval of the fit on the bundled
synthetic coupons and on datasets re-generated with other seeds covers the truth (3415 MPa),
where the residual-based interval does not.
"""

import numpy as np
import pytest
from scipy.stats import t

from workbench.coupon.inverse import combine_specimens

TRUTH = 3.415e9
GROUPS = ["TC0D"] * 3 + ["TC90D"] * 3


def test_one_group_equal_weights_is_the_student_interval():
    E = np.array([3.40e9, 3.45e9, 3.43e9])
    mean, se, nu = combine_specimens(E, np.ones(3), ["TC0D"] * 3)
    assert mean == pytest.approx(E.mean())
    assert se == pytest.approx(E.std(ddof=1) / np.sqrt(3))
    assert nu == pytest.approx(2.0)


def test_two_groups_welch_satterthwaite():
    E = np.array([3.40e9, 3.45e9, 3.43e9, 3.0e9, 3.9e9, 3.5e9])
    w = np.array([1.0, 2.0, 1.5, 0.1, 0.1, 0.2])
    mean, se, nu = combine_specimens(E, w, GROUPS)
    W = w.sum()
    a = np.array([np.sum(w[:3] ** 2) * np.var(E[:3], ddof=1),
                  np.sum(w[3:] ** 2) * np.var(E[3:], ddof=1)]) / W**2
    assert mean == pytest.approx(w @ E / W)
    assert se == pytest.approx(np.sqrt(a.sum()))
    assert nu == pytest.approx(a.sum() ** 2 / np.sum(a**2 / 2))
    assert 2.0 <= nu <= 4.0


def test_floor_and_too_few_specimens():
    E = np.array([3.42e9, 3.42e9, 3.42e9])
    _, se, _ = combine_specimens(E, np.ones(3), ["TC0D"] * 3, {"TC0D": 20e6})
    assert se == pytest.approx(20e6 / np.sqrt(3))
    _, se, nu = combine_specimens(E[:1], np.ones(1), ["TC0D"])
    assert np.isnan(se) and np.isnan(nu)


def test_coverage_under_the_declared_angle_scatter():
    """Three TC0D and three TC90D specimens whose E_i carry k_c d^2 (d ~ U(-2, 2) deg; k from
    the virtual tests: 18.4 and 59 MPa/deg^2) and noise; the correction b_c = k_c a^2 / 3 and
    the floor sigma_c = k_c a^2 sqrt(4/45) as fit_cord_modulus uses them. The interval must
    cover at least 95 % (it errs wide); without the floor it covers less."""
    rng = np.random.default_rng(15)
    a, k = 2.0, np.r_[[18.4e6] * 3, [59e6] * 3]
    w = np.r_[[1.0] * 3, [1e-5] * 3]
    floor = {"TC0D": 18.4e6 * a**2 * np.sqrt(4 / 45), "TC90D": 59e6 * a**2 * np.sqrt(4 / 45)}
    hits = {"floor": 0, "plain": 0}
    n = 3000
    for _ in range(n):
        d = rng.uniform(-a, a, 6)
        E = TRUTH + k * (d**2 - a**2 / 3) + rng.normal(0, np.r_[[2e6] * 3, [50e6] * 3])
        for name, fl in (("floor", floor), ("plain", None)):
            mean, se, nu = combine_specimens(E, w, GROUPS, fl)
            hits[name] += abs(mean - TRUTH) < t.ppf(0.975, nu) * se
    cover = {k: v / n for k, v in hits.items()}
    print(f"coverage of the 95 % interval: {cover}")
    assert cover["floor"] >= 0.95
    assert cover["plain"] < cover["floor"]


def _report(label, fit):
    lo, hi = fit.interval95_Pa()
    rlo, rhi = fit.interval95_residual_Pa()
    print(f"{label}: joint {fit.cord_modulus_Pa / 1e6:.1f} MPa, residual 95 % [{rlo / 1e6:.1f}, "
          f"{rhi / 1e6:.1f}]; specimens {fit.specimen_modulus_Pa / 1e6:.1f} +/- "
          f"{fit.specimen_stderr_Pa / 1e6:.1f} ({fit.specimen_dof:.1f} dof), 95 % "
          f"[{lo / 1e6:.1f}, {hi / 1e6:.1f}], angle bias TC0D {fit.angle_bias_Pa['TC0D'] / 1e6:.1f}")
    return lo, hi


@pytest.mark.heavy
def test_bundled_synthetic_coupons_interval_covers_truth(capsys):
    """`workbench coupon invert --json` on the bundled coupons (default mesh, the data's)."""
    import json

    from workbench.cli import main
    from workbench.coupon.inverse import read_curves

    assert {cv.angle_tolerance_deg for cv in read_curves("lab_data/hoosier_lc0/coupons")} == {2.0}
    assert main(["coupon", "invert", "--json"]) == 0
    E = json.loads(capsys.readouterr().out)["cord_modulus_Pa"]
    lo, hi = E["interval95"]
    print(f"bundled: joint {E['value'] / 1e6:.1f} MPa, residual 95 % "
          f"{[round(v / 1e6, 1) for v in E['interval95_residual']]}; specimens "
          f"{E['specimens_combined'] / 1e6:.1f} +/- {E['stderr'] / 1e6:.1f} ({E['dof']:.1f} dof), "
          f"95 % [{lo / 1e6:.1f}, {hi / 1e6:.1f}], angle bias {E['angle_bias']}")
    assert lo < TRUTH < hi
    rlo, rhi = E["interval95_residual"]
    assert not rlo < TRUTH < rhi          # the residual interval misses: why this exists
    assert E["angle_bias"]["TC0D"] > 0 and E["specimens_combined"] < E["value"]
    assert E["stderr"] > 3 * E["stderr_residual"]


@pytest.mark.heavy
@pytest.mark.parametrize("seed", [1, 2, 3, 6])
def test_regenerated_coupons_interval_covers_truth(seed, tmp_path):
    """Half mesh for speed (data and fit on the same mesh)."""
    from workbench.coupon.inverse import fit_cord_modulus, read_curves, read_models
    from workbench.synthetic.coupons import generate

    generate(tmp_path, seed=seed, refine=0.5, progress=False)
    models = {k: m.refined(0.5) for k, m in read_models("fe_models/coupons").items()}
    lo, hi = _report(f"seed {seed}", fit_cord_modulus(models, read_curves(tmp_path)))
    assert lo < TRUTH < hi


def test_a_subset_of_coupon_types_draws_the_specimens_of_the_full_set():
    """synthetic.coupons.draw_specimens for TC0D and TC90D alone (a KeyError before): the same
    specimens as the full draw, filtered."""
    from workbench.synthetic.coupons import SPECIMENS, draw_specimens

    full = draw_specimens(np.random.default_rng(5), {c: 1e-3 for c in SPECIMENS})
    part = draw_specimens(np.random.default_rng(5), {"TC0D": 1e-3, "TC90D": 1e-3})
    assert part == [s for s in full if s.coupon in ("TC0D", "TC90D")] and part
