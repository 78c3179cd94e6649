"""Issue 13, one test per item: bad input refused in one line (exit 2), impossible values
refused, duplicates refused, no output left by a failed command, and a consistent CLI."""

from __future__ import annotations

import argparse
import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from workbench.cli import build_parser, main
from workbench.errors import InputError, SolverError

REPO = Path(__file__).resolve().parent.parent
TENSILE = REPO / "lab_data/hoosier_lc0/tensile/TR-1_session2.csv"


def _fails(capsys, argv, *fragments):
    """Exit 2, nothing on stdout, one line on stderr holding every fragment (argparse's own
    errors leave through SystemExit, the handlers' through the return value)."""
    try:
        code = main(argv)
    except SystemExit as exc:
        code = exc.code
    out, err = capsys.readouterr()
    assert code == 2 and out == "" and err.count("\n") == 1, (code, out, err)
    for f in fragments:
        assert f in err, err
    return err


# -- the tracebacks the issue found ---------------------------------------------------------------

def test_tire_toml_given_instead_of_its_folder(capsys):
    toml = REPO / "fe_models/hoosier_lc0/tire.toml"
    _fails(capsys, ["tire", "mass", str(toml)], f"'{toml}' is a file, not a folder")


def test_coupon_model_with_n_steps_in_words(tmp_path, capsys):
    model = tmp_path / "tc0d.toml"
    model.write_text((REPO / "fe_models/coupons/tc0d.toml").read_text()
                     .replace("n_steps = 8", 'n_steps = "eight"'))
    _fails(capsys, ["coupon", "simulate", str(model)],
           f"{model}: [test] n_steps must be an integer, found a string ('eight')")


def test_dataset_toml_with_a_numeric_sha256(tmp_path, capsys):
    ds = tmp_path / "lab" / "rubber"
    ds.mkdir(parents=True)
    (ds / "dataset.toml").write_text('[dataset]\ntitle = "x"\nsynthetic = true\nsource = "s"\n'
                                     'format = "tensile"\n[[files]]\npath = "a.csv"\nsha256 = 123\n')
    _fails(capsys, ["datasets", "--lab-data", str(tmp_path / "lab"), "list"],
           "dataset.toml: [[files]] entry 1 sha256 must be a string, found an integer (123)")


def test_mat_channel_holding_strings(tmp_path, capsys):
    import scipy.io

    from workbench.synthetic.ttc import SyntheticRunSpec, generate_run, write_mat

    path = write_mat(generate_run(SyntheticRunSpec(seed=3)), tmp_path / "run.mat", "SI",
                     names_layout="arrays")
    mat = {k: v for k, v in scipy.io.loadmat(str(path)).items() if not k.startswith("__")}
    mat["FY"] = np.array(["n/a"] * mat["FY"].size, dtype=object)
    scipy.io.savemat(str(path), mat)
    _fails(capsys, ["ttc", "inspect", str(path)], f"{path} [FY]: holds cells or structs, "
                                                  "expected a numeric vector")


def test_out_path_under_an_existing_file(tmp_path, capsys):
    blocker = tmp_path / "a_file"
    blocker.write_text("x")
    for argv in (["materials", "fit", "--uniaxial", str(TENSILE), "--out", str(blocker / "card.toml")],
                 ["materials", "plot", "--uniaxial", str(TENSILE), "--out", str(blocker / "plots")],
                 ["ttc", "fit", str(TENSILE), "--tir", str(blocker / "x" / "fit.tir")],
                 ["dic", "run", "ref.png", "def.png", "--out", str(blocker / "F.csv")]):
        _fails(capsys, argv, f"'{blocker}' is a file, not a folder")   # before any reading
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a_file"]


# -- every reader names the file, for every way of not being readable ----------------------------

@pytest.mark.parametrize("how", ["missing", "folder", "not_utf8", "dangling_link"])
def test_toml_files_that_cannot_be_read(how, tmp_path):
    from workbench.tomlfile import read_toml

    path = tmp_path / "x.toml"
    if how == "folder":
        path.mkdir()
    elif how == "not_utf8":
        path.write_bytes(b'title = "caf\xe9"\n')
    elif how == "dangling_link":
        path.symlink_to(tmp_path / "nowhere.toml")
    with pytest.raises(InputError) as info:
        read_toml(path)
    text = str(info.value)
    assert text.startswith(str(path)) and "\n" not in text
    assert {"missing": "file not found", "folder": "is a folder", "not_utf8": "not UTF-8",
            "dangling_link": "file not found"}[how] in text


