"""Tire-level uncertainty plumbing (issue 15): the declared ranges of uncertainty.toml, the
perturbed model, the measured inputs' distributions, and `workbench tire sensitivity --json`
with a cheap stand-in for the FE spring rate (the real FE band costs about an hour)."""

import dataclasses
import json
import types

import numpy as np
import pytest
from scipy import stats

from workbench.cli import main
from workbench.commands import sensitivity as sensitivity_command
from workbench.tire.model import read_tire_model, tire_mesh
from workbench.tire.section import crown_of
from workbench.uncertainty import tire as ut
from workbench.uncertainty.sensitivity import UncertainInput
from workbench.units import parse_quantity, to_si

MODEL = "fe_models/hoosier_lc0"
PSI = parse_quantity("1 psi", "pressure")
LBF = parse_quantity("1 lbf", "force")


@pytest.fixture(scope="module")
def tire():
    return read_tire_model(MODEL)


def test_every_declared_range_holds_the_model_value(tire):
    inputs = ut.estimate_inputs(tire)
    names = [i.name for i in inputs]
    assert len(names) == len(set(names)) == 13
    assert {"thickness.crown", "carcass.turnup_end_fraction", "bead.filler_apex_height",
            "dimensions.rim_flange_height", "thickness.shoulder_taper"} <= set(names)
    crown = inputs[names.index("thickness.crown")]
    assert crown.parameters == pytest.approx((4.4e-3, 5.0e-3)) and crown.unit == "m"
    assert crown.parameters[0] < tire.estimates.crown_thickness_m < crown.parameters[1]
    flange = inputs[names.index("dimensions.rim_flange_height")]
    assert flange.parameters == pytest.approx((to_si(0.4, "in"), to_si(0.6, "in")))
    assert all(i.source for i in inputs)


def test_perturbed_model_changes_exactly_what_it_is_given(tire):
    values = {"thickness.crown": 4.9e-3, "carcass.turnup_end_fraction": 0.45,
              "dimensions.rim_flange_height": 0.015, "cord_modulus": 3.3e9}
    p = ut.perturbed(tire, values)
    assert p.estimates.crown_thickness_m == pytest.approx(4.9e-3, rel=1e-12)
    assert p.estimates.turnup_end_fraction == pytest.approx(0.45)
    assert p.mesh_spec.rim_flange_height_m == pytest.approx(0.015)
    assert p.cord_card.parameters["E"] == 3.3e9
    assert p.cord_card.parameters["area_m2"] == tire.cord_card.parameters["area_m2"]
    same = {f.name for f in dataclasses.fields(tire.estimates)} - {"crown_thickness_m",
                                                                  "turnup_end_fraction"}
    assert all(getattr(p.estimates, f) == getattr(tire.estimates, f) for f in same)
    assert tire.estimates.crown_thickness_m == pytest.approx(4.7e-3)     # the input record kept


def _yeoh_fit():
    se = {"C10": 2.6e3, "C20": 7.1e3, "C30": 5.4e3}
    return types.SimpleNamespace(
        model="yeoh", parameters={k: types.SimpleNamespace(value=0.0, stderr=v) for k, v in se.items()},
        correlations={"C10:C20": -0.83, "C10:C30": 0.68, "C20:C30": -0.96})


def test_rubber_components_reproduce_the_fit_covariance(tire):
    fit = _yeoh_fit()
    inputs, L = ut.rubber_inputs(fit)
    se = np.array([2.6e3, 7.1e3, 5.4e3])
    rho = np.array([[1, -0.83, 0.68], [-0.83, 1, -0.96], [0.68, -0.96, 1]])
    assert np.allclose(L @ L.T, rho * np.outer(se, se))
    assert [i.name for i in inputs] == ["rubber_pc1", "rubber_pc2", "rubber_pc3"]
    z = np.array([1.0, -0.5, 2.0])
    p = ut.perturbed(tire, dict(zip(("rubber_pc1", "rubber_pc2", "rubber_pc3"), z)), L)
    before = next(c for c in tire.cards.values() if c.is_hyperelastic).parameters
    after = p.cards["tread"].parameters
    assert np.allclose([after[k] - before[k] for k in ("C10", "C20", "C30")], L @ z)


