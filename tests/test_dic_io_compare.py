"""DIC export reader/writer and the comparison of DIC with an FE surface field."""

import dataclasses

import numpy as np
import pytest

from workbench.dic.compare import (FESurfaceField, ImageFrame, compare_with_fe, dic_in_fe_frame,
                                   sensor_readings)
from workbench.errors import InputError
from workbench.io import reader_for
from workbench.io.dicexport import DICField, read_dic_export, write_fields_csv


def _field(scale=None):
    yy, xx = np.meshgrid(np.arange(3.0) * 10, np.arange(4.0) * 10, indexing="ij")
    x, y = xx.ravel(), yy.ravel()
    u, v = 0.01 * x, -0.003 * y
    u[5] = v[5] = np.nan
    e = np.where(np.isnan(u), np.nan, 0.01)
    f = DICField(exx=e, eyy=e * 0 - 0.003, exy=e * 0, corr=np.linspace(0.95, 0.999, 12), x_px=x,
                 y_px=y, u_px=u, v_px=v, grid_shape=(3, 4))
    return f.with_scale(scale) if scale else f


def test_fields_csv_round_trip_with_scale(tmp_path):
    path = write_fields_csv(_field(scale=5e-5), tmp_path / "FIELDS.csv")
    header = path.read_text().splitlines()[0]
    assert header == "x_px,y_px,u_px,v_px,exx,eyy,exy,corr,x_mm,y_mm,u_mm,v_mm"
    back = reader_for("dic-export")(path)
    assert back.grid_shape == (3, 4)
    assert back.scale_m_per_px == pytest.approx(5e-5)
    assert back.failed.sum() == 1 and back.failed[5]
    assert back.corr[5] == pytest.approx(0.95 + 5 * 0.049 / 11)     # corr kept for failed points
    assert np.allclose(back.u_m[~back.failed], back.u_px[~back.failed] * 5e-5)


def test_commercial_export_units_from_header_or_dataset(tmp_path):
    p = tmp_path / "vic.csv"
    p.write_text("X [mm], Y [mm], U [mm], V [mm], exx, eyy, exy\n"
                 "1.0, 2.0, 0.01, 0.0, 0.01, -0.005, 0.0\n2.0, 2.0, 0.02, , 0.01, -0.005, 0.0\n")
    f = read_dic_export(p)
    assert f.x_px is None and np.allclose(f.x_m, [1e-3, 2e-3])
    assert f.failed.tolist() == [False, True]
    assert np.isnan(f.corr).all()
    bare = tmp_path / "bare.csv"
    bare.write_text("x,y,u,v,exx,eyy,exy\n10,20,0.5,0.1,0.01,0,0\n")
    with pytest.raises(InputError, match="has no unit: name it x_px or x_mm"):
        read_dic_export(bare)

    class Dataset:  # what the catalogue hands a reader: units of the columns
        columns = {"length_unit": "px", "strain_measure": "engineering"}

        def provenance(self, **kw):
            from workbench.records import Provenance
            return Provenance(parameters=kw, synthetic=True)

    f = read_dic_export(bare, Dataset())
    assert f.x_px.tolist() == [10.0] and f.strain_measure == "engineering"
    assert f.provenance.synthetic
    with pytest.raises(InputError, match="DIC field has no physical scale"):
        f.metres()
    bad = tmp_path / "bad.csv"
    bad.write_text("x_px,y_px,u_px,v_px,exx,eyy,exy\n1,2,3,4,5,6,seven\n")
    with pytest.raises(InputError, match=r"bad.csv:2: column 'exy' has 'seven'"):
        read_dic_export(bad)
    wrong = tmp_path / "wrong.csv"
    wrong.write_text("x_N,y_N,u_N,v_N,exx,eyy,exy\n1,2,3,4,5,6,7\n")
    with pytest.raises(InputError, match="expected px or a length"):
        read_dic_export(wrong)


def _specimen_fe():
    """An FE surface: tensile strain varying along the axis, exx = 0.05 + 2 x (x in m)."""
    rng = np.random.default_rng(3)
    x = rng.uniform(-0.03, 0.03, 2000)
    y = rng.uniform(-0.008, 0.008, 2000)
    return FESurfaceField(x_m=x, y_m=y, values={"exx": 0.05 + 2.0 * x, "eyy": -0.02 + 0 * x,
                                                "exy": 0.001 + 0 * x}, label="coupon")


def _dic_of(fe_exx_offset=0.0):
    """A DIC field over the same specimen, image 40 um/px, FE origin at pixel (500, 120)."""
    yy, xx = np.meshgrid(np.arange(20, 220, 8.0), np.arange(0, 1600, 8.0), indexing="ij")
    s = 40e-6
    xf, yf = (xx - 500) * s, -(yy - 120) * s            # FE y is up, image y is down
    n = xx.size
    return DICField(exx=(0.05 + 2.0 * xf + fe_exx_offset).ravel(), eyy=np.full(n, -0.02),
                    exy=np.full(n, -0.001), corr=np.ones(n), x_px=xx.ravel(), y_px=yy.ravel(),
                    u_px=np.zeros(n), v_px=np.zeros(n), grid_shape=xx.shape).with_scale(s)


