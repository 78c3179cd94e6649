"""Flat-track (TTC / Calspan TIRF) run files -> :class:`TTCRun` records in SI, SAE J670 tire axes.

Two forms, both unit systems:

* ASCII ``.dat``: tab-delimited; line 1 a title, line 2 the channel names, line 3 their units,
  data from line 4.
* MATLAB ``.mat``: one vector per channel, named by the channel, with the names and units
  alongside: a ``channel`` struct with fields ``name`` and ``units`` (the TTC's layout), or
  top-level ``names`` and ``units`` cell/char arrays.

Channels (TTC names): ET V N SA IA RL RE P FX FY FZ MX MZ NFX NFY RST TSTI TSTC TSTO AMBTMP SR,
optional SL and RUN. USCS files use s, mph, rpm, deg, in, psi, lb, ft-lb, degF; SI files s, kph,
rpm, deg, cm, kPa, N, N-m, degC. Every unit is converted through :mod:`workbench.units`.

Axes. The Calspan files are in the SAE J670 tire axis system (x forward, y right, z down): a
loaded tire has FZ < 0 (the road pushes up) and FY has the sign opposite to SA. A file in ISO-W
(y left, z up: FY, FZ, MZ and SA change sign; FX, MX, IA and the slip ratios do not) is declared
with ``file_axes="iso-w"`` (or ``axes = "iso-w"`` in the dataset's ``[test]`` table). The record
is SAE J670 by default (the study's, section 2.1), ISO-W with ``axes="iso-w"``. The reader checks
the signs (in SAE J670) and refuses a file whose FZ is positive under load or whose FY follows
SA, instead of guessing.

Calspan spells temperatures "deg C" / "deg F"; :mod:`workbench.units` knows those spellings.

Slip ratios, both named: ``sr_loaded`` = omega R_L / v - 1 (SR, the one the machine controls,
study eq. 6.4) and ``sx_sae`` = omega R_e / v - 1 (SL, study eq. 6.3).
"""

from __future__ import annotations

import dataclasses
import io
from pathlib import Path

import numpy as np
import pandas as pd
import scipy.io

from ..errors import InputError
from ..records import Provenance, Record, sha256_file
from ..textfile import read_bytes, read_text
from ..units import canonical_unit, dimension_of, to_si

#: TTC channel -> (record field, physical dimension). Angles stay in degrees (the name says so).
CHANNELS: dict[str, tuple[str, str]] = {
    "ET": ("elapsed_time_s", "time"),
    "V": ("road_speed_m_per_s", "velocity"),
    "N": ("wheel_speed_rad_per_s", "angular_velocity"),
    "SA": ("slip_angle_deg", "angle"),
    "IA": ("inclination_angle_deg", "angle"),
    "RL": ("loaded_radius_m", "length"),
    "RE": ("effective_radius_m", "length"),
    "P": ("pressure_Pa", "pressure"),
    "FX": ("fx_N", "force"),
    "FY": ("fy_N", "force"),
    "FZ": ("fz_N", "force"),
    "MX": ("mx_Nm", "moment"),
    "MZ": ("mz_Nm", "moment"),
    "NFX": ("nfx", "dimensionless"),
    "NFY": ("nfy", "dimensionless"),
    "RST": ("road_temperature_K", "temperature"),
    "TSTI": ("tread_temperature_inner_K", "temperature"),
    "TSTC": ("tread_temperature_centre_K", "temperature"),
    "TSTO": ("tread_temperature_outer_K", "temperature"),
    "AMBTMP": ("ambient_temperature_K", "temperature"),
    "SR": ("sr_loaded", "dimensionless"),
    "SL": ("sx_sae", "dimensionless"),
    "RUN": ("run_number", "dimensionless"),
}
REQUIRED = ("ET", "V", "N", "SA", "IA", "RL", "RE", "P", "FX", "FY", "FZ", "MX", "MZ", "NFX", "NFY",
            "RST", "TSTI", "TSTC", "TSTO", "AMBTMP", "SR")
