"""Every reader against malformed input, through the command a user would run.

For each reader a valid file is mutated into: empty, binary, truncated, NaN/inf, wrong type,
duplicate channel, physically impossible value, a folder where the file is expected, and an
unreadable file. Each case must end with exit code 2, exactly one line on stderr naming the
file, nothing on stdout, and no output file (nor a temporary one) left behind.

"Unreadable" is a dangling symbolic link: these tests may run as root, and root reads a
chmod-000 file anyway. Cases that do not apply to a format are absent from its table, with the
reason beside it. The load-deflection reader has no command of its own (only ``workbench
reproduce``'s FE stage reaches it), so it is called directly: one-line InputError naming the file.
tire.toml is read through the same TOML reader: its file-level faults are here, the types and
values of its keys in the tire model's own tests.
"""

from __future__ import annotations

import os
import re
import shutil
from pathlib import Path

import numpy as np
import pytest

from workbench.cli import main
from workbench.errors import InputError

REPO = Path(__file__).resolve().parent.parent
CASES = ("empty", "binary", "truncated", "nan", "wrong_type", "duplicate", "impossible",
         "folder", "unreadable")
BINARY = bytes(np.random.default_rng(13).integers(0, 256, 4096, dtype=np.uint8)) + b"\x00"


# -- mutations of text files --------------------------------------------------------------------

def _data_lines(text: str, first: int) -> tuple[list[str], list[int]]:
    lines = text.splitlines()
    return lines, [i for i in range(first, len(lines)) if lines[i].strip()]


def _replace_cell(text: str, first: int, col: int, value: str, sep: str = ",", row: int = 5) -> str:
    lines, data = _data_lines(text, first)
    cells = lines[data[row]].split(sep)
    cells[col] = value
    lines[data[row]] = sep.join(cells)
    return "\n".join(lines) + "\n"


def _map_column(text: str, first: int, col: int, fn, sep: str = ",") -> str:
    lines, data = _data_lines(text, first)
    for i in data:
        cells = lines[i].split(sep)
        cells[col] = f"{fn(float(cells[col])):.9g}"
        lines[i] = sep.join(cells)
    return "\n".join(lines) + "\n"


def _add_copy(text: str, heads: dict[int, str], first: int, col: int, sep: str = ",") -> str:
    """A second column of the same name: ``heads`` maps a header line (names, units) to what
    to append to it; every data row repeats its cell ``col`` (so nothing else is wrong)."""
    lines, data = _data_lines(text, first)
    for i, extra in heads.items():
        lines[i] += sep + extra
    for i in data:
        lines[i] += sep + lines[i].split(sep)[col]
    return "\n".join(lines) + "\n"


def _truncate_after_last(text: str, sep: str = ",") -> str:
    """Cut inside the last row: after its last separator, so the row lacks its last cell."""
    return text[:text.rstrip().rindex(sep) + 1]


def _replace_line(text: str, index: int, new: str) -> str:
    lines = text.splitlines()
    lines[index] = new
    return "\n".join(lines) + "\n"


# -- the readers: a valid file, its mutations, and the command that reads it ----------------------

def _tensile_template() -> str:
    return (REPO / "lab_data/hoosier_lc0/tensile/TR-1_session2.csv").read_text()


TENSILE_FIRST = 15          # first data line (0-based): header block, names, units
TENSILE = {
    "truncated": lambda t: _truncate_after_last(t),
    "nan": lambda t: _replace_cell(t, TENSILE_FIRST, 2, "nan"),
    "wrong_type": lambda t: _replace_cell(t, TENSILE_FIRST, 1, "0.1x"),
    "duplicate": lambda t: t.replace("Time,Extension,Load\n(s),(mm),(N)",
                                     "Time,Extension,Load,Load\n(s),(mm),(N),(N)"),
    # compression where tension is asked: the stretch never exceeds 1
    "impossible": lambda t: _map_column(t, TENSILE_FIRST, 1, lambda e: -abs(e)),
}

