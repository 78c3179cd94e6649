"""Coupon models, meshes, the synthetic raw-frame files and the CLI (fast: no long solves)."""

import json

import numpy as np
import pytest

from workbench.cli import main
from workbench.coupon.model import LOWER, RUBBER, UPPER, build_body, build_mesh, read_coupon
from workbench.errors import InputError
from workbench.fe.mesh import DogboneShape

MODELS = "fe_models/coupons"


def test_coupon_models_read_in_si():
    tc0d = read_coupon(f"{MODELS}/tc0d.toml")
    assert tc0d.thickness_m == pytest.approx(4.7e-3)
    assert tc0d.tread_thickness_m == pytest.approx(3.4e-3)
    assert tc0d.ply_angles_deg == (30.0, -30.0)
    assert tc0d.cord.parameters["E"] == pytest.approx(3.415e9)
    assert read_coupon(f"{MODELS}/tc45d.toml").ply_angles_deg == (15.0, 105.0)
    planar = read_coupon(f"{MODELS}/planar.toml")
    assert (planar.gauge_width_m, planar.grip_separation_m) == pytest.approx((0.168, 0.033))


def test_bad_coupon_model_is_one_line_error(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('[coupon]\nname = "x"\nshape = "disc"\nmaterials = {}\n')
    with pytest.raises(InputError, match="shape must be one of"):
        read_coupon(bad)
    assert main(["coupon", "simulate", str(bad)]) == 2


def test_dogbone_die_c_profile():
    shape = DogboneShape()
    assert shape.half_width(np.array([0.0, 0.0165]))[0] == pytest.approx(3e-3)
    assert shape.half_width(np.array([0.0165 + shape.fillet_length_m]))[0] == pytest.approx(12.5e-3)
    assert shape.fillet_length_m == pytest.approx(np.sqrt(25**2 - 15.5**2) * 1e-3)


def test_coupon_mesh_layers_regions_and_plies():
    model = read_coupon(f"{MODELS}/tc90d.toml")
    mesh = build_mesh(model)
    z = mesh.cell_centres_m()[:, 2]
    assert z[mesh.region_cells(LOWER)].max() < z[mesh.region_cells(UPPER)].min()
    assert z[mesh.region_cells(UPPER)].max() < z[mesh.region_cells(RUBBER)].min()
    assert mesh.nodes_m[:, 2].max() == pytest.approx(4.7e-3)
    assert np.ptp(mesh.nodes_m[:, 0]) == pytest.approx(0.080)
    # gauge width 6 mm at the centre, tabs 25 mm at the grips
    centre = np.isclose(mesh.nodes_m[:, 0], 0.0)
    assert np.ptp(mesh.nodes_m[centre, 1]) == pytest.approx(6e-3)
    assert np.ptp(mesh.nodes_m[mesh.nodes("xmax"), 1]) == pytest.approx(25e-3)
    body = build_body(model)
    angles = [np.degrees(np.arctan2(p.directions[1], p.directions[0])) for p in body.plies]
    assert angles == pytest.approx([60.0, -60.0])
    # the rebar stiffness per host volume, k = E A / (s t)
    assert body.plies[0].stiffness_Pa == pytest.approx(3.415e9 * 2.826e-7 / (8.38e-4 * 0.65e-3))


def test_synthetic_raw_frame_is_read_by_the_tensile_reader(tmp_path):
    from workbench.io.tensile import read_tensile
    from workbench.synthetic.coupons import Specimen, raw_frame_text

    model = read_coupon(f"{MODELS}/tc0d.toml")
    d = np.linspace(0, model.max_displacement_m, 9)
    f = 20.0 * (d / model.max_displacement_m) ** 1.5
    spec = Specimen("TC0D", "TC0D-1", 4.75e-3, 1.0)
    path = tmp_path / "TC0D-1.csv"
    path.write_text(raw_frame_text(spec, model, d, f, np.random.default_rng(1), 0.0))
    test = read_tensile(path)
    assert test.mode == "uniaxial" and test.synthetic
    assert test.thickness_m == pytest.approx(4.75e-3)
    assert test.extension_m[-1] == pytest.approx(model.max_displacement_m, abs=5e-6)
    assert test.force_N[-1] == pytest.approx(20.0, abs=0.1)


def test_card_outside_the_fe_family_is_refused():
    from workbench.errors import InputError
    from workbench.fe.body import rubber_coefficients
    from workbench.materials.card import MaterialCard

    card = MaterialCard(name="ab", model="arruda_boyce", parameters={"mu": 0.4e6, "lambda_m": 4.0})
    with pytest.raises(InputError, match="not usable by the FE"):
        rubber_coefficients(card)


def test_cli_simulate_json_shape(capsys, tmp_path):
    import meshio

    vtu = tmp_path / "tc90d.vtu"
    code = main(["coupon", "simulate", f"{MODELS}/tc90d.toml", "--refine", "0.3",
                 "--cord-modulus", "3.4GPa", "--vtu", str(vtu), "--json"])
    assert code == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) >= {"displacement_m", "force_N", "sensor_strain"}
    assert out["cord_modulus_Pa"] == pytest.approx(3.4e9)
    assert len(out["force_N"]) == len(out["displacement_m"]) == 9
    force = np.asarray(out["force_N"])
    assert force[0] == 0.0 and np.all(np.diff(force) > 0)
    assert set(out["sensor_strain"]) == {"x=-15mm", "x=0mm", "x=+15mm"}
    # symmetric coupon: the two outer sensors agree; the centre strains most
    s = out["sensor_strain"]
    assert s["x=-15mm"][-1] == pytest.approx(s["x=+15mm"][-1], rel=0.02)
    assert s["x=0mm"][-1] >= s["x=+15mm"][-1]
    # the final state in VTU: the moving grip displaced by the maximum displacement
    state = meshio.read(vtu)
    u = state.point_data["displacement_m"]
    assert u[:, 0].max() == pytest.approx(out["displacement_m"][-1])
    assert "green_strain" in state.cell_data


def test_cli_plot_reads_the_synthetic_dataset(capsys, tmp_path):
    out_png = tmp_path / "curves.png"
    code = main(["coupon", "plot", "--data", "lab_data/hoosier_lc0/coupons", "--out", str(out_png),
                 "--json"])
    assert code == 0
    out = json.loads(capsys.readouterr().out)
    assert out["curves"] == 10 and out_png.stat().st_size > 10_000


def test_synthetic_dataset_curves_are_labelled_and_ordered():
    from workbench.coupon.inverse import read_curves

    curves = read_curves("lab_data/hoosier_lc0/coupons")
    assert {c.coupon for c in curves} == {"TC0D", "TC90D", "TC45D", "planar"}
    assert all(c.synthetic for c in curves)
    peak = {c.coupon: c.force_N.max() for c in curves}
    # cords near the pull (+/-30 deg) stiffen the coupon far more than at +/-60 deg
    assert peak["TC0D"] > 5 * peak["TC90D"]
