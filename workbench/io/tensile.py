"""Tensile-frame exports -> :class:`TensileTest` records (SI), and :class:`StressStretch` curves.

Homogeneous modes (incompressible, loading direction 1):
``uniaxial`` (lambda, lambda^-1/2, lambda^-1/2), ``planar`` pure shear (lambda, 1, 1/lambda),
``equibiaxial`` (lambda, lambda, lambda^-2). Nominal stress is force over the undeformed
cross-section (width x thickness); stretch is 1 + extension / gauge length, or 1 + extensometer
strain when the file carries one.

Two file forms are read, both CSV (comma, semicolon or tab):

* raw frame export (Instron Bluehill style): a metadata block of ``key,value[,unit]`` lines
  (specimen, test mode, session, gauge length, width, thickness, rate, date, ...), usually a
  blank line, the column names (the first line naming two known columns), optionally a line of
  units in parentheses ``(s),(mm),(N)``, then the data;
* plain: one line of column names carrying their units (``stretch,nominal_stress_MPa``,
  ``extension_mm,force_N``, ``Load (N)``), then the data.

Columns are recognised by name, case-insensitively (:data:`COLUMN_ALIASES`). A column's unit
comes from the units line, else from its name, else from ``dataset.toml`` ``[columns]``;
otherwise it is an error. Geometry and mode come from the file header, else from the file's
``[[files]]`` entry, else from ``dataset.toml`` ``[specimen]`` / ``[test]``; the ``mode=``
argument must agree with them. Two sources that disagree are an error, never a choice.
"""

from __future__ import annotations

import csv
import dataclasses
import math
import re
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..records import Provenance, Record
from ..textfile import read_bytes
from ..units import dimension_of, parse_quantity, to_si
from .columns import split_unit

MODES = ("uniaxial", "planar", "equibiaxial")

#: spellings of the test modes found in frame exports and dataset.toml
MODE_ALIASES = {
    "uniaxial": "uniaxial", "uniaxial tension": "uniaxial", "tension": "uniaxial",
    "tensile": "uniaxial", "simple tension": "uniaxial",
    "planar": "planar", "planar tension": "planar", "pure shear": "planar", "pure_shear": "planar",
    "equibiaxial": "equibiaxial", "equibiaxial tension": "equibiaxial", "biaxial": "equibiaxial",
    "equi-biaxial": "equibiaxial",
}

#: column role -> physical dimension, and the names (normalised: lower case, single spaces)
COLUMN_DIMENSIONS = {"time": "time", "extension": "length", "force": "force",
                     "strain": "dimensionless", "stretch": "dimensionless", "stress": "pressure"}
COLUMN_ALIASES: dict[str, tuple[str, ...]] = {
    "time": ("time", "elapsed time", "test time", "total time"),
    "extension": ("extension", "crosshead", "crosshead position", "position", "displacement",
                  "elongation", "tensile extension", "crosshead extension"),
    "force": ("load", "force", "tensile load", "standard force", "tensile force"),
    "strain": ("strain", "extensometer strain", "extensometer", "strain 1", "nominal strain"),
    "stretch": ("stretch", "stretch ratio", "lambda"),
    "stress": ("nominal stress", "stress", "engineering stress", "tensile stress"),
}

#: metadata key -> names it goes by in a header block (normalised)
HEADER_ALIASES: dict[str, tuple[str, ...]] = {
    "specimen": ("specimen", "specimen id", "specimen label", "sample", "sample id"),
    "session": ("session", "test session", "session id"),
    "mode": ("mode", "test mode", "test type", "deformation mode"),
    "gauge_length": ("gauge length", "gage length", "initial gauge length", "extensometer gauge length"),
    "width": ("width", "specimen width", "gauge width"),
    "thickness": ("thickness", "specimen thickness"),
    "rate": ("rate", "rate 1", "test rate", "crosshead speed", "crosshead rate", "speed"),
    "date": ("date", "test date"),
    "synthetic": ("synthetic",),
}