OPTIONAL = ("SL", "RUN")
AXES = ("sae", "iso-w")
#: channels whose sign flips from SAE J670 to ISO-W (y and z axes reversed)
_ISO_FLIP = ("SA", "FY", "FZ", "MZ")
#: file units (canonical) of each unit system, for the record's ``unit_system`` label
_USCS = {"mph", "in", "psi", "lb", "lbf", "ft-lb", "degF"}
_SI = {"kph", "km/h", "cm", "kPa", "N", "N-m", "degC"}


@dataclasses.dataclass(frozen=True)
class TTCRun(Record):
    """One flat-track run: every channel as an SI numpy array, named by quantity and unit.

    ``channels`` maps a field name of :data:`CHANNELS` (``fy_N``, ``slip_angle_deg``, ...) to its
    samples; ``file_units`` the units the file declared per TTC channel; ``axes`` the tire axis
    system of the forces and angles ("sae" = SAE J670 or "iso-w").
    """

    path: str
    title: str
    channels: dict[str, np.ndarray]
    file_units: dict[str, str]
    unit_system: str              # "USCS", "SI" or "mixed"
    axes: str = "sae"
    provenance: Provenance = dataclasses.field(default_factory=Provenance)

    def __getitem__(self, name: str) -> np.ndarray:
        return self.channels[name]

    @property
    def n_samples(self) -> int:
        return len(self.channels["elapsed_time_s"])

    @property
    def load_N(self) -> np.ndarray:
        """Normal load as a positive magnitude (compression), whichever the axes."""
        return -self.channels["fz_N"] if self.axes == "sae" else self.channels["fz_N"].copy()


def read_ttc(path: str | Path, dataset=None, axes: str = "sae", file_axes: str | None = None) -> TTCRun:
    """Read a TTC run file (``.dat`` or ``.mat``) into a :class:`TTCRun` (SI, ``axes``).

    ``file_axes``: the file's tire axes (default: the dataset's ``[test] axes``, else "sae", the
    Calspan convention). ``dataset`` (a :class:`~workbench.catalogue.datasets.Dataset`) may also mark the
    run synthetic. An unknown suffix, a truncated line, a missing channel or an unknown unit is an
    :class:`InputError` naming the file and the line or channel.
    """
    path = Path(path)
    if file_axes is None:
        file_axes = str(getattr(dataset, "test", {}).get("axes", "sae")) if dataset is not None else "sae"
    for name, value in (("axes", axes), ("file axes", file_axes)):
        if value not in AXES:
            raise InputError(f"{name} must be one of {AXES}, got '{value}'", path=path)
    suffix = path.suffix.lower()
    if suffix == ".dat":
        title, raw, units = _parse_dat(path)
    elif suffix == ".mat":
        title, raw, units = _parse_mat(path)
    else:
        read_bytes(path, "TTC run file (.dat or .mat)")   # missing or a folder says so first
        raise InputError(f"unknown TTC file type '{path.suffix}' (expected .dat or .mat)", path=path)
    channels, file_units = _to_si(path, raw, units)
    if file_axes == "iso-w":
        _flip_iso(channels)
    _check_signs(path, channels)
    if axes == "iso-w":
        _flip_iso(channels)
    synthetic = bool(getattr(dataset, "synthetic", False)) or "synthetic" in title.lower()
    prov = Provenance(inputs={str(path): sha256_file(path)},
                      parameters={"axes": axes, "file_axes": file_axes},
                      synthetic=synthetic)
    return TTCRun(path=str(path), title=title, channels=channels, file_units=file_units,
                  unit_system=_unit_system(file_units), axes=axes, provenance=prov)


def _flip_iso(channels: dict[str, np.ndarray]) -> None:
    """SAE J670 <-> ISO-W in place: y and z reversed, so SA, FY, FZ and MZ change sign."""
    for ttc in _ISO_FLIP:
        channels[CHANNELS[ttc][0]] = -channels[CHANNELS[ttc][0]]


