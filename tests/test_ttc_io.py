"""TTC reader: .dat and .mat, USCS and SI, SAE J670 and ISO-W, and the bad-input corpus."""

import numpy as np
import pytest

from workbench.errors import InputError
from workbench.io import reader_for
from workbench.io.ttc import CHANNELS, read_ttc
from workbench.synthetic.ttc import SyntheticRunSpec, generate_run, write_dat, write_mat


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("ttc_io")
    run = generate_run(SyntheticRunSpec(loads_N=(667.23, 889.64), ia_deg=(0.0, 2.0), seed=3))
    paths = {
        "dat_uscs": write_dat(run, d / "run_uscs.dat", "USCS"),
        "dat_si": write_dat(run, d / "run_si.dat", "SI"),
        "mat_uscs": write_mat(run, d / "run_uscs.mat", "USCS"),
        "mat_si": write_mat(run, d / "run_si.mat", "SI"),
        "mat_arrays": write_mat(run, d / "run_arrays.mat", "SI", names_layout="arrays"),
    }
    return run, paths, d


def test_forms_and_unit_systems_agree(files):
    run, paths, _ = files
    runs = {k: read_ttc(p) for k, p in paths.items()}
    assert runs["dat_uscs"].unit_system == runs["mat_uscs"].unit_system == "USCS"
    assert runs["dat_si"].unit_system == runs["mat_si"].unit_system == "SI"
    ref = runs["mat_si"]
    for name, r in runs.items():
        assert r.n_samples == len(run.channels["ET"])
        for field in ref.channels:
            scale = np.max(np.abs(ref[field])) + 1e-12
            # .dat carries 8 significant digits; .mat is exact up to unit round trips
            tol = 2e-7 if name.startswith("dat") else 1e-12
            assert np.max(np.abs(r[field] - ref[field])) / scale < tol, (name, field)
    # SI values are the generator's (e.g. 150 lbf stays 667.23 N, 10 psi 68.95 kPa)
    assert np.allclose(ref["fz_N"], run.channels["FZ"], rtol=0, atol=1e-9)
    assert np.allclose(runs["dat_uscs"]["pressure_Pa"], run.channels["P"], rtol=1e-7)
    assert np.allclose(runs["dat_uscs"]["road_temperature_K"], 305.0, atol=1e-5)


def test_signs_axes_and_names(files):
    _, paths, _ = files
    sae = read_ttc(paths["dat_uscs"])
    iso = read_ttc(paths["dat_uscs"], axes="iso-w")
    assert np.median(sae["fz_N"]) < 0 and np.all(sae.load_N == iso.load_N)
    loaded = sae["slip_angle_deg"] > 4
    assert np.all(sae["fy_N"][loaded] < 0)            # SAE J670: Fy opposite to SA
    for f in ("fy_N", "fz_N", "mz_Nm", "slip_angle_deg"):
        assert np.array_equal(iso[f], -sae[f])
    for f in ("fx_N", "mx_Nm", "inclination_angle_deg", "sr_loaded", "sx_sae"):
        assert np.array_equal(iso[f], sae[f])
    assert {"sr_loaded", "sx_sae"} <= set(sae.channels)
    assert sae.provenance.synthetic and "SYNTHETIC" in sae.title
    assert reader_for("ttc") is read_ttc
    assert set(CHANNELS[c][0] for c in sae.file_units) == set(sae.channels)


def _dat_lines(path):
    return path.read_text().splitlines()


def _one_line_error(path, *fragments, **kw):
    with pytest.raises(InputError) as exc:
        read_ttc(path, **kw)
    msg = str(exc.value)
    assert "\n" not in msg and str(path) in msg
    for f in fragments:
        assert f in msg, msg
    return msg


