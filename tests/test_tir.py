"""TNO .tir writer and reader: exact round trip, TNO layout, and one-line errors."""

import re

import numpy as np
import pytest

from workbench.errors import InputError
from workbench.synthetic.ttc import synthetic_tire
from workbench.validation.magic_formula import MFParameters, fx0, fy0, mz0
from workbench.validation.tir import parse_tir, read_tir
from workbench.validation.tir_writer import tir_text, write_tir

ALPHA = np.radians(np.linspace(-15, 15, 61))
KAPPA = np.linspace(-0.3, 0.3, 61)


def _forces(p: MFParameters):
    v = p.values()
    out = []
    for fz, g, pr in ((500.0, 0.0, 6.9e4), (900.0, 0.035, 8.3e4)):
        out += [fy0(v, p.fittyp, fz, ALPHA, g, pr), mz0(v, p.fittyp, fz, ALPHA, g, pr),
                fx0(v, p.fittyp, fz, KAPPA, g, pr)]
    return out


@pytest.mark.parametrize("fittyp", [61, 52])
def test_written_tir_reread_gives_identical_forces(tmp_path, fittyp):
    tire = synthetic_tire()
    if fittyp == 52:
        tire = MFParameters(fittyp=52, fnomin_N=tire.fnomin_N, unloaded_radius_m=tire.unloaded_radius_m,
                            nompres_Pa=0.0, longvl_m_per_s=tire.longvl_m_per_s,
                            coefficients={**tire.coefficients, "PHY3": 0.003, "LGAY": 0.9})
    tire = tire.with_coefficients(PCY1=1.0 / 3.0 + 1.1)      # a value that needs all 17 digits
    path = write_tir(tire, tmp_path / "fit.tir", comments=("round-trip test",))
    back = read_tir(path)
    for a, b in zip(_forces(tire), _forces(back)):
        assert np.array_equal(a, b)
    assert back.fittyp == fittyp and back.fnomin_N == tire.fnomin_N
    assert tir_text(back) == tir_text(tire).replace("! : COMMENT : round-trip test\n", "")


def test_tno_layout(tmp_path):
    path = write_tir(synthetic_tire(), tmp_path / "a.tir")
    text = path.read_text()
    order = ["[MDI_HEADER]", "[UNITS]", "[MODEL]", "[DIMENSION]", "[OPERATING_CONDITIONS]",
             "[VERTICAL]", "[SCALING_COEFFICIENTS]", "[LONGITUDINAL_COEFFICIENTS]",
             "[LATERAL_COEFFICIENTS]", "[ALIGNING_COEFFICIENTS]"]
    positions = [text.index(s) for s in order]
    assert positions == sorted(positions)
    sec = parse_tir(path)
    assert sec["MODEL"]["FITTYP"] == 61 and sec["VERTICAL"]["FNOMIN"] == 800.0
    assert sec["DIMENSION"]["UNLOADED_RADIUS"] == 0.2286
    assert sec["UNITS"]["FORCE"] == "newton"
    assert sec["LATERAL_COEFFICIENTS"]["PKY1"] == -38.0
    assert sec["LATERAL_COEFFICIENTS"]["PKY5"] == 0.0          # defaults written explicitly
    assert sec["SCALING_COEFFICIENTS"]["LMUY"] == 1.0


SNIPPET = """[MDI_HEADER]
FILE_TYPE = 'tir'
! a comment line
[UNITS]
LENGTH = 'meter'
FORCE = 'newton'
ANGLE = 'radians'
MASS = 'kg'
TIME = 'second'
[MODEL]
FITTYP = 61   $ MF 6.1
LONGVL = 16.7
TYRESIDE = 'LEFT'
[DIMENSION]
UNLOADED_RADIUS = 0.3
[OPERATING_CONDITIONS]
NOMPRES = 220000
[VERTICAL]
FNOMIN = 4000
[SHAPE]
{radial width}
 1.0 0.0
 1.0 0.4
[LATERAL_COEFFICIENTS]
PCY1 = 1.3 $Shape factor
PDY1 = 1.1
PKY1 = -20
PKY2 = 1.5
PKY4 = 2
"""