def test_wrong_typed_card_values_name_the_key(tmp_path):
    from workbench.materials.card import read_card

    card = tmp_path / "c.toml"
    base = (REPO / "fe_models/coupons/materials/tread_yeoh.toml").read_text()
    for old, new, says in (("C10 = 566000.0", 'C10 = "566 kPa"', "[parameters] C10 must be a number"),
                           ("bulk_to_shear = 1000.0", "bulk_to_shear = true",
                            "[material] bulk_to_shear must be a number, found true or false"),
                           ('model = "yeoh"', "model = 3", "[material] model must be a string")):
        card.write_text(base.replace(old, new))
        with pytest.raises(InputError, match=rf"^{card}: .*{says.replace('[', '.').replace(']', '.')}"):
            read_card(card)


def test_dataset_id_with_a_broken_dataset_toml_says_why(tmp_path, capsys):
    ds = tmp_path / "lab" / "rubber"
    ds.mkdir(parents=True)
    (ds / "dataset.toml").write_text('[dataset]\ntitle = "x"\nsynthetic = "yes"\n')
    _fails(capsys, ["materials", "fit", "--uniaxial", "rubber", "--lab-data", str(tmp_path / "lab")],
           f"{ds / 'dataset.toml'}: [dataset] synthetic must be true or false")


# -- physically impossible values -----------------------------------------------------------------

@pytest.mark.parametrize("old,new,says", [
    ("density_kg_per_m3 = 1122.0", "density_kg_per_m3 = 0.0", "density_kg_per_m3 must be positive"),
    ("density_kg_per_m3 = 1122.0", "density_kg_per_m3 = -5.0", "density_kg_per_m3 must be positive"),
    ("C10 = 566000.0", "C10 = -866000.0", "initial shear modulus"),
    ("bulk_to_shear = 1000.0", "bulk_to_shear = 10.0", "bulk_to_shear must be >= 100"),
])
def test_impossible_card_values(old, new, says, tmp_path):
    from workbench.materials.card import read_card

    card = tmp_path / "c.toml"
    card.write_text((REPO / "fe_models/coupons/materials/tread_yeoh.toml").read_text().replace(old, new))
    with pytest.raises(InputError, match=says):
        read_card(card)


@pytest.mark.parametrize("argv,says", [
    (["materials", "fit", "--uniaxial", str(TENSILE), "--density", "-1 g/cm^3"],
     "--density must be a positive density"),
    (["ttc", "fit", "RUN", "--fnomin", "0 lbf"], "--fnomin must be a positive force"),
    (["ttc", "fit", "RUN", "--nompres", "-10 psi"], "--nompres must be a positive pressure"),
    (["ttc", "fit", "RUN", "--unloaded-radius", "0 in"], "--unloaded-radius must be a positive length"),
    (["ttc", "curves", "RUN", "--pressure", "0 kPa"], "--pressure must be a positive pressure"),
    (["ttc", "curves", "RUN", "--fz", "-150 lbf"], "--fz must be a positive force"),
])
def test_impossible_options(argv, says, tmp_path, capsys):
    from workbench.synthetic.ttc import SyntheticRunSpec, generate_run, write_dat

    run = str(write_dat(generate_run(SyntheticRunSpec(seed=5)), tmp_path / "r.dat", "USCS"))
    _fails(capsys, [run if a == "RUN" else a for a in argv], says)


@pytest.mark.parametrize("header,says", [("# pressure: 0 psi", "pressure must be positive"),
                                         ("# pressure: -10 psi", "pressure must be positive")])
def test_load_deflection_impossible_pressure(header, says, tmp_path):
    from workbench.io.loaddeflection import read_load_deflection

    path = tmp_path / "run.csv"
    path.write_text(f"# session: 1\n{header}\n# control: DC\n# speed: 0.2 in/min\n"
                    "Deflection (in),Load (lbf)\n0,0\n0.1,40\n0.2,80\n0.1,40\n")
    with pytest.raises(InputError, match=rf"^{path}:2: {says}"):
        read_load_deflection(path)


