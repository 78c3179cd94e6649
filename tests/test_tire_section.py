"""The Hoosier LC0 section from fe_models/hoosier_lc0/tire.toml: generated profile, segments,
through-thickness bands, rebar cord angles."""

from pathlib import Path

import numpy as np
import pytest

from workbench.errors import InputError
from workbench.tire.generated import carcass_line
from workbench.tire.section import SEGMENTS, load_section

MODEL = Path(__file__).resolve().parents[1] / "fe_models" / "hoosier_lc0"
IN = 0.0254


@pytest.fixture(scope="module")
def section():
    return load_section(MODEL)


def test_generated_profile_has_the_tire_dimensions(section):
    outer = section.profile.outer.polyline(200)
    assert outer[:, 0].max() == pytest.approx(9.0 * IN, abs=0.1e-3)            # 18 in diameter
    assert outer[:, 1].max() == pytest.approx(4.25 * IN, abs=0.5e-3)           # 8.5 in section width
    heel = section.profile.outer.control_points_m[-4]
    assert heel[1] == pytest.approx(3.5 * IN, abs=0.5e-3)                       # bead at the 7 in rim
    assert section.profile.inner.control_points_m[-1, 0] == pytest.approx(5.0 * IN, abs=0.5e-3)
    assert section.profile.rms_residual_m < 0.2e-3
    assert section.provenance.synthetic                                        # generated, not measured


def test_phb_carcass_line_follows_netting_theory_above_the_blend(section):
    line, phb = carcass_line(section.estimates)
    assert phb.r_c_m == pytest.approx(section.crown_radius_m, rel=1e-3)
    assert phb.r_w_m < phb.r_c_m and phb.r_w_m > section.estimates.blend_radius_m
    assert np.allclose(line[:len(phb.r_m), 0], phb.r_m) and np.allclose(line[:len(phb.r_m), 1], phb.z_m)


def test_segments_are_ordered_and_where_the_estimates_put_them(section):
    b = section.segment_bounds_t
    assert b[0] == 0.0 and b[-1] == 1.0 and all(x < y for x, y in zip(b[:-1], b[1:]))
    _, outer_edge = section.lines([b[1]])
    assert outer_edge[0, 1] == pytest.approx(3.0 * IN, abs=0.1e-3)             # tread edge: 6 in
    inner_tu, _ = section.lines([b[2]])
    r_base = section.profile.inner.control_points_m[-1, 0]
    assert (inner_tu[0, 0] - r_base) / section.section_height_m == pytest.approx(0.40, abs=1e-4)


def test_band_thicknesses(section):
    est = section.estimates
    t = np.linspace(0, 1, 201)
    d = section.band_distances(t)
    assert np.all(np.diff(d, axis=1) > 0)
    assert np.allclose(d[:, 1], est.carcass_thickness_m)
    seg = section.segment_of(t)
    lower = seg >= SEGMENTS.index("sidewall_middle")
    assert np.allclose((d[:, 3] - d[:, 2])[lower], est.turnup_thickness_m)
    crown = d[0, -1]
    assert crown == pytest.approx(est.crown_thickness_m, rel=0.02)


def test_rebar_layers_follow_the_bias_law(section):
    assert [(r.name, r.band, r.sign) for r in section.rebar] == [
        ("ply1", "carcass", 1), ("ply2", "carcass", -1), ("turnup1", "turnup", -1), ("turnup2", "turnup", 1)]
    mid = section.rebar_midline(section.rebar[0], 50)
    tangent = np.gradient(mid, axis=0)
    d = section.cord_directions(mid[:, 0], tangent, +1)
    assert np.allclose(np.linalg.norm(d, axis=1), 1.0)
    # sin(beta) = hoop component; sin(beta)/r constant = sin(60 deg)/r_c
    assert np.allclose(d[:, 2] / mid[:, 0], np.sin(np.radians(60)) / section.crown_radius_m)
    assert d[0, 2] == pytest.approx(np.sin(np.radians(60)), abs=2e-3)         # crown: 30 deg to the hoop


def test_bad_model_folder(tmp_path):
    with pytest.raises(InputError, match="no tire.toml"):
        load_section(tmp_path)
    text = (MODEL / "tire.toml").read_text().replace('crown = "4.7 mm"', 'crown = "4.7"')
    (tmp_path / "tire.toml").write_text(text)
    with pytest.raises(InputError, match=r"tire.toml: 'crown': .*has no unit"):
        load_section(tmp_path)