_GEOMETRY = ("gauge_length", "width", "thickness")
_PAREN = re.compile(r"^\s*[\(\[](.*)[\)\]]\s*$")
_INLINE_UNIT = re.compile(r"^(.*?)\s*[\(\[]([^\)\]]*)[\)\]]\s*$")


def _norm(name: str) -> str:
    return " ".join(name.strip().lower().replace("_", " ").replace("-", " ").split())


def _lookup(aliases: dict[str, tuple[str, ...]], name: str) -> str | None:
    n = _norm(name)
    return next((key for key, names in aliases.items() if n in names), None)


@dataclasses.dataclass(frozen=True)
class StressStretch(Record):
    """A nominal-stress / stretch curve in one homogeneous mode: what a hyperelastic fit takes."""

    mode: str
    stretch: np.ndarray
    nominal_stress_Pa: np.ndarray
    label: str = ""
    provenance: Provenance = dataclasses.field(default_factory=Provenance)
    specimen: str = ""
    session: str = ""

    def __post_init__(self):
        if self.mode not in MODES:
            raise ValueError(f"mode must be one of {MODES}, got {self.mode!r}")


@dataclasses.dataclass(frozen=True)
class TensileTest(Record):
    """One tensile-frame run in SI, as recorded (time order), with its specimen geometry.

    Files that carry force carry ``force_N``, and the stress is made from it and the geometry
    (a stress column the frame software computed is kept in ``stress_Pa`` but not used); files
    that carry only nominal stress (Treloar's tables) may lack geometry (NaN).
    ``strain`` is the nominal strain of an extensometer, or stretch - 1 of a stretch column.
    """

    specimen: str
    session: str
    mode: str
    time_s: np.ndarray | None
    extension_m: np.ndarray | None
    force_N: np.ndarray | None
    strain: np.ndarray | None
    stress_Pa: np.ndarray | None
    gauge_length_m: float
    width_m: float
    thickness_m: float
    crosshead_rate_m_per_s: float          # NaN when the file and dataset.toml give none
    synthetic: bool
    date: str = ""
    provenance: Provenance = dataclasses.field(default_factory=Provenance)

    @property
    def stretch(self) -> np.ndarray:
        """lambda = 1 + strain (extensometer), else 1 + extension / gauge length."""
        if self.strain is not None:
            return 1.0 + np.asarray(self.strain)
        return 1.0 + np.asarray(self.extension_m) / self.gauge_length_m

    @property
    def nominal_stress_Pa(self) -> np.ndarray:
        """T = F / (w t), force over the undeformed cross-section (or the stress column of a
        file without force)."""
        if self.force_N is None:
            return np.asarray(self.stress_Pa)
        return np.asarray(self.force_N) / (self.width_m * self.thickness_m)

    @property
    def strain_rate_per_s(self) -> float:
        """Nominal strain rate = crosshead rate / gauge length (NaN when either is unknown)."""
        return self.crosshead_rate_m_per_s / self.gauge_length_m

    @property
    def label(self) -> str:
        return f"{self.specimen} session {self.session}" if self.session else self.specimen

    def curve(self) -> StressStretch:
        """The raw data as a stress-stretch curve (every sample, time order)."""
        return StressStretch(self.mode, self.stretch, self.nominal_stress_Pa, label=self.label,
                             provenance=self.provenance, specimen=self.specimen, session=self.session)


# --- reading ------------------------------------------------------------------------------------

@dataclasses.dataclass(frozen=True)
class _Column:
    role: str
    index: int
    name: str
    unit: str | None


def _text_lines(path: Path) -> list[str]:
    raw = read_bytes(path, "CSV file")
    if b"\x00" in raw:
        raise InputError("not a text CSV file (binary content)", path=path)
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        text = raw.decode("latin-1")   # Windows frame PCs write cp1252/latin-1 headers
    lines = text.splitlines()
    if not any(ln.strip() for ln in lines):
        raise InputError("empty file (expected a header and tensile data)", path=path)
    return lines


def _cells(line: str, delimiter: str) -> list[str]:
    return [c.strip() for c in next(csv.reader([line], delimiter=delimiter))]


def _delimiter(line: str) -> str:
    for d in ("\t", ";"):
        if d in line and "," not in line:
            return d
    return ","


