"""MF fit of synthetic flat-track data: reproduces the generator's curves within 2 % RMS."""

import numpy as np
import pytest

from workbench.errors import InputError
from workbench.io.ttc import read_ttc
from workbench.synthetic.ttc import SyntheticRunSpec, generate_run, write_dat
from workbench.units import parse_quantity
from workbench.validation.magic_formula import sae_fx, sae_fy, sae_mz
from workbench.validation.mf_fit import fit_magic_formula, model_curve
from workbench.validation.segment import all_curves
from workbench.validation.tir import read_tir
from workbench.validation.tir_writer import write_tir

PSI = parse_quantity("1 psi", "pressure")


@pytest.fixture(scope="module")
def fitted(tmp_path_factory):
    d = tmp_path_factory.mktemp("fit")
    corner = generate_run(SyntheticRunSpec(pressures_Pa=(10 * PSI, 12 * PSI), ia_deg=(0.0, 2.0), seed=21))
    drive = generate_run(SyntheticRunSpec.drive_brake(seed=22))
    curves = []
    for gen, name, slip in ((corner, "c.dat", None), (drive, "d.dat", "sx_sae")):
        run = read_ttc(write_dat(gen, d / name, "USCS"))
        curves += [dd["mean"] for _, dd in all_curves(run, slip=slip)]
    fit = fit_magic_formula(curves, fnomin_N=800.0, nompres_Pa=10 * PSI)
    return corner, curves, fit, d


def _rms_rel(model, truth):
    return np.sqrt(np.mean((model - truth) ** 2)) / np.max(np.abs(truth))


def test_fit_reproduces_generator_within_2_percent(fitted):
    gen, curves, fit, _ = fitted
    truth, got = gen.tire.values(), fit.parameters.values()
    for c in curves:
        x = np.linspace(c.slip.min(), c.slip.max(), 201)
        args = (c.load_N, x, c.ia_deg, c.pressure_Pa)
        if c.test == "cornering":
            assert _rms_rel(sae_fy(got, 61, *args), sae_fy(truth, 61, *args)) < 0.02
            assert _rms_rel(sae_mz(got, 61, *args), sae_mz(truth, 61, *args)) < 0.02
        else:
            assert _rms_rel(sae_fx(got, 61, *args), sae_fx(truth, 61, *args)) < 0.02
    assert fit.worst_rms_relative() < 0.02
    assert fit.admissible and all(v <= 0 for v in fit.constraints.values())
    assert fit.parameters.provenance.synthetic


def test_usual_order_and_data_driven_stages(fitted):
    _, _, fit, _ = fitted
    names = [(s.force, s.stage) for s in fit.stages]
    assert names == [("fy", "shape"), ("fy", "load"), ("fy", "camber"), ("fy", "camber x load"),
                     ("fy", "pressure"), ("fy", "all"), ("mz", "shape"), ("mz", "load"),
                     ("mz", "camber"), ("mz", "camber x load"), ("mz", "pressure"), ("mz", "all"),
                     ("fx", "shape"), ("fx", "load"), ("fx", "all")]   # one pressure, IA in Fx data
    fx_all = fit.stages[-1]
    assert "PPX1" not in fx_all.varied and "PKX3" not in fx_all.varied   # 1 pressure, 2 loads
    assert all(s.success for s in fit.stages)


def test_tir_of_the_fit_reevaluates_identically(fitted):
    _, curves, fit, d = fitted
    back = read_tir(write_tir(fit.parameters, d / "fit.tir"))
    for c in curves:
        a, b = model_curve(fit.parameters, c), model_curve(back, c)
        assert np.array_equal(a.force_N, b.force_N) and np.array_equal(a.mz_Nm, b.mz_Nm)
    assert "SYNTHETIC" in (d / "fit.tir").read_text()


def test_drive_brake_fit_needs_sae_slip(fitted):
    gen, curves, _, d = fitted
    run = read_ttc(write_dat(generate_run(SyntheticRunSpec.drive_brake(seed=5)), d / "sr.dat", "SI"))
    sr_curves = [dd["mean"] for _, dd in all_curves(run)]
    with pytest.raises(InputError, match="sx_sae"):
        fit_magic_formula(sr_curves)


def test_model_curve_on_the_machines_slip_ratio(fitted):
    from workbench.validation.segment import segment_run
    _, curves, fit, d = fitted
    run = read_ttc(d / "d.dat")
    seg = segment_run(run)
    for (c, dd), (_, dx) in zip(all_curves(run, seg), all_curves(run, seg, slip="sx_sae")):
        on_sr = model_curve(fit.parameters, dd["mean"], sx_per_sr=c.sx_per_sr)
        on_sx = model_curve(fit.parameters, dx["mean"], slip=(1 + dd["mean"].slip) * c.sx_per_sr - 1)
        assert np.allclose(on_sr.force_N, on_sx.force_N)
        assert c.sx_per_sr == pytest.approx((0.2286 - c.load_N / 3e5) / (0.2286 - c.load_N / 1e5), rel=1e-3)
        with pytest.raises(InputError, match="sx_per_sr"):
            model_curve(fit.parameters, dd["mean"])


def test_full_ttc_matrix(tmp_path):
    """A Round-style cornering matrix (4 pressures x 5 loads x 3 IA = 60 conditions): every
    dependence of the staged fit is exercised and the truth is met within 2 % (about 8 s)."""
    from workbench.validation.flat_track import analyse_files

    spec = SyntheticRunSpec(pressures_Pa=tuple(p * PSI for p in (8, 10, 12, 14)),
                            loads_N=(222.0, 445.0, 667.0, 890.0, 1112.0), ia_deg=(0.0, 2.0, 4.0), seed=5)
    gen = generate_run(spec)
    ft = analyse_files([write_dat(gen, tmp_path / "matrix.dat", "SI")], fnomin_N=800.0, nompres_Pa=10 * PSI)
    assert len(ft.runs[0].segmentation.conditions) == 60
    stages = {(s.force, s.stage) for s in ft.fit.stages}
    assert {("fy", "pressure squared"), ("mz", "load squared"), ("mz", "camber x load")} <= stages
    truth, got = gen.tire.values(), ft.fit.parameters.values()
    for c in ft.runs[0].fit_curves:
        x = np.linspace(c.slip.min(), c.slip.max(), 201)
        args = (c.load_N, x, c.ia_deg, c.pressure_Pa)
        assert _rms_rel(sae_fy(got, 61, *args), sae_fy(truth, 61, *args)) < 0.02
        assert _rms_rel(sae_mz(got, 61, *args), sae_mz(truth, 61, *args)) < 0.02
    assert ft.fit.admissible
    assert ft.unloaded_radius_m == pytest.approx(0.2286, rel=1e-3)
    assert ft.vertical_stiffness_N_per_m == pytest.approx(1e5, rel=0.01)


def test_fit_record_round_trips_json(fitted):
    from workbench.validation.mf_fit import MFFit
    _, _, fit, _ = fitted
    back = MFFit.from_json(fit.to_json())
    assert back.parameters.coefficients == fit.parameters.coefficients
    assert back.constraints == fit.constraints and back.operating_range == fit.operating_range
    assert [s.stage for s in back.stages] == [s.stage for s in fit.stages]
