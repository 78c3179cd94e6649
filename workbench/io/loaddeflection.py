"""Load-frame exports of tire load-deflection tests -> :class:`LoadDeflectionTest` records (SI).

The tire on its wheel is pressed against a flat rigid plate (section 5.2.1, figure 5.3); the
frame records crosshead travel (= tire deflection, the fixture being 10x stiffer) and load. One
file is one run: one session at one inflation pressure, a loading path up to the peak and the
unloading path back (figure 5.4). The test matrix (table 5.1) has displacement-controlled (DC)
sessions at crosshead speeds of 0.2 or 0.6 in/min (quasi-static) and manual sessions, load- or
displacement-controlled, each point held about four minutes (static).

File layout: ``key: value`` header lines (optionally after ``#``), then a CSV header whose
columns carry units in parentheses, then numbers::

    # session: 1_manual
    # pressure: 10 psi
    # control: LC                (DC displacement control, LC load control)
    # speed: static              (crosshead speed, e.g. 0.2 in/min; static or manual: held points)
    Time (s),Deflection (in),Load (lbf)
    0,0.0000,0.00

Column names: deflection (also extension, displacement, crosshead), load (also force), optional
time. Deflection and load are positive in compression. Header keys may instead come from the
file's ``[[files]]`` entry in dataset.toml (session, pressure, control, speed); a key given in
both places must agree.
"""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..records import Provenance, Record, sha256_file
from ..textfile import read_text
from ..units import canonical_unit, from_si, parse_quantity, to_si

CONTROLS = {"DC": "displacement", "LC": "load", "displacement": "displacement", "load": "load"}
STATIC_SPEEDS = ("static", "manual")
_ALIASES = {"deflection": "deflection", "extension": "deflection", "displacement": "deflection",
            "crosshead": "deflection", "load": "load", "force": "load", "time": "time"}
_COLUMN = re.compile(r"^\s*([A-Za-z_ ]+?)\s*[\(\[]\s*([^\)\]]*)\s*[\)\]]\s*$")
_DIMENSION = {"deflection": "length", "load": "force", "time": "time"}


@dataclasses.dataclass(frozen=True)
class LoadDeflectionTest(Record):
    """One load-deflection run: SI arrays in recording order, the peak splits load / unload."""

    session: str
    pressure_Pa: float
    control: str                    # "displacement" | "load"
    condition: str                  # "quasi-static" (set crosshead speed) | "static" (held points)
    speed_m_per_s: float            # crosshead speed; nan for static runs
    deflection_m: np.ndarray
    load_N: np.ndarray
    time_s: np.ndarray | None = None
    peak_index: int = 0
    provenance: Provenance = dataclasses.field(default_factory=Provenance)

    def loading(self) -> tuple[np.ndarray, np.ndarray]:
        """(deflection_m, load_N) of the loading path, up to and including the peak."""
        return self.deflection_m[:self.peak_index + 1], self.load_N[:self.peak_index + 1]

    def unloading(self) -> tuple[np.ndarray, np.ndarray]:
        """(deflection_m, load_N) of the unloading path, from the peak on."""
        return self.deflection_m[self.peak_index:], self.load_N[self.peak_index:]

    @property
    def label(self) -> str:
        return f"session {self.session}, {from_si(self.pressure_Pa, 'psi'):.3g} psi, {self.condition}"


def _metadata(lines: list[str], path: Path) -> tuple[dict[str, tuple[str, int]], int]:
    """Header ``key: value`` pairs (value, line number) and the index of the column header."""
    meta = {}
    for i, raw in enumerate(lines):
        ln = raw.strip().lstrip("#").strip()
        if not ln:
            continue
        if ":" in ln and "," not in ln.split(":", 1)[0]:
            key, value = ln.split(":", 1)                  # "(...)" after a value is a comment
            meta[key.strip().lower()] = (value.split("(")[0].strip(), i + 1)
            continue
        if raw.lstrip().startswith("#"):
            continue
        return meta, i
    raise InputError("no column header (expected e.g. 'Time (s),Deflection (in),Load (lbf)')", path=path)


def _attribute(key: str, meta: dict, attrs: dict, path: Path) -> tuple[str, int | None]:
    in_file = meta.get(key)
    in_toml = attrs.get(key)
    if in_file and in_toml is not None and str(in_toml).strip() != in_file[0]:
        raise InputError(f"'{key}' is '{in_file[0]}' in the file but '{in_toml}' in dataset.toml",
                         path=path, line=in_file[1])
    if in_file:
        return in_file
    if in_toml is not None:
        return str(in_toml).strip(), None
    raise InputError(f"no '{key}' in the file header or its dataset.toml entry", path=path)