def test_bad_input_corpus(files, tmp_path):
    run, paths, _ = files
    lines = _dat_lines(paths["dat_uscs"])
    names = lines[1].split("\t")

    truncated = tmp_path / "truncated.dat"
    truncated.write_text("\n".join(lines[:40] + [lines[40][: len(lines[40]) // 2]]) + "\n")
    _one_line_error(truncated, ":41:", "truncated")

    k = names.index("FY")
    drop = lambda line: "\t".join(f for i, f in enumerate(line.split("\t")) if i != k)  # noqa: E731
    missing = tmp_path / "missing_fy.dat"
    missing.write_text("\n".join([lines[0]] + [drop(l) for l in lines[1:]]) + "\n")
    _one_line_error(missing, "[FY]", "missing")

    units = lines[2].split("\t")
    units[k] = "furlong"
    unknown = tmp_path / "unknown_unit.dat"
    unknown.write_text("\n".join([lines[0], lines[1], "\t".join(units)] + lines[3:]) + "\n")
    _one_line_error(unknown, "[FY]", "furlong")

    units[k] = "psi"   # a pressure where a force belongs
    wrong = tmp_path / "wrong_dimension.dat"
    wrong.write_text("\n".join([lines[0], lines[1], "\t".join(units)] + lines[3:]) + "\n")
    _one_line_error(wrong, "[FY]", "expected a force")

    no_names = write_mat(run, tmp_path / "no_names.mat", "SI", names_layout="none")
    _one_line_error(no_names, "no channel names")

    flat = generate_run(SyntheticRunSpec(amplitude=0.0, loads_N=(667.0,), seed=1))
    no_sweep = write_dat(flat, tmp_path / "no_sweep.dat", "SI")
    from workbench.validation.segment import segment_run
    with pytest.raises(InputError) as exc:
        segment_run(read_ttc(no_sweep))
    assert "no sweep" in str(exc.value) and str(no_sweep) in str(exc.value)

    fz = names.index("FZ")
    flip = lambda line: "\t".join(  # noqa: E731
        str(-float(f)) if i == fz else f for i, f in enumerate(line.split("\t")))
    positive = tmp_path / "fz_positive.dat"
    positive.write_text("\n".join(lines[:3] + [flip(l) for l in lines[3:]]) + "\n")
    _one_line_error(positive, "[FZ]", "FZ < 0")

    fields = lines[9].split("\t")
    fields[k] = "n/a"
    text = tmp_path / "text_value.dat"
    text.write_text("\n".join(lines[:9] + ["\t".join(fields)] + lines[10:]) + "\n")
    _one_line_error(text, ":10 [FY]", "not a number")

    other = tmp_path / "run.csv"
    other.write_text("x")
    _one_line_error(other, "expected .dat or .mat")


def test_calspan_spellings_struct_array_mat_and_iso_w_files(files, tmp_path):
    import dataclasses

    import scipy.io

    run, paths, _ = files
    ref = read_ttc(paths["dat_si"])
    lines = _dat_lines(paths["dat_si"])
    spelled = tmp_path / "deg_C.dat"
    spelled.write_text("\n".join([lines[0], lines[1], lines[2].replace("degC", "deg C")] + lines[3:]) + "\n")
    assert "deg C" in spelled.read_text()
    assert np.array_equal(read_ttc(spelled)["tread_temperature_centre_K"], ref["tread_temperature_centre_K"])

    # TTC layout: channel(i).name / channel(i).units, a MATLAB struct array
    mat = scipy.io.loadmat(str(paths["mat_si"]), squeeze_me=True, struct_as_record=False)
    names = list(mat["channel"].name)
    struct = np.zeros(len(names), dtype=[("name", object), ("units", object)])
    struct["name"], struct["units"] = names, list(mat["channel"].units)
    out = {n: mat[n] for n in names}
    out["channel"] = struct
    scipy.io.savemat(str(tmp_path / "struct_array.mat"), out)
    got = read_ttc(tmp_path / "struct_array.mat")
    assert all(np.array_equal(got[f], read_ttc(paths["mat_si"])[f]) for f in got.channels)

    # a file in ISO-W, declared as such, reads to the same SAE J670 record
    flipped = {k: (-v if k in ("SA", "FY", "FZ", "MZ") else v) for k, v in run.channels.items()}
    iso_file = write_dat(dataclasses.replace(run, channels=flipped), tmp_path / "iso.dat", "SI")
    back = read_ttc(iso_file, file_axes="iso-w")
    assert all(np.allclose(back[f], ref[f], rtol=1e-7, atol=1e-9) for f in ref.channels)
    _one_line_error(iso_file, "[FZ]")                     # read as Calspan SAE: refused
