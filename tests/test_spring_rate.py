"""Spring rate by linear regression over the automatically chosen linear region (figure 5.5)."""

from pathlib import Path

import numpy as np
import pytest

from workbench.catalogue.datasets import load_dataset
from workbench.errors import InputError
from workbench.io.loaddeflection import LoadDeflectionTest, read_load_deflection_dataset
from workbench.metrics.spring_rate import spring_rate
from workbench.synthetic.load_deflection import loading_deflection, loading_load, make_runs, write_dataset
from workbench.units import to_si

IN, LBF = to_si(1.0, "in"), to_si(1.0, "lbf")
LBF_PER_IN = LBF / IN


def _test(d, f):
    peak = int(np.argmax(d))
    return LoadDeflectionTest(session="t", pressure_Pa=68947.6, control="displacement",
                              condition="quasi-static", speed_m_per_s=8.5e-5, deflection_m=d,
                              load_N=f, peak_index=peak)


def test_generator_spring_rates_recovered_within_2_percent(tmp_path):
    write_dataset(tmp_path)
    runs = read_load_deflection_dataset(load_dataset(tmp_path / "dataset.toml"))
    truth = make_runs()
    assert len(runs) == len(truth) == 12
    errors = []
    for run, true in zip(runs, truth):
        rate = spring_rate(run)
        errors.append(rate.rate_N_per_m / true.rate_N_per_m - 1)
        assert rate.r2 >= 0.995 and rate.method == "auto"
        assert rate.pressure_Pa == run.pressure_Pa
    assert np.max(np.abs(errors)) < 0.02
    at_10 = [spring_rate(r).rate_N_per_m / LBF_PER_IN for r in runs if abs(r.pressure_Pa - 68947.6) < 1]
    assert all(300 < k < 900 for k in at_10)                     # plausibility band at 10 psi


def test_committed_example_matches_the_generator():
    ds = load_dataset(Path(__file__).resolve().parents[1] / "lab_data" / "hoosier_lc0" / "load_deflection"
                      / "dataset.toml")
    for run, true in zip(read_load_deflection_dataset(ds), make_runs()):
        assert spring_rate(run).rate_N_per_m == pytest.approx(true.rate_N_per_m, rel=0.02)


def test_linear_region_excludes_the_transition_and_r2_alone_would_not():
    k, d_t = 560 * LBF_PER_IN, 0.08 * IN
    d = np.linspace(0, float(loading_deflection(250 * LBF, k, d_t)), 200)
    f = loading_load(d, k, d_t)
    test = _test(np.concatenate([d, d[-2::-1]]), np.concatenate([f, f[-2::-1]]))
    auto = spring_rate(test)
    assert auto.rate_N_per_m == pytest.approx(k, rel=3e-3)       # 2 % slope change: -0.2 % bias
    assert auto.deflection_range_m[0] > 0.5 * d_t
    r2_only = spring_rate(test, curvature_max=np.inf)
    assert r2_only.r2 >= 0.995 and r2_only.rate_N_per_m < 0.98 * k      # biased low by the transition
    fixed = spring_rate(test, load_range_N=(50 * LBF, 250 * LBF))
    assert fixed.method == "fixed" and fixed.rate_N_per_m == pytest.approx(k, rel=1e-9)


def test_no_linear_region_is_an_error():
    d = np.linspace(0, 0.01, 50)
    f = 1e7 * d**2
    with pytest.raises(InputError, match="no linear region"):
        spring_rate(_test(d, f))