def _is_number(cell: str) -> bool:
    try:
        float(cell)
    except ValueError:
        return False
    return True


def _split_header(lines: list[str]) -> tuple[dict[str, tuple[str, int]], int]:
    """The metadata block, if any: {key: (value text, line number)}, and the column line's index.

    The column line is the first line naming two recognised columns, else the last line of
    text before the first line of numbers (not counting a units line). Every non-blank line
    above it is a ``key,value[,unit]`` metadata line; keys are normalised, unknown keys kept.
    """
    first_data = next((i for i, ln in enumerate(lines)
                       if ln.strip() and _is_number(_cells(ln, _delimiter(ln))[0])), len(lines))
    text = [i for i in range(first_data) if lines[i].strip()]
    named = [i for i in text
             if sum(_role_of(c)[0] is not None for c in _cells(lines[i], _delimiter(lines[i]))) >= 2]
    if named:
        at = named[0]
    else:
        plain = [i for i in text if not all(not c or _PAREN.match(c)
                                            for c in _cells(lines[i], _delimiter(lines[i])))]
        at = plain[-1] if plain else (text[0] if text else 0)
    meta = {}
    for i in range(at):
        if lines[i].strip():
            c = _cells(lines[i], _delimiter(lines[i]))
            key = _lookup(HEADER_ALIASES, c[0]) or _norm(c[0])
            meta[key] = (" ".join(x for x in c[1:] if x), i + 1)
    return meta, at


def _role_of(name: str) -> tuple[str | None, str | None]:
    """(role, unit in the name) of a column name: ``Load (N)``, ``force_N``, ``Extension``."""
    m = _INLINE_UNIT.match(name)
    if m and _lookup(COLUMN_ALIASES, m.group(1)):
        return _lookup(COLUMN_ALIASES, m.group(1)), m.group(2).strip()
    role = _lookup(COLUMN_ALIASES, name)
    if role:
        return role, None
    quantity, unit = split_unit(name)
    if unit is not None and _lookup(COLUMN_ALIASES, quantity):
        return _lookup(COLUMN_ALIASES, quantity), unit
    if "_" in name:  # a known quantity with a suffix that is no unit we know
        head, tail = name.rsplit("_", 1)
        if _lookup(COLUMN_ALIASES, head):
            return _lookup(COLUMN_ALIASES, head), tail
    return None, None


def _columns(lines: list[str], at: int, path: Path, dataset) -> tuple[list[_Column], int, str]:
    """Recognised columns with their units, and the index of the first data line."""
    delim = _delimiter(lines[at])
    names = _cells(lines[at], delim)
    if _is_number(names[0]):
        raise InputError("no line of column names before the data", path=path, line=at + 1)
    name_line = at + 1
    units_line = None
    if at + 1 < len(lines) and lines[at + 1].strip():
        ucells = _cells(lines[at + 1], delim)
        if all(not u or _PAREN.match(u) for u in ucells) and any(ucells):
            units_line = [(_PAREN.match(u).group(1).strip() if u else "") for u in ucells]
    ds_units = {_norm(k): v for k, v in (getattr(dataset, "columns", None) or {}).items()}
    found: dict[str, _Column] = {}
    for i, name in enumerate(names):
        role, unit = _role_of(name)
        if role is None:
            continue
        if role in found:
            raise InputError(f"two {role} columns, '{found[role].name}' and '{name}' (which one "
                             "is the measurement? keep one)", path=path, line=name_line)
        if units_line is not None and i < len(units_line) and units_line[i]:
            unit = units_line[i]
        if unit is None:
            unit = ds_units.get(_norm(name), ds_units.get(role))
        dim = COLUMN_DIMENSIONS[role]
        if unit is None and role == "stretch":
            unit = "1"
        if unit is None:
            raise InputError(f"column '{name}' has no unit (give a units line such as (mm), a "
                             f"name such as {role}_mm, or [columns] in dataset.toml)",
                             path=path, line=name_line)
        where = name_line + 1 if units_line is not None else name_line
        try:
            got = dimension_of(unit)
        except InputError:
            raise InputError(f"column '{name}': unknown unit '{unit}'", path=path, line=where) from None
        if got != dim:
            raise InputError(f"column '{name}': unit '{unit}' is a {got}, expected a {dim}",
                             path=path, line=where)
        found[role] = _Column(role, i, name, unit)
    missing = []
    if "stress" not in found and "force" not in found:
        missing.append("load/force (or nominal stress)")
    if not {"extension", "strain", "stretch"} & found.keys():
        missing.append("extension (or strain or stretch)")
    if missing:
        raise InputError(f"missing column: no {' and no '.join(missing)} column (have: "
                         f"{', '.join(names)})", path=path, line=name_line)
    return list(found.values()), at + (2 if units_line is not None else 1), delim


