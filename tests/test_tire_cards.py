"""The tire model's cards (issue 11): fitted cards replace the model file's by the stated rule,
pinned cards stay, each region's origin is recorded, and the cards reach the FE body's per-cell
parameters; the same from the CLI (--rubber-card, --cord-card). The FE engine (issue 10): the
wedge inflated through SfePy's own terms equals the kernel's."""

import dataclasses
import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from workbench.cli import main
from workbench.errors import InputError
from workbench.materials.card import MaterialCard, write_card
from workbench.records import Provenance
from workbench.tire.mass import tire_mass
from workbench.tire.model import CORD, build_tire, read_tire_model

MODEL = Path(__file__).resolve().parents[1] / "fe_models" / "hoosier_lc0"
RUBBER_REGIONS = {"tread", "sidewall_top", "sidewall_middle"}
SHA = "ab" * 32


def fitted_rubber(scale=1.2):
    return MaterialCard("fit_yeoh", "yeoh", {"C10": 0.566e6 * scale, "C20": -0.422e6 * scale, "C30": 0.229e6 * scale},
                        density_kg_per_m3=1150.0, bulk_to_shear=500.0,
                        provenance=Provenance(parameters={"dataset": "x/tensile", "dataset_sha256": SHA,
                                                          "rule": "Yeoh, Drucker-stable"}))


def fitted_cord(E=4.0e9):
    # area and spacing unlike the model's: only E may enter the tire
    return MaterialCard("fit_cord", "rebar", {"E": E, "area_m2": 1.0e-7, "spacing_m": 1.0e-3},
                        provenance=Provenance(parameters={"dataset": "x/coupons", "dataset_sha256": SHA}))


@pytest.fixture(scope="module")
def published():
    return read_tire_model(MODEL)


def test_the_fitted_cards_reach_the_fe_bodys_cells(published):
    rubber, cord = fitted_rubber(), fitted_cord()
    tire = published.with_cards(rubber=rubber, cord=cord)
    fe = build_tire(tire, "wedge")
    body, mat = fe.model.body, fe.model._engine.mat
    for name in body.mesh.region_names:
        cells = body.mesh.region_cells(name)
        region = name.split("/")[0]
        if region in RUBBER_REGIONS:
            assert body.materials[name] is rubber
            # 1/K with K = (K/G) G0 = 500 x 2 C10 of the fitted card
            np.testing.assert_allclose(mat.inv_bulk_per_Pa[cells], 1 / (500.0 * 2 * 1.2 * 0.566e6), rtol=1e-12)
        else:
            assert body.materials[name] is published.cards[region]
            assert not mat.rubber[cells].any()
    # k = E A / (s t): the fitted E with the model's cord area and spacing, t half the 1.3 mm band
    k = 4.0e9 * 0.2826e-6 / (0.838e-3 * 0.65e-3)
    hosts = np.concatenate([body.mesh.region_cells(p.region) for p in body.plies])
    np.testing.assert_allclose(mat.cord_k_Pa[hosts], k, rtol=1e-12)
    assert np.count_nonzero(mat.cord_k_Pa) == len(hosts)
    # the origins: fitted from the dataset named by the card, model file elsewhere
    for region in RUBBER_REGIONS:
        o = tire.origins[region]
        assert (o.how, o.source, o.sha256) == ("fitted", "x/tensile", SHA) and "hyperelastic" in o.rule
    assert tire.origins["bead_filler"].how == "model file" and tire.origins["bead_filler"].source.endswith(
        "bead_filler.toml")
    assert tire.origins[CORD].how == "fitted" and "spacing 0.000838 m" in tire.origins[CORD].rule
    assert tire.provenance.parameters["cards"]["tread"]["sha256"] == SHA
    # the record's cards also give the mass: the fitted rubber density in the rubber regions
    m0, m1 = tire_mass(published), tire_mass(tire)
    for region in RUBBER_REGIONS:
        assert m1.parts[region] == pytest.approx(m0.parts[region] * 1150.0 / 1122.0, rel=1e-12)
    assert m1.parts["bead_coil"] == m0.parts["bead_coil"]


def test_pinned_cards_stay_and_say_from_where(tmp_path):
    model = tmp_path / "model"
    shutil.copytree(MODEL, model)
    toml = (model / "tire.toml").read_text().replace(
        "[reproduce]", '[pinned]\ntread = "table 4.1"\ncarcass_cord = "table 4.2"\n\n[reproduce]')
    (model / "tire.toml").write_text(toml)
    tire = read_tire_model(model)
    fitted = tire.with_cards(rubber=fitted_rubber(), cord=fitted_cord())
    assert fitted.cards["tread"] is tire.cards["tread"] and fitted.cards["sidewall_top"].name == "fit_yeoh"
    assert fitted.cord_card.parameters["E"] == 3415e6
    for key, source in (("tread", "table 4.1"), (CORD, "table 4.2")):
        o = fitted.origins[key]
        assert o.how == "pinned" and source in o.source and o.describe().startswith(tire.origins[key].card)
    (model / "tire.toml").write_text(toml.replace('tread = "table 4.1"', 'treads = "table 4.1"'))
    with pytest.raises(InputError, match=r"tire.toml: \[pinned\] treads: expected a region"):
        read_tire_model(model)


def test_wrong_kinds_of_card_are_refused(published):
    with pytest.raises(InputError, match="expected a hyperelastic card"):
        published.with_cards(rubber=fitted_cord())
    with pytest.raises(InputError, match="expected a rebar card"):
        published.with_cards(cord=fitted_rubber())