def test_ttc_negative_pressure_and_radius_refused(tmp_path):
    from workbench.io.ttc import read_ttc
    from workbench.synthetic.ttc import SyntheticRunSpec, generate_run, write_dat

    path = write_dat(generate_run(SyntheticRunSpec(seed=6)), tmp_path / "r.dat", "SI")
    lines = path.read_text().splitlines()
    names = lines[1].split("\t")
    for channel in ("P", "RL"):
        k = names.index(channel)
        bad = lines[:3] + ["\t".join(f"{-abs(float(c)):.8g}" if i == k else c
                                     for i, c in enumerate(r.split("\t"))) for r in lines[3:]]
        out = tmp_path / f"bad_{channel}.dat"
        out.write_text("\n".join(bad) + "\n")
        with pytest.raises(InputError, match=rf"\[{channel}\]: median .* is not positive"):
            read_ttc(out)


def test_missing_lab_data_folder_does_not_fall_back(tmp_path, monkeypatch, capsys):
    from workbench.catalogue.datasets import lab_data_root

    monkeypatch.chdir(REPO)          # ./lab_data exists here: the old code fell back to it
    _fails(capsys, ["datasets", "--lab-data", str(tmp_path / "nope"), "list"],
           f"{tmp_path / 'nope'}: --lab-data: no such lab-data folder")
    _fails(capsys, ["materials", "fit", "--uniaxial", "hoosier_lc0/tensile", "--lab-data",
                    str(tmp_path / "nope")], "--lab-data: no such lab-data folder")
    monkeypatch.setenv("WORKBENCH_LAB_DATA", str(tmp_path / "gone"))
    with pytest.raises(InputError, match="WORKBENCH_LAB_DATA: no such lab-data folder"):
        lab_data_root()


def test_tension_data_that_never_stretch(tmp_path):
    from workbench.io.tensile import read_tensile

    lines = TENSILE.read_text().splitlines()
    first = lines.index("(s),(mm),(N)") + 1
    flipped = [f"{t},{-abs(float(e))!r},{f}" for t, e, f in (ln.split(",") for ln in lines[first:])]
    path = tmp_path / "compression.csv"
    path.write_text("\n".join(lines[:first] + flipped) + "\n")
    with pytest.raises(InputError, match=r"stretch never exceeds 1 .*uniaxial tension data"):
        read_tensile(path)


# -- duplicates -----------------------------------------------------------------------------------

def test_two_fy_channels_refused(tmp_path):
    from workbench.io.ttc import read_ttc
    from workbench.synthetic.ttc import SyntheticRunSpec, generate_run, write_dat

    path = write_dat(generate_run(SyntheticRunSpec(seed=7)), tmp_path / "r.dat", "SI")
    lines = path.read_text().splitlines()
    k = lines[1].split("\t").index("FY")
    lines[1] += "\tFY"                    # a second FY: the old reader took the last one
    lines[2] += "\tN"
    lines[3:] = [r + "\t" + r.split("\t")[k] for r in lines[3:]]
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(InputError, match=rf"^{path}:2 \[FY\]: channel appears twice"):
        read_ttc(path)


def test_two_load_columns_refused(tmp_path):
    from workbench.io.tensile import read_tensile

    path = tmp_path / "two_loads.csv"
    path.write_text("Extension (mm),Load (N),Force (N)\n0,0,0\n1,2,2.1\n2,4,4.1\n")
    with pytest.raises(InputError, match="two force columns, 'Load \\(N\\)' and 'Force \\(N\\)'"):
        read_tensile(path, mode="uniaxial")


# -- a failed command leaves nothing behind ------------------------------------------------------

def test_failed_write_leaves_no_temporary_file(tmp_path):
    from workbench.records import write_atomic

    target = tmp_path / "result.json"
    with pytest.raises(UnicodeEncodeError):
        write_atomic(target, "\udcff")          # not encodable: the write fails half-way
    assert list(tmp_path.iterdir()) == []
    (tmp_path / "folder").mkdir()
    with pytest.raises(InputError, match="is a folder, expected an output file name"):
        write_atomic(tmp_path / "folder", "x")
    assert list((tmp_path / "folder").iterdir()) == [] and len(list(tmp_path.iterdir())) == 1