def test_section_from_a_photo_of_the_cut_section(section, tmp_path):
    import shutil

    import cv2

    from workbench.tire.mass import tire_mass
    from workbench.tire.model import read_tire_model

    model = tmp_path / "model"
    shutil.copytree(MODEL, model)
    mm, cx = 0.2, 40.0
    outer, inner = section.profile.outer.polyline(200), section.profile.inner.polyline(200)
    r_top = 9.0 * IN
    poly = np.vstack([outer, inner[::-1]])
    px = np.column_stack([cx + poly[:, 1] * 1e3 / mm, 20 + (r_top - poly[:, 0]) * 1e3 / mm])
    img = np.full((600, 640), 230, np.uint8)
    cv2.fillPoly(img, [np.round(px * 16).astype(np.int32)], 40, lineType=cv2.LINE_AA, shift=4)
    cv2.imwrite(str(model / "cut.png"), img)
    toml = (model / "tire.toml").read_text().replace(
        "[profile]\n", f'[profile]\nphoto = "cut.png"\nmm_per_px = {mm}\ncentre_x_px = {cx}\n')
    (model / "tire.toml").write_text(toml)
    from_photo = load_section(model)
    assert not from_photo.provenance.synthetic and str(model / "cut.png") in from_photo.provenance.inputs
    dense = from_photo.profile.outer.polyline(1000)
    gap = np.min(np.linalg.norm(outer[::10, None] - dense[None], axis=2), axis=1)
    assert gap.max() < 2 * mm * 1e-3
    m_photo = tire_mass(read_tire_model(model)).mass_kg
    m_gen = tire_mass(read_tire_model(MODEL)).mass_kg
    assert m_photo == pytest.approx(m_gen, rel=0.03)


def test_section_from_a_profile_csv_equals_the_generated_one(section, tmp_path):
    import shutil

    from workbench.tire.generated import generate_profile_samples
    from workbench.tire.samples import write_profile_csv

    model = tmp_path / "model"
    shutil.copytree(MODEL, model)
    write_profile_csv(generate_profile_samples(section.estimates, 8, 5), model / "profile.csv")
    toml = (model / "tire.toml").read_text().replace("[profile]\n", '[profile]\ncsv = "profile.csv"\n')
    (model / "tire.toml").write_text(toml)
    from_csv = load_section(model)
    ends = slice(None, None, 3)       # junctions; interior control points may slide along the curve
    assert np.allclose(from_csv.profile.outer.control_points_m[ends],
                       section.profile.outer.control_points_m[ends], atol=1e-6)
    assert np.allclose(from_csv.segment_bounds_t, section.segment_bounds_t, atol=1e-4)
    assert from_csv.provenance.synthetic                      # the CSV's header says it is generated


def test_slick_crown_puts_the_tread_surface_where_crown_drop_says(section):
    """[profile] crown = "slick": the fitted outer surface drops crown_drop (quadratically in z)
    from the centre to the tread edge, the crown keeps its measured 4.7 mm, the carcass line is
    the same PHB contour, and the shoulder is thicker than the generated one."""
    import copy

    from workbench.tire.section import read_tire_toml, section_from_toml
    from workbench.uncertainty.crown import tread_drop_m

    data = copy.deepcopy(read_tire_toml(MODEL))
    data["profile"]["crown"] = "slick"
    data["thickness"]["crown_drop"] = "3 mm"
    slick = section_from_toml(data, MODEL)
    assert slick.estimates.crown_drop_m == pytest.approx(3e-3)
    assert tread_drop_m(slick) == pytest.approx(3e-3, abs=0.3e-3)
    assert tread_drop_m(section) > 12e-3                      # the generated crown: rounded
    outer = slick.profile.outer.polyline(400)
    half = outer[outer[:, 1] <= 1.5 * IN]
    drop_half = outer[0, 0] - np.interp(1.5 * IN, half[:, 1], half[:, 0])
    assert drop_half == pytest.approx(0.75e-3, abs=0.3e-3)   # quadratic: a quarter at half width
    assert slick.band_distances([0.0])[0, -1] == pytest.approx(4.7e-3, rel=0.02)
    assert slick.crown_radius_m == pytest.approx(section.crown_radius_m, abs=5e-6)   # same PHB
    edge = slick.segment_bounds_t[1]
    assert (np.linalg.norm(np.diff(slick.lines([edge]), axis=0))
            > 1.5 * np.linalg.norm(np.diff(section.lines([section.segment_bounds_t[1]]), axis=0)))
    data["profile"]["crown"] = "flat"
    with pytest.raises(InputError, match="expected one of generated, slick"):
        section_from_toml(data, MODEL)
