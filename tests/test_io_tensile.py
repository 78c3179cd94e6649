"""Tensile readers: both file forms, units from every source, modes, geometry, malformed corpus."""

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from conftest import ROOT, TRELOAR_FILES

from workbench.catalogue.datasets import load_dataset, write_dataset_toml
from workbench.cli import main
from workbench.errors import InputError
from workbench.io import reader_for
from workbench.io.tensile import TensileTest, read_tensile

MALFORMED = Path(__file__).parent / "data" / "malformed"
IN, LBF = 0.0254, 4.4482216152605

HEADER = """Specimen label,S-1
Test mode,{mode}
Session,7
Gauge length,{gauge}
Width,{width}
Thickness,{thickness}
Rate 1,{rate}

"""


def raw_text(ext, load, units=("s", "mm", "N"), gauge="33 mm", width="6 mm", thickness="2 mm",
             rate="0.198 mm/min", mode="uniaxial tension", columns="Time,Extension,Load"):
    lines = [HEADER.format(mode=mode, gauge=gauge, width=width, thickness=thickness, rate=rate),
             columns + "\n"]
    if units:
        lines.append(",".join(f"({u})" for u in units) + "\n")
    lines += [f"{i:.1f},{e:.12g},{f:.12g}\n" for i, (e, f) in enumerate(zip(ext, load))]
    return "".join(lines)


EXT_MM = np.linspace(0.0, 6.6, 12)
LOAD_N = 3.0 * EXT_MM - 0.05 * EXT_MM**2


@pytest.mark.parametrize("mode", ["uniaxial", "planar", "equibiaxial"])
def test_treloar_plain_form(mode):
    t = read_tensile(TRELOAR_FILES[mode], mode=mode)
    d = pd.read_csv(TRELOAR_FILES[mode])
    assert t.mode == mode and len(t.stretch) == {"uniaxial": 24, "planar": 13, "equibiaxial": 16}[mode]
    np.testing.assert_allclose(t.stretch, d["stretch"], rtol=1e-12)
    np.testing.assert_allclose(t.nominal_stress_Pa, d["nominal_stress_MPa"] * 1e6, rtol=1e-12)
    assert np.isnan(t.gauge_length_m) and t.force_N is None
    c = t.curve()
    assert c.mode == mode and c.nominal_stress_Pa[-1] == pytest.approx(d["nominal_stress_MPa"].iloc[-1] * 1e6)


def test_treloar_without_a_mode_is_refused():
    with pytest.raises(InputError, match="no test mode"):
        read_tensile(TRELOAR_FILES["uniaxial"])


def test_raw_form_nominal_stress_and_stretch(tmp_path):
    p = tmp_path / "s.csv"
    p.write_text(raw_text(EXT_MM, LOAD_N))
    t = read_tensile(p)
    assert (t.specimen, t.session, t.mode) == ("S-1", "7", "uniaxial")
    assert t.gauge_length_m == pytest.approx(0.033) and t.width_m * t.thickness_m == pytest.approx(12e-6)
    np.testing.assert_allclose(t.stretch, 1 + EXT_MM / 33.0, rtol=1e-12)
    np.testing.assert_allclose(t.nominal_stress_Pa, LOAD_N / 12e-6, rtol=1e-12)
    assert t.strain_rate_per_s == pytest.approx(1e-4)
    assert t.provenance.inputs[str(p)] and not t.synthetic


def test_inch_pound_file_equals_mm_newton_file(tmp_path):
    si, us = tmp_path / "si.csv", tmp_path / "us.csv"
    si.write_text(raw_text(EXT_MM, LOAD_N))
    us.write_text(raw_text(EXT_MM / 25.4, LOAD_N / LBF, units=("s", "in", "lbf"),
                           gauge=f"{0.033 / IN!r} in", width=f"{0.006 / IN!r} in",
                           thickness=f"{0.002 / IN!r} in", rate="0.0077952756 in/min"))
    a, b = read_tensile(si), read_tensile(us)
    np.testing.assert_allclose(b.extension_m, a.extension_m, rtol=1e-10)
    np.testing.assert_allclose(b.force_N, a.force_N, rtol=1e-10)
    np.testing.assert_allclose(b.stretch, a.stretch, rtol=1e-10)
    np.testing.assert_allclose(b.nominal_stress_Pa, a.nominal_stress_Pa, rtol=1e-10)
    assert b.strain_rate_per_s == pytest.approx(a.strain_rate_per_s, rel=1e-6)


