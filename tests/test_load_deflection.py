"""Load-deflection reader: the synthetic example dataset (table 5.1 layout) and malformed files."""

from pathlib import Path

import numpy as np
import pytest

from workbench.catalogue.datasets import load_dataset
from workbench.catalogue.ingest import check_dataset
from workbench.errors import InputError
from workbench.io import reader_for
from workbench.io.loaddeflection import read_load_deflection, read_load_deflection_dataset

DATASET = Path(__file__).resolve().parents[1] / "lab_data" / "hoosier_lc0" / "load_deflection"
IN, LBF, PSI = 0.0254, 4.4482216152605, 4.4482216152605 / 0.0254**2

GOOD = """# session: 2
# pressure: 10 psi
# control: DC
# speed: 0.2 in/min (Speed_a)
Time (s),Deflection (in),Load (lbf)
0,0.000,0.0
1,0.100,30.0
2,0.200,80.0
3,0.100,25.0
4,0.000,0.0
"""


def test_example_dataset_is_synthetic_and_every_file_parses():
    ds = load_dataset(DATASET / "dataset.toml")
    assert ds.synthetic and ds.format == "load-deflection"
    checks = check_dataset(ds)
    assert len(checks) == 12 and all(c.hash_ok and c.parsed for c in checks)
    runs = read_load_deflection_dataset(ds)
    assert sorted({round(r.pressure_Pa / PSI, 6) for r in runs}) == [8, 10, 12, 14]
    static = [r for r in runs if r.condition == "static"]
    quasi = [r for r in runs if r.condition == "quasi-static"]
    assert len(static) == 4 and all(r.control == "load" and np.isnan(r.speed_m_per_s) for r in static)
    assert {round(r.speed_m_per_s / (IN / 60), 9) for r in quasi} == {0.2, 0.6}
    assert all(r.provenance.synthetic for r in runs)


def test_reader_splits_load_and_unload_in_si(tmp_path):
    p = tmp_path / "run.csv"
    p.write_text(GOOD)
    run = reader_for("load-deflection")(p)
    assert run.session == "2" and run.control == "displacement" and run.condition == "quasi-static"
    assert run.pressure_Pa == pytest.approx(10 * PSI)
    assert run.speed_m_per_s == pytest.approx(0.2 * IN / 60)
    d, f = run.loading()
    assert np.allclose(d, [0, 0.1 * IN, 0.2 * IN]) and np.allclose(f, [0, 30 * LBF, 80 * LBF])
    d, f = run.unloading()
    assert np.allclose(f, [80 * LBF, 25 * LBF, 0])
    assert np.allclose(run.time_s, [0, 1, 2, 3, 4])


@pytest.mark.parametrize("change, message", [
    (("# pressure: 10 psi\n", ""), "no 'pressure'"),
    (("10 psi", "10"), "pressure: .*has no unit"),
    (("control: DC", "control: XY"), "control must be DC or LC"),
    (("0.2 in/min", "fast"), "speed: "),
    (("Load (lbf)", "Load"), "needs a unit in parentheses"),
    (("Load (lbf)", "Load (psi)"), "is a pressure, expected a force"),
    (("2,0.200,80.0", "2,0.200,eighty"), r"run.csv:8 \[load\]: expected a number, found 'eighty'"),
    (("Deflection (in)", "Angle (deg)"), "no deflection column"),
    (("0.200,80.0", "-0.200,80.0"), None),
])
def test_malformed_files_are_one_line_errors(tmp_path, change, message):
    p = tmp_path / "run.csv"
    text = GOOD.replace(*change)
    if message is None:   # compression negative everywhere: refused, not flipped silently
        text = text.replace(",0.100,", ",-0.100,").replace(",0.000,", ",-0.001,")
        message = "positive in compression"
    p.write_text(text)
    with pytest.raises(InputError, match=message) as exc:
        read_load_deflection(p)
    assert "\n" not in str(exc.value) and "run.csv" in str(exc.value)


def test_header_and_dataset_toml_must_agree(tmp_path):
    from workbench.catalogue.datasets import write_dataset_toml

    (tmp_path / "run.csv").write_text(GOOD.replace("# session: 2\n", ""))
    write_dataset_toml(tmp_path, {"dataset": {"title": "t", "synthetic": True, "source": "test",
                                              "format": "load-deflection"},
                                  "files": [{"path": "run.csv", "session": "3", "pressure": "12 psi"}]})
    ds = load_dataset(tmp_path / "dataset.toml")
    with pytest.raises(InputError, match="'pressure' is '10 psi' in the file but '12 psi' in dataset.toml"):
        read_load_deflection(tmp_path / "run.csv", ds)
    (tmp_path / "run.csv").write_text(GOOD.replace("# session: 2\n", "").replace("# pressure: 10 psi\n", ""))
    run = read_load_deflection(tmp_path / "run.csv", load_dataset(tmp_path / "dataset.toml"))
    assert run.session == "3" and run.pressure_Pa == pytest.approx(12 * PSI)