def test_fe_comparison_difference_maps_and_table_4_3_sensors():
    fe, dic = _specimen_fe(), _dic_of(fe_exx_offset=0.004)
    frame = ImageFrame(origin_m=(500 * 40e-6, 120 * 40e-6), flip_y=True)
    comp = compare_with_fe(dic, fe, frame)
    inside = np.isfinite(comp.fe["exx"])
    assert inside.sum() > 1000 and (~inside).sum() > 0        # DIC beyond the FE surface: NaN
    assert np.allclose(comp.difference["exx"][inside], 0.004, atol=1e-9)
    # exy changes sign with the flip of the image's y axis
    assert np.allclose(comp.difference["exy"][inside], 0.0, atol=1e-12)
    assert comp.summary["exx"]["mean_difference"] == pytest.approx(0.004, abs=1e-9)
    rows = sensor_readings(comp, ((-0.015, 0.0), (0.0, 0.0), (0.015, 0.0)), "exx", radius_m=0.5e-3)
    assert [r.x_m for r in rows] == [-0.015, 0.0, 0.015]
    for r in rows:
        assert r.dic_points >= 4
        assert r.fe == pytest.approx(0.05 + 2.0 * r.x_m, abs=2.0 * 0.5e-3)   # slope x radius
        assert r.difference == pytest.approx(0.004, abs=1e-9)
    with pytest.raises(InputError, match="lacks u_m"):
        compare_with_fe(dic, fe, frame, quantities=("u_m",))


def test_frame_rotation_rotates_the_strain_tensor():
    dic = dataclasses.replace(_dic_of(), exy=np.zeros(_dic_of().size))
    local = dic_in_fe_frame(dic, ImageFrame(rotation_rad=np.pi / 2, flip_y=False))
    assert np.allclose(local["exx"], -0.02) and np.allclose(local["eyy"], dic.exx)


def test_fe_field_and_dic_field_reject_inconsistent_input():
    with pytest.raises(InputError, match="unknown quantity 'stress'"):
        FESurfaceField(x_m=np.zeros(2), y_m=np.zeros(2), values={"stress": np.zeros(2)})
    with pytest.raises(InputError, match="2 values for 3 points"):
        FESurfaceField(x_m=np.zeros(3), y_m=np.zeros(3), values={"exx": np.zeros(2)})
    f = FESurfaceField(x_m=np.zeros(2), y_m=np.ones(2), values={"exx": np.zeros(2)})
    assert FESurfaceField.from_json(f.to_json()).values["exx"].tolist() == [0.0, 0.0]


def test_image_reader_grey_colour_16bit_and_errors(tmp_path):
    import cv2

    from workbench.dic.images import read_image, read_mask, sequence_files

    grey = (np.arange(64 * 48) % 251).reshape(48, 64).astype(np.uint8)
    cv2.imwrite(str(tmp_path / "a.png"), grey)
    cv2.imwrite(str(tmp_path / "b.png"), np.dstack([grey] * 3))
    cv2.imwrite(str(tmp_path / "c.tif"), grey.astype(np.uint16) * 200)
    assert np.array_equal(read_image(tmp_path / "a.png"), grey)
    assert np.allclose(read_image(tmp_path / "b.png"), grey, atol=1)      # colour -> grey
    assert read_image(tmp_path / "c.tif").max() == 250 * 200               # 16-bit kept
    assert [p.name for p in sequence_files(tmp_path)] == ["a.png", "b.png", "c.tif"]
    with pytest.raises(InputError, match="mask is 64x48, images are 32x32"):
        read_mask(tmp_path / "a.png", (32, 32))
    with pytest.raises(InputError, match="image file not found"):
        read_image(tmp_path / "missing.png")
    (tmp_path / "empty").mkdir()
    with pytest.raises(InputError, match="needs at least two images"):
        sequence_files(tmp_path / "empty")


def test_correlation_and_field_records_round_trip_json():
    from workbench.dic.analysis import analyse_pair
    from workbench.dic.speckle import AffineMotion, SpecklePattern
    from workbench.dic.subsets import Correlation, CorrelationSettings

    pattern = SpecklePattern(128, 128, seed=1)
    corr, field = analyse_pair(pattern.render(noise_sd=1.0),
                               pattern.render(AffineMotion(translation_px=(0.3, 0.1)), 1.0, 3),
                               CorrelationSettings(31, 8), strain_window=5, scale_m_per_px=1e-5)
    again = Correlation.from_json(corr.to_json())
    assert np.array_equal(again.status, corr.status) and again.settings == corr.settings
    assert np.allclose(again.u_px, corr.u_px, equal_nan=True)
    assert again.failed.sum() == corr.failed.sum()
    back = DICField.from_json(field.to_json())
    assert back.grid_shape == (13, 13) and back.scale_m_per_px == 1e-5
    assert np.allclose(back.exx, field.exx, equal_nan=True)
    assert back.provenance.parameters["strain_window"] == 5
