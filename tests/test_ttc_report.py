"""Report section from TTC records: table 6.4, conditions, MF fit, figures; synthetic labelled."""

import numpy as np

from workbench.io.ttc import read_ttc
from workbench.report import Section
from workbench.report.ttc import ttc_section
from workbench.synthetic.ttc import SyntheticRunSpec, generate_run, write_dat
from workbench.validation.compare import compare
from workbench.validation.mf_fit import fit_magic_formula, model_curve
from workbench.validation.segment import all_curves, segment_run


def test_section_from_records(tmp_path):
    run = read_ttc(write_dat(generate_run(SyntheticRunSpec(seed=41)), tmp_path / "r.dat", "SI"))
    seg = segment_run(run)
    curves = all_curves(run, seg)
    fit = fit_magic_formula([d["mean"] for _, d in curves])
    comps = [compare(model_curve(fit.parameters, d["study"]), d["study"]) for _, d in curves]
    # the MF fitted to the averaged curve, judged on the study's single (up) curve: the up sweep
    # lags by the hysteresis, so the area error is small but not zero
    assert all(0 < abs(c.area_error_percent) < 3 for c in comps)
    assert all(abs(c.residual_mean_N) < 3 * c.residual_sd_N for c in comps)
    sec = ttc_section(tmp_path / "report", runs=[(run, seg, curves, comps)], fit=fit)
    assert isinstance(sec, Section) and sec.synthetic and sec.title.startswith("SYNTHETIC")
    assert "table 6.4" in sec.body_html and "error % (eq. 6.1)" in sec.body_html
    assert "Physical admissibility" in sec.body_html and "VIOLATED" not in sec.body_html
    assert len(sec.figures) == 1 + 2            # raw sweeps with the MF, one comparison per load
    assert sec.body_html.count("cornering L = ") == 2          # table 6.4: one column per load
    for f in sec.figures:
        assert (tmp_path / "report" / f.path).stat().st_size > 10_000
        assert f.caption.startswith("SYNTHETIC")
    assert np.isclose(comps[0].test.load_N, 667.2, atol=10)


def test_section_from_a_catalogue_dataset(tmp_path):
    from workbench.catalogue.datasets import load_dataset
    from workbench.validation.flat_track import analyse_dataset

    folder = tmp_path / "lab_data" / "flat_track"
    folder.mkdir(parents=True)
    write_dat(generate_run(SyntheticRunSpec(seed=42)), folder / "cornering.dat", "USCS")
    write_dat(generate_run(SyntheticRunSpec.drive_brake(seed=43)), folder / "drive.dat", "USCS")
    from workbench.records import sha256_file
    files = "".join(f'[[files]]\npath = "{n}"\nsha256 = "{sha256_file(folder / n)}"\n'
                    for n in ("cornering.dat", "drive.dat"))
    (folder / "dataset.toml").write_text(
        '[dataset]\ntitle = "synthetic flat track"\nsynthetic = true\nsource = "workbench.synthetic.ttc"\n'
        f'format = "ttc"\n[test]\naxes = "sae"\n{files}')
    ds = load_dataset(folder / "dataset.toml")
    from workbench.catalogue.ingest import check_dataset
    assert all(c.hash_ok and c.parsed for c in check_dataset(ds))     # reader registered as "ttc"
    ft = analyse_dataset(ds)
    assert [r.segmentation.test for r in ft.runs] == ["cornering", "drive-brake"]
    assert [len(r.fit_curves) for r in ft.runs] == [2, 2]
    assert all(c.slip_quantity == "sx_sae" for c in ft.runs[1].fit_curves)
    assert ft.fit.admissible and ft.fit.worst_rms_relative() < 0.02
    sec = ttc_section(tmp_path / "report", flat_track=ft)
    assert sec.synthetic and len(sec.figures) == 2 * (1 + 2)   # per run: raw sweeps + 2 comparisons
    assert [len(c) for c in ft.comparisons] == [2, 2]
    assert "drive-brake L = 150 lbf" in sec.body_html and "cornering L = 200 lbf" in sec.body_html