VISCO_TEXT = "time_s,relaxation_ratio\n" + "".join(
    f"{t:.6g},{0.5 + 0.5 * np.exp(-t / 2.0):.6g}\n" for t in np.linspace(0, 20, 41))
VISCO = {
    "truncated": lambda t: _truncate_after_last(t),
    "nan": lambda t: _replace_cell(t, 1, 1, "inf"),
    "wrong_type": lambda t: _replace_cell(t, 1, 0, "ten"),
    "duplicate": lambda t: _add_copy(t, {0: "relaxation_ratio"}, 1, 1),
    "impossible": lambda t: _map_column(t, 1, 1, lambda r: 1.5 * r),   # G(t)/G0 above 1
}

DIC_TEXT = "x_px,y_px,u_px,v_px,exx,eyy,exy,corr\n" + "".join(
    f"{x},{y},{0.01 * x:.6g},{-0.003 * y:.6g},0.01,-0.003,0,0.99\n"
    for y in range(8, 72, 8) for x in range(8, 72, 8))
DIC = {   # an empty last cell would be a failed point's corr: cut two cells
    "truncated": lambda t: _truncate_after_last(_truncate_after_last(t)[:-1]),
    "nan": lambda t: _replace_cell(t, 1, 4, "inf"),     # NaN marks a failed point: allowed
    "wrong_type": lambda t: _replace_cell(t, 1, 2, "0,1"),
    "duplicate": lambda t: _add_copy(t, {0: "exx"}, 1, 4),
    "impossible": lambda t: _replace_cell(t, 1, 7, "1.7"),   # a ZNCC above 1
}

TTC_FIRST = 3
TTC = {
    "truncated": lambda t: t.rstrip()[:-3],
    "nan": lambda t: _replace_cell(t, TTC_FIRST, 9, "nan", sep="\t"),
    "wrong_type": lambda t: _replace_cell(t, TTC_FIRST, 9, "abc", sep="\t"),
    "duplicate": lambda t: _add_copy(t, {1: "FY", 2: "lb"}, TTC_FIRST, 9, sep="\t"),
    "impossible": lambda t: _map_column(t, TTC_FIRST, 7, lambda p: -p, sep="\t"),  # P < 0
}


def _card_text() -> str:
    return (REPO / "fe_models/coupons/materials/tread_yeoh.toml").read_text()


CARD = {
    "truncated": lambda t: t[:t.index('name = "hoosier_tread"') + 12],
    "nan": lambda t: t.replace("C10 = 566000.0", "C10 = nan"),
    "wrong_type": lambda t: t.replace("density_kg_per_m3 = 1122.0", 'density_kg_per_m3 = "heavy"'),
    "duplicate": lambda t: t.replace("C20 = -422000.0", "C20 = -422000.0\nC20 = 1.0"),
    "impossible": lambda t: t.replace("density_kg_per_m3 = 1122.0", "density_kg_per_m3 = -1122.0"),
}


def _coupon_text() -> str:
    return (REPO / "fe_models/coupons/tc0d.toml").read_text()


COUPON = {
    "truncated": lambda t: t[:t.index('thickness = "4.7 mm"') + 15],
    "nan": lambda t: t.replace("angles_deg = [30.0, -30.0]", "angles_deg = [nan, -30.0]"),
    "wrong_type": lambda t: t.replace("n_steps = 8", 'n_steps = "eight"'),
    "duplicate": lambda t: t.replace('gauge_width = "6 mm"', 'gauge_width = "6 mm"\ngauge_width = "7 mm"'),
    "impossible": lambda t: t.replace('thickness = "4.7 mm"', 'thickness = "-4.7 mm"'),
}


def _dataset_text(csv: Path) -> str:
    from workbench.records import sha256_file

    return ('[dataset]\ntitle = "TR-1"\nsynthetic = true\nsource = "test"\nformat = "tensile"\n'
            f'[[files]]\npath = "{csv.name}"\nsha256 = "{sha256_file(csv)}"\n')