def test_cord_modulus_input_is_the_specimen_interval():
    fit = types.SimpleNamespace(specimen_modulus_Pa=3.445e9, specimen_stderr_Pa=16e6,
                                specimen_dof=2.0,
                                interval95_Pa=lambda: (3.445e9 - stats.t.ppf(0.975, 2) * 16e6,
                                                       3.445e9 + stats.t.ppf(0.975, 2) * 16e6))
    inp = ut.cord_modulus_input(fit)
    lo, hi = fit.interval95_Pa()
    u = (0.025 - 0.005) / 0.99     # the input's quantile map cuts 0.5 % tails
    assert inp.value(u) == pytest.approx(lo) and inp.value(1 - u) == pytest.approx(hi)
    with pytest.raises(Exception, match="honest spread"):
        ut.cord_modulus_input(types.SimpleNamespace(specimen_stderr_Pa=float("nan"), specimen_dof=2))


class CheapSpringRate:
    """Stand-in for the FE spring rate: k = k0 (t_crown / 4.7 mm)^2 (E / 3415 MPa)^0.2, plus a
    weak turn-up term; the crown thickness dominates by construction."""

    def __init__(self, tire, pressure_Pa, max_load_N, mesh_overrides=None, rubber_factor=None):
        self.k0 = 80e3 * pressure_Pa / (10 * PSI)

    def __call__(self, v):
        return (self.k0 * (v.get("thickness.crown", 4.7e-3) / 4.7e-3) ** 2
                * (v.get("cord_modulus", 3.415e9) / 3.415e9) ** 0.2
                * (1 + 0.01 * (v.get("carcass.turnup_end_fraction", 0.4) - 0.4)))