def read_load_deflection(path: str | Path, dataset=None) -> LoadDeflectionTest:
    """Parse one load-frame export (see the module docstring); one-line errors for bad files."""
    path = Path(path)
    lines = read_text(path, "load-deflection CSV file").splitlines()
    meta, h = _metadata(lines, path)
    attrs = {}
    if dataset is not None:
        rel = path.resolve().relative_to(Path(dataset.root).resolve()).as_posix() \
            if path.resolve().is_relative_to(Path(dataset.root).resolve()) else path.name
        attrs = next((f.attributes for f in dataset.files if f.path == rel), {})
    session, _ = _attribute("session", meta, attrs, path)
    text, line = _attribute("pressure", meta, attrs, path)
    try:
        pressure = parse_quantity(text, "pressure")
    except InputError as exc:
        raise InputError(f"pressure: {exc.message}", path=path, line=line) from None
    if not pressure > 0:
        raise InputError(f"pressure must be positive (an inflated tire), found '{text}'",
                         path=path, line=line)
    text, line = _attribute("control", meta, attrs, path)
    if text not in CONTROLS:
        raise InputError(f"control must be DC or LC, found '{text}'", path=path, line=line)
    control = CONTROLS[text]
    text, line = _attribute("speed", meta, attrs, path)
    if text.lower() in STATIC_SPEEDS:
        condition, speed = "static", float("nan")
    else:
        try:
            speed = parse_quantity(text, "velocity")
        except InputError as exc:
            raise InputError(f"speed: {exc.message} (or 'static' for held points)", path=path, line=line) from None
        if not speed > 0:
            raise InputError(f"speed must be positive, found '{text}' (or 'static' for held "
                             "points)", path=path, line=line)
        condition = "quasi-static"
    columns = _columns(lines[h], path, h + 1)
    data = {k: [] for k in columns}
    for n, raw in enumerate(lines[h + 1:], start=h + 2):
        if not raw.strip():
            continue
        cells = raw.split(",")
        for name, (i, _unit) in columns.items():
            try:
                v = float(cells[i])
            except (ValueError, IndexError):
                found = cells[i].strip() if i < len(cells) else ""
                raise InputError(f"expected a number, found '{found}'", path=path, line=n, channel=name) from None
            if not np.isfinite(v):
                raise InputError("value is not finite", path=path, line=n, channel=name)
            data[name].append(v)
    if len(data["load"]) < 3:
        raise InputError(f"{len(data['load'])} data rows; a load-deflection run needs at least 3", path=path)
    si = {k: to_si(np.asarray(v), columns[k][1], _DIMENSION[k]) for k, v in data.items()}
    d, f = si["deflection"], si["load"]
    peak = int(np.argmax(d))
    if d[peak] <= 0 or f[peak] <= 0:
        raise InputError("deflection and load must be positive in compression (largest deflection "
                         f"{d[peak]:.4g} m at load {f[peak]:.4g} N)", path=path)
    prov = Provenance(inputs={str(path): sha256_file(path)},
                      synthetic=bool(dataset.synthetic) if dataset is not None else False)
    return LoadDeflectionTest(session=session, pressure_Pa=pressure, control=control,
                              condition=condition, speed_m_per_s=speed, deflection_m=d, load_N=f,
                              time_s=si.get("time"), peak_index=peak, provenance=prov)


def _columns(header: str, path: Path, line: int) -> dict[str, tuple[int, str]]:
    out = {}
    for i, cell in enumerate(header.split(",")):
        m = _COLUMN.match(cell)
        if not m:
            raise InputError(f"column '{cell.strip()}' needs a unit in parentheses, e.g. 'Load (lbf)'",
                             path=path, line=line)
        name = _ALIASES.get(m.group(1).strip().lower())
        if name is None:
            continue
        unit = canonical_unit(m.group(2))
        try:
            to_si(1.0, unit, _DIMENSION[name])
        except InputError as exc:
            raise InputError(f"column '{cell.strip()}': {exc.message}", path=path, line=line) from None
        if name in out:
            raise InputError(f"two {name} columns", path=path, line=line)
        out[name] = (i, unit)
    for need in ("deflection", "load"):
        if need not in out:
            raise InputError(f"no {need} column (have {header.strip()})", path=path, line=line)
    return out


def read_load_deflection_dataset(dataset) -> list[LoadDeflectionTest]:
    """Every run of a load-deflection dataset, in the order of its ``[[files]]``."""
    return [read_load_deflection(dataset.path(f), dataset) for f in dataset.files]