def _data(lines: list[str], first: int, columns: list[_Column], delim: str, path: Path) -> dict:
    need = max(c.index for c in columns) + 1
    rows: list[list[float]] = []
    for n in range(first, len(lines)):
        if not lines[n].strip():
            continue
        cells = _cells(lines[n], delim)
        if len(cells) < need:
            raise InputError(f"row has {len(cells)} cells, expected at least {need}",
                             path=path, line=n + 1)
        row = []
        for c in columns:
            cell = cells[c.index]
            try:
                v = float(cell)
            except ValueError:
                raise InputError(f"column '{c.name}': expected a number, found '{cell}'",
                                 path=path, line=n + 1) from None
            if not math.isfinite(v):
                raise InputError(f"column '{c.name}': value '{cell}' is not a finite number",
                                 path=path, line=n + 1)
            row.append(v)
        rows.append(row)
    if len(rows) < 2:
        raise InputError(f"{len(rows)} data rows, expected at least 2", path=path)
    table = np.asarray(rows)
    return {c.role: to_si(table[:, k], c.unit, COLUMN_DIMENSIONS[c.role])
            for k, c in enumerate(columns)}


def _file_entry(dataset, path: Path) -> dict:
    if dataset is None:
        return {}
    for f in dataset.files:
        if dataset.path(f).resolve() == path.resolve():
            return dict(f.attributes)
    return {}


def _resolve(key: str, specific: list[tuple[str, object, int | None]], default: tuple[str, object],
             path: Path, parse):
    """The value of ``key``: the file-specific sources (header, the file's [[files]] entry,
    the caller's argument) must agree; the folder-wide dataset.toml table is the default when
    none of them gives one. Each source is (where, raw value, header line or None)."""
    values = []
    for where, raw, line in specific + [(default[0], default[1], None)]:
        if raw is None or raw == "" or (values and where == default[0]):
            continue
        try:
            values.append((where, parse(raw), raw))
        except InputError as exc:
            raise InputError(f"{key} in {where}: {exc.message}", path=path, line=line) from None
    for where, v, raw in values[1:]:
        same = v == values[0][1] if isinstance(v, str) else math.isclose(v, values[0][1], rel_tol=1e-6)
        if not same:
            raise InputError(f"{key} conflict: {values[0][0]} says '{values[0][2]}', {where} says "
                             f"'{raw}'", path=path)
    return (values[0][1], values[0][2]) if values else (None, None)


def _mode(raw) -> str:
    m = MODE_ALIASES.get(_norm(str(raw)))
    if m is None:
        raise InputError(f"unknown test mode '{raw}' (expected one of {', '.join(MODES)})")
    return m


def _length(raw) -> float:
    return parse_quantity(raw, "length")