def test_tire_sensitivity_json_with_a_cheap_evaluator(monkeypatch, capsys):
    cord = UncertainInput("cord_modulus", "student_t", (3.445e9, 16e6, 2.0), "Pa", "coupons",
                          key="cord.E")
    monkeypatch.setitem(ut.OUTPUTS, "spring_rate", ("N/m", CheapSpringRate))
    monkeypatch.setattr(sensitivity_command, "measured_inputs", lambda model, progress=False: ([cord], None, {}))
    assert main(["tire", "sensitivity", MODEL, "--output", "spring_rate", "--pressure", "10psi",
                 "--trajectories", "3", "--band-runs", "16", "--serial", "--constraint", "none",
                 "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    k = 14
    assert out["output"] == "spring_rate" and out["unit"] == "N/m"
    assert out["runs"] == 3 * (k + 1) + 1 + 16
    b = out["band"]
    assert b["p05"] < b["p50"] < b["p95"]
    # the band lies inside the stand-in's range over the declared crown range
    assert 80e3 * (4.4 / 4.7) ** 2 * 0.99 < b["p05"] and b["p95"] < 80e3 * (5.0 / 4.7) ** 2 * 1.01
    assert out["nominal"] == pytest.approx(80e3, rel=1e-6)      # the model as defined
    ranking = out["ranking"]
    assert len(ranking) == k and ranking[0]["input"] == "thickness.crown"
    assert {r["input"] for r in ranking if r["mu_star"] == 0} == {
        r["input"] for r in ranking} - {"thickness.crown", "cord_modulus", "carcass.turnup_end_fraction"}
    assert all(set(r) >= {"input", "mu_star", "S1", "ST"} for r in ranking)
    assert out["wall_s"] > 0


@pytest.mark.heavy
def test_fe_spring_rate_of_a_perturbed_model(tire):
    """The real evaluator on a coarse 3D mesh to 150 lbf (about 75 s a run on a loaded
    2-core machine): the nominal spring rate near the sweep mesh's 80 N/mm at 10 psi, and a
    12 % lower cord modulus softens it (measured: 80.78 -> 78.92 N/mm, -2.3 %)."""
    fn = ut.SpringRateEvaluator(tire, 10 * PSI, 150 * LBF, mesh_overrides=ut.COARSE_MESH)
    nominal, soft = fn({}), fn({"cord_modulus": 3.0e9})
    print(f"coarse FE spring rate: {nominal / 1e3:.2f} N/mm, cord 3.0 GPa {soft / 1e3:.2f} N/mm")
    assert 60e3 < nominal < 100e3
    assert 0.005 < 1 - soft / nominal < 0.05


def test_corners_of_the_declared_ranges_build_a_section(tire):
    """Morris' grid reaches every range's ends: random corners of the declared box must give
    a section profile (blend radius above ~159 mm or a turn-up ending inside the filler do not)
    and a mesh whose bands fit in the wall (what SectionBuilds checks)."""
    inputs = ut.estimate_inputs(tire)
    names = [i.name for i in inputs]
    rng = np.random.default_rng(15)
    for _ in range(6):       # 30 of 30 random corners built a mesh (measured)
        u = rng.integers(0, 2, len(inputs))
        p = ut.perturbed(tire, {i.name: float(i.value(x)) for i, x in zip(inputs, u)})
        crown = inputs[names.index("thickness.crown")]
        assert p.estimates.crown_thickness_m == pytest.approx(crown.value(u[names.index("thickness.crown")]))
        tire_mesh(p, "wedge")


def test_every_end_of_every_declared_range_builds_a_section(tire):
    """Each range's two ends, alone, give a section whose profile fit follows its samples and
    whose bands fit in the wall (SectionBuilds). Before the generated heel was made monotone and
    the root's cover continuous at the filler apex, the bead cover's and the coil width's upper
    ends failed alone, and 13 of 30 random corners built; now 30 of 30 do (measured)."""
    ok = ut.SectionBuilds(tire)
    assert ok({})
    for i in ut.estimate_inputs(tire):
        for end in i.parameters:
            model = ut.perturbed(tire, {i.name: end})
            assert model.section.profile.max_residual_m < 0.7e-3, (i.name, end)
            tire_mesh(model, "wedge")           # what SectionBuilds checks
    thin = {"thickness.sidewall": 3.0e-3, "carcass.thickness": 1.4e-3,
            "carcass.turnup_thickness": 1.4e-3, "thickness.bead_cover": 2.0e-3}
    assert ok(thin)             # the corner whose cover once left the filler nothing
    assert not ok({"thickness.bead_cover": 3.0e-3, "thickness.sidewall": 2.0e-3,
                   "carcass.thickness": 1.8e-3})    # outside the box: still refused


def test_stray_keys_in_uncertainty_toml_are_refused(tire, tmp_path):
    (tmp_path / "uncertainty.toml").write_text('key = "thickness.crown"\nlow = "4.4 mm"\n')
    with pytest.raises(Exception, match="unknown key"):
        ut.estimate_inputs(dataclasses.replace(tire, model_dir=str(tmp_path)))


def test_estimates_follow_the_crown_they_apply_to(tire):
    """uncertainty.toml's shoulder range is the generated crown's, crown_drop's the slick's (the
    record's crown: with_crown sets it in the record's tables, the input record keeps its own);
    the model perturbed after with_crown keeps the slick crown."""
    flat = ut.with_crown(tire, "slick")
    generated = {i.name for i in ut.estimate_inputs(tire)}
    slick = {i.name for i in ut.estimate_inputs(flat)}
    assert "thickness.shoulder" in generated and "thickness.crown_drop" not in generated
    assert "thickness.crown_drop" in slick and "thickness.shoulder" not in slick
    assert generated - {"thickness.shoulder"} == slick - {"thickness.crown_drop"}
    assert crown_of(flat.tire_toml) == "slick" and crown_of(tire.tire_toml) == "generated"
    assert flat.estimates.crown_drop_m == pytest.approx(3e-3) and tire.estimates.crown_drop_m is None
    deeper = ut.perturbed(flat, {"thickness.crown_drop": 5e-3})
    assert deeper.estimates.crown_drop_m == pytest.approx(5e-3)
    assert ut.perturbed(flat, {"thickness.crown": 4.5e-3}).estimates.crown_drop_m == pytest.approx(3e-3)


@pytest.mark.heavy
def test_crown_study_on_the_coarse_mesh(tire):
    """Both crowns through the virtual load-deflection test (coarse 3D mesh to 400 lbf, about
    1 min): the slick's flat tread reaches the tread's width early, so its footprint is wider at
    every load, it carries the load at a higher shoulder pressure, and it is the stiffer."""
    from workbench.uncertainty.crown import crown_study

    study = crown_study(tire, 10 * PSI, 250 * LBF, ut.COARSE_MESH)
    gen, slick = study.cases
    print(study.summary())
    assert (gen.crown, slick.crown) == ("generated", "slick")
    assert slick.tread_drop_m < 4e-3 < 12e-3 < gen.tread_drop_m
    assert np.all(slick.half_width_m >= gen.half_width_m - 1e-3)
    assert slick.shoulder_pressure_Pa[-1] > gen.shoulder_pressure_Pa[-1]
    assert study.spring_rate_change() > 0.2
    assert 0.5 < gen.air_share[-1] < 1.5 and slick.mass_kg > gen.mass_kg