DATASET = {
    "truncated": lambda t: t[:t.index("source =") + 10],
    "nan": lambda t: t.replace('title = "TR-1"', "title = nan"),
    "wrong_type": lambda t: re.sub(r'sha256 = "[0-9a-f]+"', "sha256 = 123", t),
    "duplicate": lambda t: t + t[t.index("[[files]]"):],     # the same file listed twice
    "impossible": lambda t: re.sub(r'sha256 = "[0-9a-f]+"', 'sha256 = "not-a-digest"', t),
}


def _mat_mutation(case: str):
    import scipy.io

    def mutate(src: Path, dst: Path) -> None:
        mat = scipy.io.loadmat(str(src), squeeze_me=True, struct_as_record=False)
        out = {k: v for k, v in mat.items() if not k.startswith("__")}
        names = list(mat["channel"].name)
        out["channel"] = {"name": np.array(names, dtype=object),
                          "units": np.array(list(mat["channel"].units), dtype=object)}
        if case == "nan":
            out["FY"] = np.where(np.arange(out["FY"].size) == 7, np.nan, out["FY"])
        elif case == "wrong_type":           # a channel holding strings
            out["FY"] = np.array(["n/a"] * out["FY"].size, dtype=object)
        elif case == "duplicate":      # a second FY entry in the channel list
            out["channel"] = {"name": np.array(names + ["FY"], dtype=object),
                              "units": np.array(list(mat["channel"].units) + ["N"], dtype=object)}
        elif case == "impossible":
            out["P"] = -np.abs(out["P"])
        scipy.io.savemat(str(dst), out)
        if case == "truncated":
            dst.write_bytes(src.read_bytes()[:src.stat().st_size // 2])

    return mutate


# -- the table: reader -> (file name, template writer, text mutations, argv) ----------------------

@pytest.fixture(scope="module")
def templates(tmp_path_factory):
    from workbench.synthetic.ttc import SyntheticRunSpec, generate_run, write_dat, write_mat

    d = tmp_path_factory.mktemp("templates")
    run = generate_run(SyntheticRunSpec(seed=41))
    write_dat(run, d / "run.dat", "USCS")
    write_mat(run, d / "run.mat", "SI")
    return d


def _place(kind: str, case: str, folder: Path, templates: Path) -> tuple[Path, list[str]]:
    """Write the ``case`` of reader ``kind`` into ``folder``; return (the bad file, argv)."""
    out = folder / "out"
    text_mutations = {"tensile": (TENSILE, _tensile_template, "TR-1.csv"),
                      "viscoelastic": (VISCO, lambda: VISCO_TEXT, "relaxation.csv"),
                      "dic-export": (DIC, lambda: DIC_TEXT, "FIELDS.csv"),
                      "ttc-dat": (TTC, lambda: (templates / "run.dat").read_text(), "run.dat"),
                      "card": (CARD, _card_text, "rubber.toml"),
                      "coupon": (COUPON, _coupon_text, "coupon.toml"),
                      "ttc-mat": (None, None, "run.mat"),
                      "dataset": (DATASET, None, "dataset.toml")}
    mutations, template, name = text_mutations[kind]
    bad = folder / name
    if kind == "coupon":
        template = lambda: _coupon_text().replace(   # noqa: E731
            "materials/", str(REPO / "fe_models/coupons/materials") + "/")
    if kind == "card":          # a coupon model that reads the bad card
        coupon = _coupon_text().replace("materials/tread_yeoh.toml", name).replace(
            "materials/carcass_cord.toml", str(REPO / "fe_models/coupons/materials/carcass_cord.toml"))
        (folder / "coupon.toml").write_text(coupon)
    if kind == "dataset":
        csv = folder / "TR-1.csv"
        csv.write_text(_tensile_template())
        template = lambda: _dataset_text(csv)     # noqa: E731
    if case == "empty":
        bad.write_bytes(b"")
    elif case == "binary":
        bad.write_bytes(BINARY)
    elif case == "folder":
        bad.mkdir()
        (bad / "inside.txt").write_text("a folder where a file is expected\n")
    elif case == "unreadable":
        bad.symlink_to(folder / "no-such-target")
    elif kind == "ttc-mat":
        _mat_mutation(case)(templates / "run.mat", bad)
    else:
        bad.write_text(mutations[case](template()))
    argv = {
        "tensile": ["materials", "fit", "--uniaxial", str(bad), "--out", str(out / "card.toml")],
        "viscoelastic": ["materials", "prony", str(bad), "--out", str(out / "prony.csv")],
        "dic-export": ["dic", "plot", str(bad), "--out", str(out / "field.png")],
        "ttc-dat": ["ttc", "fit", str(bad), "--tir", str(out / "fit.tir")],
        "ttc-mat": ["ttc", "fit", str(bad), "--tir", str(out / "fit.tir")],
        "card": ["coupon", "simulate", str(folder / "coupon.toml"), "--vtu", str(out / "c.vtu")],
        "coupon": ["coupon", "simulate", str(bad), "--vtu", str(out / "c.vtu")],
        "dataset": ["materials", "fit", "--uniaxial", str(folder), "--out", str(out / "card.toml")],
    }[kind]
    return bad, argv


READERS = ("tensile", "viscoelastic", "dic-export", "ttc-dat", "ttc-mat", "card", "coupon",
           "dataset")


@pytest.mark.parametrize("case", CASES)
@pytest.mark.parametrize("kind", READERS)
def test_reader_refuses_in_one_line(kind, case, tmp_path, templates, capsys):
    bad, argv = _place(kind, case, tmp_path, templates)
    code = main(argv)
    out, err = capsys.readouterr()
    assert code == 2, (kind, case, err)
    assert out == "" and err.count("\n") == 1 and err.startswith("workbench: error: "), err
    assert str(bad) in err, err
    assert "Traceback" not in err
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())


def test_dataset_toml_that_is_a_folder(tmp_path, capsys):
    lab = tmp_path / "lab"
    (lab / "rubber" / "dataset.toml").mkdir(parents=True)
    assert main(["datasets", "--lab-data", str(lab), "list"]) == 2
    out, err = capsys.readouterr()
    assert out == "" and err.count("\n") == 1
    assert f"{lab / 'rubber' / 'dataset.toml'}: is a folder, expected a TOML file" in err


@pytest.mark.parametrize("case", ("empty", "binary", "truncated", "folder", "unreadable"))
def test_images_refused_in_one_line(case, tmp_path, capsys):
    """DIC images: NaN, wrong type, duplicate channel and impossible values have no meaning
    for an 8-bit picture; the file-level cases do."""
    from workbench.dic.images import write_image

    good = write_image(tmp_path / "ref.png", np.random.default_rng(1).integers(0, 255, (64, 64)))
    bad = tmp_path / "def.png"
    if case == "empty":
        bad.write_bytes(b"")
    elif case == "binary":
        bad.write_bytes(BINARY)
    elif case == "truncated":
        bad.write_bytes(good.read_bytes()[:40])
    elif case == "folder":
        bad.mkdir()
    else:
        bad.symlink_to(tmp_path / "missing.png")
    code = main(["dic", "run", str(good), str(bad), "--out", str(tmp_path / "out" / "F.csv")])
    out, err = capsys.readouterr()
    assert code == 2 and out == "" and err.count("\n") == 1 and str(bad) in err, err
    assert not (tmp_path / "out").exists()


LD_TEXT = ("# session: 1\n# pressure: 10 psi\n# control: DC\n# speed: 0.2 in/min\n"
           "Time (s),Deflection (in),Load (lbf)\n"
           + "".join(f"{t:.1f},{d:.5f},{400 * d:.3f}\n" for t, d in
                     zip(np.arange(9.0), [0, .05, .1, .15, .2, .15, .1, .05, 0])))
LOAD_DEFLECTION = {
    "empty": lambda p: p.write_bytes(b""),
    "binary": lambda p: p.write_bytes(BINARY),
    "truncated": lambda p: p.write_text(_truncate_after_last(LD_TEXT)),
    "nan": lambda p: p.write_text(_replace_cell(LD_TEXT, 5, 2, "nan", row=3)),
    "wrong_type": lambda p: p.write_text(LD_TEXT.replace("10 psi", "ten psi")),
    "duplicate": lambda p: p.write_text(LD_TEXT.replace("Time (s)", "Load (N)")),
    "impossible": lambda p: p.write_text(LD_TEXT.replace("10 psi", "-10 psi")),
    "folder": lambda p: p.mkdir(),
    "unreadable": lambda p: p.symlink_to(p.parent / "missing.csv"),
}


@pytest.mark.parametrize("case", CASES)
def test_load_deflection_reader_refuses_in_one_line(case, tmp_path):
    from workbench.io.loaddeflection import read_load_deflection

    good = tmp_path / "good.csv"
    good.write_text(LD_TEXT)
    assert read_load_deflection(good).pressure_Pa == pytest.approx(68947.57, rel=1e-6)
    bad = tmp_path / "run.csv"
    LOAD_DEFLECTION[case](bad)
    with pytest.raises(InputError) as info:
        read_load_deflection(bad)
    message = str(info.value)
    assert "\n" not in message and message.startswith(str(bad)), message


@pytest.mark.parametrize("kind", READERS)
def test_the_templates_are_valid(kind, tmp_path, templates):
    """The unmutated files read: every failure above comes from its mutation."""
    from workbench.catalogue.datasets import load_dataset
    from workbench.coupon.model import read_coupon
    from workbench.io.dicexport import read_dic_export
    from workbench.io.tensile import read_tensile
    from workbench.io.ttc import read_ttc
    from workbench.io.viscoelastic import read_viscoelastic
    from workbench.materials.card import read_card

    folder = tmp_path
    readers = {"tensile": (read_tensile, _tensile_template, "a.csv"),
               "viscoelastic": (read_viscoelastic, lambda: VISCO_TEXT, "a.csv"),
               "dic-export": (read_dic_export, lambda: DIC_TEXT, "a.csv"),
               "ttc-dat": (read_ttc, lambda: (templates / "run.dat").read_text(), "a.dat"),
               "card": (read_card, _card_text, "a.toml"),
               "coupon": (read_coupon, lambda: _coupon_text().replace(
                   "materials/", str(REPO / "fe_models/coupons/materials") + "/"), "a.toml")}
    if kind == "ttc-mat":
        assert read_ttc(templates / "run.mat").n_samples > 100
        return
    if kind == "dataset":
        csv = folder / "TR-1.csv"
        csv.write_text(_tensile_template())
        (folder / "dataset.toml").write_text(_dataset_text(csv))
        assert load_dataset(folder / "dataset.toml").files[0].path == "TR-1.csv"
        return
    read, template, name = readers[kind]
    (folder / name).write_text(template())
    assert read(folder / name) is not None
    assert os.listdir(folder) == [name]


@pytest.mark.parametrize("case", ("empty", "binary", "truncated", "folder", "unreadable",
                                  "file_for_folder"))
def test_tire_toml_file_faults_in_one_line(case, tmp_path, capsys):
    """tire.toml as a file (through workbench.tomlfile); its keys' types and values are the tire
    model's own tests (tests/test_tire_section.py)."""
    model = tmp_path / "tire"
    shutil.copytree(REPO / "fe_models/hoosier_lc0", model)
    toml = model / "tire.toml"
    text = toml.read_text()
    toml.unlink()
    if case == "empty":
        toml.write_bytes(b"")
    elif case == "binary":
        toml.write_bytes(BINARY)
    elif case == "truncated":                       # inside a quoted string: not TOML
        toml.write_text(text[:text.index('"18.0 in"') + 4])
    elif case == "folder":
        toml.mkdir()
    elif case == "unreadable":
        toml.symlink_to(tmp_path / "nowhere.toml")
    else:
        toml.write_text(text)
    given = toml if case == "file_for_folder" else model
    code = main(["tire", "mesh", str(given), "--out", str(tmp_path / "out" / "mesh.vtu")])
    out, err = capsys.readouterr()
    assert code == 2 and out == "" and err.count("\n") == 1 and str(toml) in err, err
    assert not (tmp_path / "out").exists()