def test_cli_cards_from_files(tmp_path, capsys):
    rubber = write_card(dataclasses.replace(fitted_rubber(), density_kg_per_m3=1300.0), tmp_path / "rubber.toml")
    assert main(["tire", "mass", str(MODEL), "--rubber-card", str(rubber), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["densities_kg_per_m3"]["tread"] == 1300.0 and out["densities_kg_per_m3"]["bead_filler"] == 1122.0
    o = out["cards"]["sidewall_middle"]["origin"]
    assert o["how"] == "card file" and "fitted from x/tensile" in o["source"] and len(o["sha256"]) == 64
    assert out["cards"]["sidewall_middle"]["parameters"]["C10"] == pytest.approx(1.2 * 0.566e6)
    assert main(["tire", "mass", str(MODEL), "--cord-card", str(rubber)]) == 2
    err = capsys.readouterr().err.strip()
    assert "expected a rebar card" in err and len(err.splitlines()) == 1


def test_inflate_through_sfepy_equals_the_kernel(tmp_path, capsys):
    """The same wedge through both engines (measured: PHB difference 0.62604 % both, relative
    difference 2.6e-13; kernel 1.9 s, SfePy 5.0 s on 2.7 k DOFs)."""
    out = {}
    for engine in ("kernel", "sfepy"):
        assert main(["tire", "inflate", str(MODEL), "--kind", "wedge", "--engine", engine, "--json"]) == 0
        out[engine] = json.loads(capsys.readouterr().out)
        assert out[engine]["engine"] == engine
    k, s = out["kernel"], out["sfepy"]
    assert s["phb_max_rel_diff"] == pytest.approx(k["phb_max_rel_diff"], rel=1e-6)
    for key in ("r_m", "z_m"):
        np.testing.assert_allclose(s["midsurface"][key], k["midsurface"][key], rtol=1e-6, atol=1e-9)


@pytest.mark.heavy
def test_deflect_through_sfepy_equals_the_kernel(published):
    """The 3D load-deflection test on a coarse ring (14 k DOFs, 10 psi to 150 lbf) through both
    engines: measured spring rate 81.9044 N/mm in both (relative difference 2e-14), the same
    deflections; kernel 59 s, SfePy 146 s on 2 loaded cores."""
    from workbench.tire.deflect import deflect_case
    from workbench.units import parse_quantity

    coarse = {"contact_half_angle_rad": np.radians(20.0), "contact_element_angle_rad": np.radians(10.0),
              "coarse_element_angle_rad": np.radians(45.0),
              "columns": {"tread": 6, "sidewall_top": 4, "sidewall_middle": 3, "sidewall_root": 2, "bead": 2},
              "rows": {"carcass": 2, "filler": 1, "turnup": 2, "cover": 1}}
    pressure, load = parse_quantity("10 psi", "pressure"), parse_quantity("150 lbf", "force")
    k, s = (deflect_case(published, pressure, load, mesh_overrides=coarse, progress=False, engine=e)
            for e in ("kernel", "sfepy"))
    assert s.spring_rate_N_per_m == pytest.approx(k.spring_rate_N_per_m, rel=1e-6)
    np.testing.assert_allclose(s.deflection_m, k.deflection_m, rtol=1e-6, atol=1e-12)


def test_cli_rubber_card_by_dataset_id(capsys):
    """--rubber-card DATASET: the rubber stage's rule on that tensile dataset (the synthetic
    specimens: the study's Yeoh card x their mean scale factor 1.009)."""
    from workbench.catalogue.datasets import dataset_digest, find_dataset

    lab = MODEL.parents[1] / "lab_data"
    assert main(["tire", "mass", str(MODEL), "--rubber-card", "hoosier_lc0/tensile", "--json"]) == 0
    tread = json.loads(capsys.readouterr().out)["cards"]["tread"]
    assert tread["origin"]["how"] == "fitted" and tread["origin"]["source"] == "hoosier_lc0/tensile"
    assert tread["origin"]["sha256"] == dataset_digest(find_dataset("hoosier_lc0/tensile", lab))
    for k, v in {"C10": 0.566e6, "C20": -0.422e6, "C30": 0.229e6}.items():
        assert tread["parameters"][k] == pytest.approx(v, rel=0.04)
    assert main(["tire", "mass", str(MODEL), "--rubber-card", "hoosier_lc0/no_such"]) == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1


@pytest.mark.heavy
def test_cli_cord_card_by_dataset_id(capsys):
    """--cord-card DATASET: the coupon stage's inverse fit of that dataset (the synthetic coupons
    were made with E = 3415 MPa) enters the tire's cord card with the model's cord geometry.
    About a minute on 2 cores."""
    from workbench.catalogue.datasets import dataset_digest, find_dataset

    lab = MODEL.parents[1] / "lab_data"
    assert main(["tire", "mass", str(MODEL), "--cord-card", "hoosier_lc0/coupons", "--json"]) == 0
    cord = json.loads(capsys.readouterr().out)["cards"][CORD]
    assert cord["parameters"]["E"] == pytest.approx(3415e6, rel=0.03)
    assert (cord["parameters"]["area_m2"], cord["parameters"]["spacing_m"]) == (0.2826e-6, 0.838e-3)
    o = cord["origin"]
    assert (o["how"], o["source"]) == ("fitted", "hoosier_lc0/coupons")
    assert o["sha256"] == dataset_digest(find_dataset("hoosier_lc0/coupons", lab))
