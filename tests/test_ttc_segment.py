"""Segmentation of synthetic runs: every condition, both directions, and the truth of the
generator's Magic Formula recovered from the direction-averaged curves (within 2 %)."""

import numpy as np
import pytest

from workbench.io.ttc import read_ttc
from workbench.metrics.slip import cornering_stiffness_N_per_deg, longitudinal_stiffness_N, peak_mu
from workbench.synthetic.ttc import SyntheticRunSpec, generate_run, write_dat, write_mat
from workbench.units import parse_quantity
from workbench.validation.magic_formula import sae_fx, sae_fy
from workbench.validation.segment import all_curves, segment_run

PSI = parse_quantity("1 psi", "pressure")
CORNERING = SyntheticRunSpec(pressures_Pa=(10 * PSI, 12 * PSI), ia_deg=(0.0, 2.0), seed=11)
DRIVE = SyntheticRunSpec.drive_brake(loads_N=(444.8, 667.2, 889.6), seed=12)


@pytest.fixture(scope="module")
def cornering(tmp_path_factory):
    gen = generate_run(CORNERING)
    run = read_ttc(write_dat(gen, tmp_path_factory.mktemp("seg") / "cornering.dat", "USCS"))
    seg = segment_run(run)
    return gen, run, seg, all_curves(run, seg)


@pytest.fixture(scope="module")
def drive(tmp_path_factory):
    gen = generate_run(DRIVE)
    run = read_ttc(write_mat(gen, tmp_path_factory.mktemp("seg") / "drive.mat", "SI"))
    seg = segment_run(run)
    return gen, run, seg, all_curves(run, seg, slip="sx_sae")


def _match(found, truth):
    return [c for c in found if abs(c.pressure_Pa - truth["pressure_Pa"]) < 500
            and abs(c.load_N - truth["load_N"]) < 10 and abs(c.ia_deg - truth["ia_deg"]) < 0.1]


@pytest.mark.parametrize("which", ["cornering", "drive"])
def test_every_condition_found_once(which, request):
    gen, run, seg, _ = request.getfixturevalue(which)
    assert len(seg.conditions) == len(gen.conditions) == (8 if which == "cornering" else 3)
    for truth in gen.conditions:
        (c,) = _match(seg.conditions, truth)
        assert c.n_up >= 1 and c.n_down >= 1
    assert seg.test == ("cornering" if which == "cornering" else "drive-brake")
    # warm-up (speed ramp, sweeps under a ramping load) dropped: nothing before its end is used
    assert gen.spec.warmup_s <= seg.warmup_end_s < gen.spec.warmup_s + gen.spec.ramp_s + 1
    t = run["elapsed_time_s"]
    assert np.all(seg.sample_sweep[t < gen.spec.warmup_s] == -1)


def test_sweep_directions_and_hysteresis(cornering):
    gen, run, seg, curves = cornering
    for s in seg.sweeps:
        assert (s.slip_end > s.slip_start) == (s.direction == "up")
    spec = gen.spec
    for (c, d), truth in zip(curves, gen.conditions):
        c_true = _cornering_truth(gen, truth)
        # the up sweep lags by the hysteresis: Fy_up(0) - Fy_down(0) = 2 delta C_alpha
        gap = np.interp(0, d["up"].slip, d["up"].force_N) - np.interp(0, d["down"].slip, d["down"].force_N)
        assert gap == pytest.approx(2 * spec.hysteresis * c_true, rel=0.15)
        assert d["study"].direction == "study" and np.array_equal(d["study"].force_N, d["up"].force_N)


def _cornering_truth(gen, t):
    p, h = gen.tire.values(), 1e-3
    f = lambda a: sae_fy(p, gen.tire.fittyp, t["load_N"], a, t["ia_deg"], t["pressure_Pa"])  # noqa: E731
    return -(f(h) - f(-h)) / (2 * h)


def test_cornering_stiffness_and_peak_mu_within_2_percent(cornering):
    gen, _, _, curves = cornering
    p = gen.tire.values()
    for (c, d), t in zip(curves, gen.conditions):
        mean = d["mean"]
        assert cornering_stiffness_N_per_deg(mean) == pytest.approx(_cornering_truth(gen, t), rel=0.02)
        x = np.linspace(mean.slip.min(), mean.slip.max(), 2001)
        mu = np.max(np.abs(sae_fy(p, 61, t["load_N"], x, t["ia_deg"], t["pressure_Pa"]))) / t["load_N"]
        assert peak_mu(mean) == pytest.approx(mu, rel=0.02)
        assert 2.3 < mu < 2.8


def test_drive_brake_peak_mu_and_stiffness(drive):
    gen, _, _, curves = drive
    p = gen.tire.values()
    for (c, d), t in zip(curves, gen.conditions):
        mean = d["mean"]
        assert mean.slip_quantity == "sx_sae"
        x = np.linspace(mean.slip.min(), mean.slip.max(), 2001)
        fx = sae_fx(p, 61, t["load_N"], x, 0.0, t["pressure_Pa"])
        assert peak_mu(mean) == pytest.approx(np.max(np.abs(fx)) / t["load_N"], rel=0.02)
        h = 1e-5
        k_true = (sae_fx(p, 61, t["load_N"], h, 0, t["pressure_Pa"]) - sae_fx(p, 61, t["load_N"], -h, 0, t["pressure_Pa"])) / (2 * h)
        assert longitudinal_stiffness_N(mean) == pytest.approx(k_true, rel=0.03)


def test_iso_w_read_gives_the_same_sae_curves(cornering, tmp_path):
    gen, run, seg, curves = cornering
    iso = read_ttc(run.path, axes="iso-w")
    iso_curves = all_curves(iso)
    for (_, a), (_, b) in zip(curves, iso_curves):
        for k in ("up", "down", "mean"):
            assert np.allclose(a[k].slip, b[k].slip) and np.allclose(a[k].force_N, b[k].force_N)


def test_nominal_levels_and_explicit_warmup(cornering):
    gen, run, _, _ = cornering
    seg = segment_run(run, warmup_s=40.0, nominal={"load_N": [667.2, 889.6]})
    assert seg.warmup_end_s == 40.0
    assert all(c.blocks_s[0][0] >= 40.0 for c in seg.conditions)
    # the first condition (held 22-40.4 s) falls inside a 40 s warm-up: the other 7 remain
    assert len(seg.conditions) == 7
    assert not _match(seg.conditions, gen.conditions[0])
    assert {round(c.load_N, -1) for c in seg.conditions} == {670.0, 890.0}


def test_sx_curves_need_sl_and_split_at_sr_zero(drive, tmp_path):
    """The study's single drive/brake curve: the up sweep below SR = 0, the down sweep above."""
    import dataclasses

    from workbench.errors import InputError
    from workbench.validation.segment import condition_curves
    gen, run, seg, curves = drive
    for c, d in curves:
        split = c.sx_per_sr - 1                              # SR = 0 on the S_X axis
        st = d["study"]
        assert np.all(np.isin(st.force_N[st.slip < split], d["up"].force_N))
        assert np.all(np.isin(st.force_N[st.slip >= split], d["down"].force_N))
    no_sl = dataclasses.replace(run, channels={k: v for k, v in run.channels.items() if k != "sx_sae"})
    with pytest.raises(InputError, match=r"\[SL\]"):
        condition_curves(no_sl, seg, seg.conditions[0], slip="sx_sae")