def test_unknown_stage_refused_before_anything_is_written(tmp_path, capsys):
    out = tmp_path / "report"
    _fails(capsys, ["reproduce", "hoosier_lc0", "--out", str(out), "--stages", "rubber,nonsense"],
           "unknown stage(s) nonsense (known: rubber,")
    assert not out.exists()


# -- consistent CLI -------------------------------------------------------------------------------

def test_equibiaxial_flag_named_as_the_mode(capsys):
    treloar = REPO.parent / "shared/data/treloar_1944/treloar1944_equibiaxial_tension.csv"
    if not treloar.is_file():
        pytest.skip("Treloar's data not in this checkout")
    assert main(["materials", "fit", "--equibiaxial", str(treloar), "--model", "neo_hookean",
                 "--json"]) == 0
    assert list(json.loads(capsys.readouterr().out)["modes"]) == ["equibiaxial"]
    _fails(capsys, ["materials", "fit", "--biaxial", str(treloar)], "unrecognized arguments")


def test_ttc_load_filter_is_fz_and_angles_need_units(tmp_path, capsys):
    from workbench.synthetic.ttc import SyntheticRunSpec, generate_run, write_dat

    run = str(write_dat(generate_run(SyntheticRunSpec(seed=8)), tmp_path / "r.dat", "USCS"))
    _fails(capsys, ["ttc", "curves", run, "--load", "150 lbf"], "unrecognized arguments: --load")
    _fails(capsys, ["ttc", "curves", run, "--ia", "0"], "--ia: quantity '0' has no unit")
    _fails(capsys, ["ttc", "inspect", run, "--warmup", "45"], "--warmup: quantity '45' has no unit")
    assert main(["ttc", "curves", run, "--fz", "150 LBF", "--ia", "0 DEG", "--json"]) == 0
    curves = json.loads(capsys.readouterr().out)["curves"]
    assert len(curves) == 3 and all(abs(c["load_N"] - 667.2) < 10 for c in curves)


def test_dic_scale_needs_a_unit(tmp_path, capsys):
    field = tmp_path / "F.csv"
    field.write_text("x_px,y_px,u_px,v_px,exx,eyy,exy\n0,0,0,0,0,0,0\n8,0,0.1,0,0.01,0,0\n")
    _fails(capsys, ["dic", "plot", str(field), "--scale", "0.05", "--out", str(tmp_path / "p.png")],
           "--scale (length per pixel): quantity '0.05' has no unit")
    _fails(capsys, ["dic", "plot", str(field), "--scale", "-0.05 mm", "--out",
                    str(tmp_path / "p.png")], "must be a positive length")


def test_dic_options_refused_before_any_work(tmp_path, capsys):
    from workbench.dic.images import write_image

    ref = write_image(tmp_path / "ref.png", np.random.default_rng(2).integers(0, 255, (64, 64)))
    # one line: refused before the correlation (whose progress bar would be a second line)
    _fails(capsys, ["dic", "run", str(ref), str(ref), "--strain-window", "4", "--out",
                    str(tmp_path / "F.csv")], "strain window must be an odd number")
    _fails(capsys, ["dic", "synth", str(tmp_path / "s"), "--seed", "-3"], "--seed must be >= 0")
    _fails(capsys, ["dic", "synth", str(tmp_path / "s"), "--noise", "-1"], "--noise (grey levels)")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ref.png"]


def test_units_ignore_case_where_it_is_not_needed():
    from workbench.units import parse_quantity

    assert parse_quantity("10 PSI", "pressure") == parse_quantity("10 psi", "pressure")
    assert parse_quantity("3 KPA", "pressure") == 3000.0
    assert parse_quantity("150 LBF", "force") == pytest.approx(667.233, rel=1e-5)
    with pytest.raises(InputError, match="unknown unit 'mPa'"):   # millipascal is not MPa
        parse_quantity("2 mPa", "pressure")


#: the commands of this issue's CLI part (others' commands have their own tests)
MY_COMMANDS = (("datasets",), ("materials",),
               ("dic",), ("ttc",), ("reproduce",))