def _dataset(folder, files, **tables):
    meta = {"dataset": {"title": "t", "synthetic": False, "source": "test", "format": "tensile"},
            **tables, "files": files}
    return load_dataset(write_dataset_toml(folder, meta))


def test_plain_extension_force_needs_dataset_geometry(tmp_path):
    p = tmp_path / "plain.csv"
    p.write_text("extension_mm,force_N\n" + "".join(f"{e:.15g},{f:.15g}\n" for e, f in zip(EXT_MM, LOAD_N)))
    with pytest.raises(InputError, match="no width or thickness or gauge length"):
        read_tensile(p, mode="uniaxial")
    ds = _dataset(tmp_path, [{"path": "plain.csv", "specimen": "P-2"}],
                  specimen={"gauge_length": "25 mm", "width": "0.25 in", "thickness": "1.5 mm"},
                  test={"mode": "pure shear"})
    t = read_tensile(p, ds)
    assert t.mode == "planar" and t.specimen == "P-2"
    np.testing.assert_allclose(t.stretch, 1 + EXT_MM / 25.0, rtol=1e-12)
    np.testing.assert_allclose(t.nominal_stress_Pa, LOAD_N / (0.25 * IN * 1.5e-3), rtol=1e-12)


def test_units_from_dataset_columns_or_error(tmp_path):
    p = tmp_path / "nounits.csv"
    p.write_text(raw_text(EXT_MM, LOAD_N, units=None))
    with pytest.raises(InputError, match=r"nounits.csv:9: column 'Time' has no unit"):
        read_tensile(p)
    ds = _dataset(tmp_path, [{"path": "nounits.csv"}],
                  columns={"Time": "min", "Extension": "in", "Load": "kN"})
    t = read_tensile(p, ds)
    np.testing.assert_allclose(t.extension_m, EXT_MM * IN, rtol=1e-12)
    np.testing.assert_allclose(t.force_N, LOAD_N * 1e3, rtol=1e-12)
    assert t.time_s[1] == pytest.approx(60.0)


def test_extensometer_strain_and_column_aliases(tmp_path):
    p = tmp_path / "ext.csv"
    rows = "".join(f'{i};{2 * e};{f};{100 * e / 20}\n' for i, (e, f) in enumerate(zip(EXT_MM, LOAD_N)))
    p.write_text('"Specimen id";"X"\n"Deformation mode";"Uniaxial"\n"Gage length";"20 mm"\n'
                 '"Width";"6";"mm"\n"Thickness";"2";"mm"\n\n'
                 "Elapsed time (s);Crosshead position (mm);Standard force (kN);Extensometer strain (%)\n"
                 + rows)
    t = read_tensile(p)
    np.testing.assert_allclose(t.stretch, 1 + EXT_MM / 20.0, rtol=1e-12)   # strain, not crosshead
    np.testing.assert_allclose(t.extension_m, 2e-3 * EXT_MM, rtol=1e-12)
    np.testing.assert_allclose(t.force_N, 1e3 * LOAD_N, rtol=1e-12)
    assert t.specimen == "X" and t.crosshead_rate_m_per_s != t.crosshead_rate_m_per_s  # NaN: none given


def test_mode_and_geometry_conflicts(tmp_path):
    p = tmp_path / "s.csv"
    p.write_text(raw_text(EXT_MM, LOAD_N))
    with pytest.raises(InputError, match="test mode conflict.*asked for planar"):
        read_tensile(p, mode="planar")
    assert read_tensile(p, mode="tension").mode == "uniaxial"
    ds = _dataset(tmp_path, [{"path": "s.csv", "thickness": "2.5 mm"}])
    with pytest.raises(InputError, match="thickness conflict: file header says '2 mm', dataset.toml"):
        read_tensile(p, ds)