def _parse_dat(path: Path) -> tuple[str, dict[str, np.ndarray], dict[str, str]]:
    """Header lines by hand; the data block by pandas (fast), or, when pandas finds anything
    wrong, line by line for an error that names the line and channel."""
    text = read_text(path, "TTC .dat text file")
    lines = text.splitlines()
    if len(lines) < 3:
        raise InputError(f"only {len(lines)} lines; expected a title, channel names, units and "
                         "data", path=path)
    title = lines[0].strip()
    names = [n.strip() for n in lines[1].split("\t")]
    units = [u.strip() for u in lines[2].split("\t")]
    _check_names(path, names, line=2)
    if len(units) != len(names):
        raise InputError(f"{len(units)} units for {len(names)} channels", path=path, line=3)
    data = _fast_block(text, len(names))
    if data is None:
        data = _checked_block(path, lines, names)
    if len(data) == 0:
        raise InputError("no data lines after the units line", path=path)
    return title, {n: data[:, k] for k, n in enumerate(names)}, dict(zip(names, units))


def _check_names(path: Path, names: list[str], line: int | None = None) -> None:
    """Every channel named once: two FY channels would leave the choice between them to us."""
    seen = set()
    for n in names:
        if n in seen:
            raise InputError("channel appears twice (which one is the measurement?)", path=path,
                             line=line, channel=n)
        seen.add(n)


def _fast_block(text: str, n_fields: int) -> np.ndarray | None:
    try:
        frame = pd.read_csv(io.StringIO(text), sep="\t", skiprows=3, header=None, dtype=float,
                            skip_blank_lines=True, engine="c")
    except (ValueError, pd.errors.ParserError, pd.errors.EmptyDataError):
        return None
    data = frame.to_numpy()
    if data.shape[1] != n_fields or not np.all(np.isfinite(data)):
        return None
    return data


def _checked_block(path: Path, lines: list[str], names: list[str]) -> np.ndarray:
    rows = []
    for i, line in enumerate(lines[3:], start=4):
        if not line.strip():
            continue
        fields = line.split("\t")
        if len(fields) != len(names):
            raise InputError(f"{len(fields)} fields, expected {len(names)} (truncated file?)",
                             path=path, line=i)
        try:
            rows.append([float(f) for f in fields])
        except ValueError:
            bad = next(n for n, f in zip(names, fields) if not _is_number(f))
            raise InputError("value is not a number", path=path, line=i, channel=bad) from None
    return np.asarray(rows, dtype=float).reshape(-1, len(names))


def _is_number(text: str) -> bool:
    try:
        float(text)
        return True
    except ValueError:
        return False


def _parse_mat(path: Path) -> tuple[str, dict[str, np.ndarray], dict[str, str]]:
    raw_bytes = read_bytes(path, "MATLAB .mat file")
    try:
        mat = scipy.io.loadmat(io.BytesIO(raw_bytes), squeeze_me=True, struct_as_record=False)
    except Exception as exc:  # scipy raises several types for a damaged file
        raise InputError(f"not a readable MATLAB file ({type(exc).__name__}: {exc})".splitlines()[0],
                         path=path) from None
    names, units = _mat_names_units(path, mat)
    _check_names(path, names)
    raw = {}
    for name in names:
        if name not in mat:
            raise InputError("channel listed in the names has no vector", path=path, channel=name)
        values = np.asarray(mat[name])
        if values.dtype.kind not in "biuf":
            raise InputError(f"holds {_kind(values)}, expected a numeric vector", path=path,
                             channel=name)
        raw[name] = np.atleast_1d(values.astype(float)).ravel()
    lengths = {n: len(v) for n, v in raw.items()}
    if len(set(lengths.values())) > 1:
        shortest = min(lengths, key=lengths.get)
        raise InputError(f"{lengths[shortest]} samples, others have {max(lengths.values())} "
                         "(truncated file?)", path=path, channel=shortest)
    title = _mat_text(mat.get("testid", mat.get("title", "")))
    return title, raw, dict(zip(names, units))


def _kind(values: np.ndarray) -> str:
    return {"U": "text", "S": "text", "O": "cells or structs", "c": "complex numbers",
            "V": "a record"}.get(values.dtype.kind, f"values of type {values.dtype}")