def _actions(parser, path=()):
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield from _actions(sub, path + (name,))
        elif not isinstance(action, (argparse._HelpAction, argparse._VersionAction)):
            yield path, action


def test_every_argument_has_help():
    missing = [f"{' '.join(p)} {a.dest}" for p, a in _actions(build_parser())
               if any(p[:len(m)] == m for m in MY_COMMANDS) and not a.help]
    assert missing == []


def test_stages_help_lists_the_stages_and_exit_codes_are_documented():
    from workbench.pipeline import stage_names

    parser = build_parser()
    stages = next(a for p, a in _actions(parser) if p == ("reproduce",) and a.dest == "stages")
    assert all(name in stages.help for name in stage_names())
    text = parser.format_help()
    assert "exit codes:" in text and "0  done" in text and "1  a solve or fit that failed" in text
    assert "2  bad input" in text
    assert SolverError("x").exit_code == 1 and InputError("x").exit_code == 2
    readme = (REPO / "README.md").read_text()
    assert "Exit codes" in readme and "1 a solve or fit that failed" in readme


def test_ttc_fit_shows_a_fit_without_writing_a_tir(tmp_path, capsys, monkeypatch):
    from workbench.synthetic.ttc import SyntheticRunSpec, generate_run, write_dat

    run = write_dat(generate_run(SyntheticRunSpec(seed=9)), tmp_path / "r.dat", "USCS")
    monkeypatch.chdir(tmp_path)
    code = main(["ttc", "fit", str(run), "--json"])
    result = json.loads(capsys.readouterr().out)
    assert code in (0, 1) and result["tir"] is None and result["curve_errors"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.dat"]


def test_defaults_resolve_through_the_catalogue(tmp_path, monkeypatch):
    from workbench.catalogue.datasets import fe_models_root, lab_data_root

    monkeypatch.chdir(tmp_path)                 # no lab_data or fe_models here
    monkeypatch.delenv("WORKBENCH_LAB_DATA", raising=False)
    monkeypatch.delenv("WORKBENCH_FE_MODELS", raising=False)
    assert lab_data_root() == (REPO / "lab_data").resolve()
    assert fe_models_root() == (REPO / "fe_models").resolve()
    own = tmp_path / "lab"
    shutil.copytree(REPO / "fe_models" / "coupons", tmp_path / "fe_models" / "coupons")
    own.mkdir()
    assert fe_models_root(lab_data=own) == (tmp_path / "fe_models").resolve()


def test_values_starting_with_a_minus_are_values(capsys):
    """'--slip-angle -12:12:2' (the issue's own form) parses as a value on every command, not as
    an unknown option (argparse alone accepts only plain negative numbers)."""
    from workbench.cli import build_parser

    args = build_parser().parse_args(["tire", "roll", "fe_models/hoosier_lc0", "--slip-angle",
                                      "-12:12:2", "--slip-ratio", "-0.15:0.15:0.025"])
    assert (args.slip_angle, args.slip_ratio) == ("-12:12:2", "-0.15:0.15:0.025")
    args = build_parser().parse_args(["ttc", "curves", "run.dat", "--ia", "-1deg"])
    assert args.ia == "-1deg"


@pytest.mark.parametrize("old, new, message", [
    ("pieces_outer = 8 ", 'pieces_outer = "eight" ', "[profile] pieces_outer must be an integer"),
    ('tread = "materials/rubber.toml"', "tread = 3", "[regions] tread must be a string"),
    ('cord_card = "materials/carcass_cord.toml"', "cord_card = 1", "[carcass] cord_card must be a string"),
])
def test_tire_toml_wrong_types_are_one_line(tmp_path, capsys, old, new, message):
    """Wrong-typed tire.toml values found as tracebacks (issue 13): one line naming the file and
    key, exit 2."""
    import shutil

    from workbench.cli import main

    model = tmp_path / "tire"
    shutil.copytree("fe_models/hoosier_lc0", model)
    toml = model / "tire.toml"
    text = toml.read_text()
    assert old in text
    toml.write_text(text.replace(old, new, 1))
    assert main(["tire", "mass", str(model)]) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and "tire.toml" in err and "\n" not in err