def test_record_json_round_trip(tmp_path):
    p = tmp_path / "s.csv"
    p.write_text(raw_text(EXT_MM, LOAD_N))
    t = read_tensile(p)
    back = TensileTest.from_json(t.to_json())
    np.testing.assert_allclose(back.nominal_stress_Pa, t.nominal_stress_Pa)
    assert back.strain is None and back.provenance.inputs == t.provenance.inputs
    assert json.loads(t.curve().to_json())["mode"] == "uniaxial"


def test_synthetic_hoosier_file_reads_as_labelled():
    t = reader_for("tensile")(ROOT / "lab_data/hoosier_lc0/tensile/TR-3_session4.csv")
    assert t.synthetic and t.specimen == "TR-3" and t.session == "4"
    assert t.strain_rate_per_s == pytest.approx(1e-4, rel=1e-3)
    assert t.stretch.max() == pytest.approx(1.70, abs=2e-3)


CORPUS = [  # file, fault, line (None where no line applies)
    ("missing_column.csv", "missing column: no load/force", 9),
    ("text_in_numbers.csv", "column 'Extension': expected a number, found '0.2O0'", 13),
    ("unknown_unit.csv", "column 'Extension': unknown unit 'furlong'", 10),
    ("unknown_unit_plain.csv", "column 'extension_furlong': unknown unit 'furlong'", 1),
    ("empty.csv", "empty file", None),
    ("nan.csv", "column 'Load': value 'nan' is not a finite number", 12),
    ("zero_gauge.csv", "gauge length must be positive, got '0 mm'", 4),
    ("negative_thickness.csv", "thickness must be positive, got '-2 mm'", 6),
    ("unknown_mode.csv", "unknown test mode 'torsion'", 2),
    ("unloading_only.csv", "unloading-only data", None),
]


@pytest.mark.parametrize("name, fault, line", CORPUS)
def test_malformed_file_is_one_line_error(name, fault, line):
    with pytest.raises(InputError) as exc:
        read_tensile(MALFORMED / name)
    text = str(exc.value)
    where = f"{MALFORMED / name}" + (f":{line}:" if line else ":")
    assert text.startswith(where) and fault in text and "\n" not in text


@pytest.mark.parametrize("name, fault, line", CORPUS)
def test_malformed_file_through_the_cli(capsys, name, fault, line):
    code = main(["materials", "fit", "--uniaxial", str(MALFORMED / name), "--json"])
    out, err = capsys.readouterr()
    assert code == 2 and out == "" and err.count("\n") == 1
    assert name in err and fault in err and "Traceback" not in err


def test_every_corpus_file_is_tested():
    assert sorted(p.name for p in MALFORMED.glob("*.csv")) == sorted(c[0] for c in CORPUS)


def test_force_is_used_over_a_software_stress_column(tmp_path):
    p = tmp_path / "both.csv"
    rows = "".join(f"{e:.12g},{f:.12g},{f / 99:.12g}\n" for e, f in zip(EXT_MM, LOAD_N))
    p.write_text(HEADER.format(mode="uniaxial", gauge="33 mm", width="6 mm", thickness="2 mm",
                               rate="0.2 mm/min") + "Extension (mm),Load (N),Tensile stress (MPa)\n" + rows)
    t = read_tensile(p)
    np.testing.assert_allclose(t.nominal_stress_Pa, LOAD_N / 12e-6, rtol=1e-12)
    np.testing.assert_allclose(t.stress_Pa, LOAD_N / 99 * 1e6, rtol=1e-10)


def test_data_without_column_names(tmp_path):
    p = tmp_path / "bare.csv"
    p.write_text("1.0,0.0\n1.1,0.3\n")
    with pytest.raises(InputError, match=r"bare.csv:1: no line of column names"):
        read_tensile(p, mode="uniaxial")


def test_noisy_unloading_only_is_refused(tmp_path, rng):
    ext = np.linspace(6.6, 0.0, 50) + 0.003 * rng.standard_normal(50)
    p = tmp_path / "down.csv"
    p.write_text(raw_text(ext, 3.0 * ext))
    with pytest.raises(InputError, match="unloading-only"):
        read_tensile(p)