def _mat_names_units(path: Path, mat: dict) -> tuple[list[str], list[str]]:
    """Channel names and units from a ``channel`` struct or ``names``/``units`` arrays."""
    ch = mat.get("channel")
    if ch is not None and hasattr(ch, "name") and hasattr(ch, "units"):      # struct of arrays
        names, units = ch.name, ch.units
    elif isinstance(ch, np.ndarray) and ch.size and all(hasattr(c, "name") and hasattr(c, "units")
                                                      for c in ch.ravel()):  # struct array
        names, units = [c.name for c in ch.ravel()], [c.units for c in ch.ravel()]
    elif "names" in mat and "units" in mat:
        names, units = mat["names"], mat["units"]
    else:
        raise InputError("no channel names and units (expected a 'channel' struct with 'name' and "
                         "'units', or 'names' and 'units' arrays)", path=path)
    names, units = _mat_strings(names), _mat_strings(units)
    if len(names) != len(units):
        raise InputError(f"{len(units)} units for {len(names)} channel names", path=path)
    return names, units


def _mat_strings(value) -> list[str]:
    arr = np.atleast_1d(np.asarray(value, dtype=object))
    return [_mat_text(v) for v in arr.ravel()]


def _mat_text(value) -> str:
    if isinstance(value, np.ndarray):
        return "".join(str(v) for v in value.ravel()).strip()
    return str(value).strip()


def _to_si(path: Path, raw: dict[str, np.ndarray], units: dict[str, str]):
    for ttc in REQUIRED:
        if ttc not in raw:
            raise InputError("required channel missing", path=path, channel=ttc)
    channels, file_units = {}, {}
    for ttc in REQUIRED + OPTIONAL:
        if ttc not in raw:
            continue
        field, dim = CHANNELS[ttc]
        unit = units[ttc]
        try:
            found = dimension_of(unit)
        except InputError:
            raise InputError(f"unknown unit '{unit}'", path=path, channel=ttc) from None
        if found != dim:
            raise InputError(f"unit '{unit}' is a {found}, expected a {dim}", path=path, channel=ttc)
        values = raw[ttc]
        if not np.all(np.isfinite(values)):
            first = int(np.flatnonzero(~np.isfinite(values))[0])
            raise InputError(f"non-numeric value at sample {first + 1}", path=path, channel=ttc)
        channels[field] = np.asarray(to_si(values, unit, dim), dtype=float)
        file_units[ttc] = canonical_unit(unit)
    for angle in ("slip_angle_deg", "inclination_angle_deg"):  # stored in degrees by name
        channels[angle] = np.degrees(channels[angle])
    return channels, file_units


def _check_signs(path: Path, ch: dict[str, np.ndarray]) -> None:
    """Calspan/SAE J670 signs: FZ < 0 under load, FY opposite to SA over a sweep; and a run
    that is physically possible: positive pressure and radii (over most of the run: the median,
    so a transient at the start does not count)."""
    for ttc in ("P", "RL", "RE"):
        typical = float(np.median(ch[CHANNELS[ttc][0]]))
        if not typical > 0:
            raise InputError(f"median {typical:.4g} (SI) is not positive: a {CHANNELS[ttc][1]} "
                             "of a tire on the road must be", path=path, channel=ttc)
    fz = ch["fz_N"]
    if np.median(fz) > 0:
        raise InputError("FZ is positive under load; expected the Calspan/SAE J670 sign (FZ < 0)",
                         path=path, channel="FZ")
    sa = ch["slip_angle_deg"]
    if np.ptp(sa) > 2.0:
        loaded = -fz > 0.2 * np.median(-fz)
        r = np.corrcoef(sa[loaded], ch["fy_N"][loaded])[0, 1]
        if r > 0.5:
            raise InputError(f"FY follows SA (correlation {r:.2f}); expected the Calspan/SAE J670 "
                             "sign (FY opposite to SA)", path=path, channel="FY")


def _unit_system(file_units: dict[str, str]) -> str:
    found = set(file_units.values())
    uscs, si = bool(found & _USCS), bool(found & _SI)
    return "USCS" if uscs and not si else "SI" if si and not uscs else "mixed"