def test_reads_tno_files_with_tables_and_comments(tmp_path):
    path = tmp_path / "tno.tir"
    path.write_text(SNIPPET)
    p = read_tir(path)
    assert (p.fittyp, p.fnomin_N, p.nompres_Pa, p.longvl_m_per_s) == (61, 4000.0, 220000.0, 16.7)
    assert p.coefficients["PKY1"] == -20.0
    assert p.sections["SHAPE"]["_table"] == ["{radial width}", " 1.0 0.0", " 1.0 0.4"]
    assert p.sections["MODEL"]["TYRESIDE"] == "LEFT"
    again = read_tir(write_tir(p, tmp_path / "again.tir"))
    assert again.sections["SHAPE"] == p.sections["SHAPE"]
    assert np.array_equal(fy0(p.values(), 61, 4000.0, ALPHA), fy0(again.values(), 61, 4000.0, ALPHA))


@pytest.mark.parametrize("change, fragment", [
    (("FORCE = 'newton'", "FORCE = 'furlong_force'"), ":6: [UNITS] FORCE = 'furlong_force' is not supported"),
    (("LENGTH = 'meter'", "LENGTH = meter"), ":5: LENGTH: expected a number or a quoted string"),
    (("FITTYP = 61", "FITTYP = 7"), ":11: [MODEL] FITTYP 7 is not supported"),
    (("FNOMIN = 4000", ""), ":18: [VERTICAL] FNOMIN missing"),
    (("FNOMIN = 4000", "FNOMIN = -4000"), ":19: [VERTICAL] FNOMIN must be positive"),
    (("PCY1 = 1.3", "LMUY = 0\nPCY1 = 1.3"), ":25: LMUY = 0.0: must be non-zero"),
    (("PDY1 = 1.1", "PDY1 = one"), ":26: PDY1: expected a number"),
    (("PDY1 = 1.1", "PDY1 = 1.1.2"), ":26: PDY1: expected a number"),
    (("[VERTICAL]", "[VERTICAL"), ":18: bad section header"),
    (("[VERTICAL]\nFNOMIN = 4000\n", ""), ":27: section [VERTICAL] missing"),
    (("[UNITS]", "[UNIT]"), ":29: [UNITS] missing"),
    (("PKY1 = -20\nPKY2 = 1.5\nPKY4 = 2\n", "PKY1 ="), ":27: PKY1: expected a number or a quoted string, found ''"),
    (("PKY1 = -20\nPKY2 = 1.5\nPKY4 = 2\n", "PKY1 = -2"), None),   # truncated at a number: defaults
])
def test_bad_tir_files(tmp_path, change, fragment):
    """Truncated, wrong units, a coefficient that is not a number, a missing section: one line
    naming the file and the line (a missing entry: its section header; a missing section: the
    last line). A file cut after a whole number reads, and says which coefficients it lacks."""
    path = tmp_path / "bad.tir"
    path.write_text(SNIPPET.replace(*change))
    if fragment is None:
        p = read_tir(path)
        assert p.coefficients["PKY1"] == -2.0 and {"PKY2", "PKY4"} <= set(p.defaulted())
        return
    with pytest.raises(InputError) as exc:
        read_tir(path)
    msg = str(exc.value)
    assert msg.startswith(f"{path}:") and fragment in msg and "\n" not in msg


def test_trailing_comments_and_headerless_tables(tmp_path):
    """Comments after '$' or '!' on a line; a table without a {...} header line."""
    path = tmp_path / "c.tir"
    path.write_text(SNIPPET.replace("PDY1 = 1.1", "PDY1 = 1.1 ! peak friction")
                    .replace("TYRESIDE = 'LEFT'", "TYRESIDE = 'LEFT'   ! side $ of the bench")
                    .replace("{radial width}\n", "").replace(" 1.0 0.4", " 1.0 0.4  $ last row"))
    p = read_tir(path)
    assert p.coefficients["PDY1"] == 1.1 and p.sections["MODEL"]["TYRESIDE"] == "LEFT"
    assert p.sections["SHAPE"]["_table"] == [" 1.0 0.0", " 1.0 0.4  $ last row"]


@pytest.mark.parametrize("content, fragment", [
    (b"", ":1: no [SECTION] in the file"), (b"! only a comment\n", ":1: no [SECTION] in the file"),
    (b"\x00\x01\x02", ": binary content"), (b"PKY1 = 1\n[UNITS]\n", ":1: entry before the first [SECTION]")])
def test_not_a_tir_file(tmp_path, content, fragment):
    path = tmp_path / "x.tir"
    path.write_bytes(content)
    with pytest.raises(InputError, match=re.escape(f"{path}{fragment}")):
        read_tir(path)


def test_units_section_required(tmp_path):
    path = tmp_path / "no_units.tir"
    path.write_text(SNIPPET.replace("FORCE = 'newton'\n", ""))
    with pytest.raises(InputError, match=r"\[UNITS\] FORCE missing"):
        read_tir(path)