def read_tensile(path: str | Path, dataset=None, mode: str | None = None) -> TensileTest:
    """Read one tensile-frame export (raw or plain form) into a :class:`TensileTest` in SI.

    ``dataset`` is the :class:`~workbench.catalogue.datasets.Dataset` the file belongs to (units,
    geometry, mode the file lacks); ``mode`` the caller's expectation, checked against the file.
    Every fault is a one-line :class:`~workbench.errors.InputError` naming the file and line.
    """
    path = Path(path)
    lines = _text_lines(path)
    meta, after = _split_header(lines)
    columns, first, delim = _columns(lines, after, path, dataset)
    data = _data(lines, first, columns, delim, path)
    entry = _file_entry(dataset, path)
    tables = {"specimen": dict(getattr(dataset, "specimen", None) or {}),
              "test": dict(getattr(dataset, "test", None) or {})}

    def value(key, table, parse, toml_key=None):
        head, line = meta.get(key, (None, None))
        specific = [("file header", head, line), ("dataset.toml [[files]]", entry.get(key), None)]
        return _resolve(key.replace("_", " "), specific,
                        (f"dataset.toml [{table}]", tables[table].get(toml_key or key)), path, parse)

    the_mode, said = value("mode", "test", _mode)
    if mode is not None:
        asked = _resolve("test mode", [("mode=", mode, None)], ("", None), path, _mode)[0]
        if the_mode is not None and asked != the_mode:
            raise InputError(f"test mode conflict: the data are '{said}' ({the_mode}), the caller "
                             f"asked for {asked}", path=path)
        the_mode = asked
    if the_mode is None:
        raise InputError(f"no test mode: give it in the file header, dataset.toml [test] mode, or "
                         f"mode= (one of {', '.join(MODES)})", path=path)
    geometry = {}
    for key in _GEOMETRY:
        size, raw = value(key, "specimen", _length)
        if size is not None and not size > 0:
            raise InputError(f"{key.replace('_', ' ')} must be positive, got '{raw}'", path=path,
                             line=meta.get(key, (None, None))[1])
        geometry[key] = math.nan if size is None else size
    needs = []
    if "force" in data:
        needs += [k for k in ("width", "thickness") if math.isnan(geometry[k])]
    if "strain" not in data and "stretch" not in data and math.isnan(geometry["gauge_length"]):
        needs.append("gauge_length")
    if needs:
        raise InputError(f"no {' or '.join(n.replace('_', ' ') for n in needs)}: give it in the file "
                         f"header or dataset.toml [specimen] (with units, e.g. '33 mm')", path=path)
    rate, _ = value("rate", "test", lambda q: parse_quantity(q, "velocity"))
    specimen, _ = value("specimen", "specimen", str, toml_key="id")
    session, _ = value("session", "test", str)
    date, _ = value("date", "test", str)
    strain = data.get("strain")
    if strain is None and "stretch" in data:
        strain = data["stretch"] - 1.0
    synthetic = bool(getattr(dataset, "synthetic", False)) or \
        _norm(meta.get("synthetic", ("",))[0]) in ("true", "yes", "1")
    test = TensileTest(
        specimen=specimen or path.stem, session=session or "", mode=the_mode,
        time_s=data.get("time"), extension_m=data.get("extension"), force_N=data.get("force"),
        strain=strain, stress_Pa=data.get("stress"), gauge_length_m=geometry["gauge_length"],
        width_m=geometry["width"], thickness_m=geometry["thickness"],
        crosshead_rate_m_per_s=math.nan if rate is None else rate, synthetic=synthetic,
        date=date or getattr(dataset, "date", "") or "",
        provenance=Provenance.of_files([path], parameters={"mode": the_mode}, synthetic=synthetic))
    _check_physical(test, path)
    return test


def _check_physical(test: TensileTest, path: Path) -> None:
    """Stretch positive, and above 1 somewhere (every mode of :data:`MODES` is a tension: data
    that never stretch the specimen are compression, or an extension of the wrong sign); some
    loading: the largest rise of the stretch above its running minimum must exceed 5 % of its
    range (noise on an unloading-only record does not count)."""
    lam = test.stretch
    if np.any(lam <= 0):
        raise InputError(f"stretch {lam.min():.4g} <= 0 at data row {int(np.argmin(lam)) + 1}", path=path)
    if not lam.max() > 1:
        raise InputError(f"stretch never exceeds 1 (largest {lam.max():.6g}): {test.mode} tension "
                         "data must stretch the specimen (compression data, or the sign of the "
                         "extension?)", path=path)
    rise = float(np.max(lam - np.minimum.accumulate(lam)))
    if not rise > 0.05 * float(np.ptp(lam)):
        raise InputError("unloading-only data: the extension only falls (no rise beyond 5 % of "
                         "its range; expected a loading branch)", path=path)
