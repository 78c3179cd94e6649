"""TNO ``.tir`` property files (TeimOrbit layout): the layout and the reader.

Read: MF 6.1 / 6.2 (``FITTYP`` 61, 62), MF-Tyre 5.x (``FITTYP`` 5, 6, 21, 52) and PAC2002
(``PROPERTY_FILE_FORMAT = 'PAC2002'``, with or without ``FITTYP``; ``'MF_05'`` without FITTYP is
read the same way). ``KEY = value`` lines with comments after ``$`` or ``!``, quoted strings,
comment lines, and tables (``[SHAPE]``, ``[DEFLECTION_LOAD_CURVE]``, ...) with or without a
``{...}`` header line. The file's ``[UNITS]`` (LENGTH, FORCE, ANGLE, MASS, TIME and, when given,
PRESSURE; without it pressure is FORCE / LENGTH^2) convert every dimensional quantity to SI:
the radii and widths, loads, pressures, speeds, stiffnesses, masses, inertias and the validity
ranges (:data:`KEY_DIMENSIONS`). The Magic Formula coefficients (P*, Q*, R*, S*, L*) are
dimensionless by the model's construction (loads normalised by Fz0, lengths by R0, angles in
radians as alpha* = tan(alpha) enters the equations), so no unit applies to them. A number of
unknown dimension in a non-SI file (or a table other than [SHAPE]) is left out of the record
and listed in it (``provenance.parameters["unconverted"]``): an SI record never holds a number in
another unit; a file written from it says what was not carried over.

Missing coefficients take 0 and missing scaling factors 1: a term whose coefficient is absent is
no term, an absent scaling factor no scaling; :meth:`MFParameters.defaulted` lists those the
evaluation reads, so a file that lacks one says so.
Every fault is one line naming the file and the line (a missing entry: the line of its section
header, or the last line when the section is missing).

Written by :mod:`workbench.validation.tir_writer`, in the layout defined here (the coefficient
sections, the validity ranges, the [DIMENSION] keys).
"""

from __future__ import annotations

import dataclasses
import math
import re
from pathlib import Path

from ..errors import InputError
from ..records import Provenance, Record, sha256_file
from ..textfile import read_bytes
from ..units import to_si
from .magic_formula import (COMBINED_KEYS_61, FX_COMBINED_KEYS, FX_KEYS, FX_KEYS_61, FY_COMBINED_KEYS,
                            FY_KEYS, FY_KEYS_52, FY_KEYS_61, MZ_COMBINED_KEYS, MZ_KEYS, MZ_KEYS_61,
                            SCALING_KEYS, VERSIONS, MFParameters, family)

#: [UNITS] spellings (lower case) -> factor to SI, per base quantity
FILE_UNITS: dict[str, dict[str, float]] = {
    "LENGTH": {**dict.fromkeys(("meter", "metre", "meters", "m"), 1.0),
               **dict.fromkeys(("mm", "millimeter", "millimetre"), 1e-3),
               **dict.fromkeys(("cm", "centimeter", "centimetre"), 1e-2),
               **dict.fromkeys(("inch", "in", "inches"), to_si(1.0, "in")),
               **dict.fromkeys(("foot", "feet", "ft"), to_si(1.0, "ft"))},
    "FORCE": {**dict.fromkeys(("newton", "n"), 1.0),
              **dict.fromkeys(("kn", "knewton", "kilonewton"), 1e3),
              **dict.fromkeys(("lbf", "pound_force"), to_si(1.0, "lbf")),
              **dict.fromkeys(("kgf", "kg_force"), to_si(1.0, "kgf"))},
    "ANGLE": {**dict.fromkeys(("radian", "radians", "rad"), 1.0),
              **dict.fromkeys(("degree", "degrees", "deg"), to_si(1.0, "deg"))},
    # pound mass: the mass a pound-force accelerates at standard gravity (lbf / kgf kg); slug:
    # the mass a pound-force accelerates at 1 ft/s^2 (lbf s^2 / ft)
    "MASS": {**dict.fromkeys(("kg", "kilogram"), 1.0), **dict.fromkeys(("gram", "g"), 1e-3),
             **dict.fromkeys(("lb", "lbm", "pound_mass"), to_si(1.0, "lbf") / to_si(1.0, "kgf")),
             "slug": to_si(1.0, "lbf") / to_si(1.0, "ft")},
    "TIME": {**dict.fromkeys(("second", "seconds", "sec", "s"), 1.0),
             **dict.fromkeys(("millisecond", "milli", "ms"), 1e-3),
             **dict.fromkeys(("minute", "min"), 60.0), **dict.fromkeys(("hour", "h"), 3600.0)},
    "PRESSURE": {**dict.fromkeys(("pascal", "pa"), 1.0),
                 **dict.fromkeys(("kpa", "kpascal", "kilopascal"), 1e3),
                 **dict.fromkeys(("mpa", "mpascal", "megapascal"), 1e6), "bar": 1e5,
                 "psi": to_si(1.0, "psi"), "ksi": to_si(1.0, "ksi")},
}
_BASE = ("LENGTH", "FORCE", "ANGLE", "MASS", "TIME")
#: key -> exponents of the base quantities (PRESSURE counts as its own base)
KEY_DIMENSIONS: dict[str, dict[str, int]] = {
    **dict.fromkeys(("UNLOADED_RADIUS", "WIDTH", "RIM_RADIUS", "RIM_WIDTH", "BOTTOMING_RADIUS",
                     "BOTTOM_OFFST", "MC_CONTOUR_A", "MC_CONTOUR_B", "ROAD_INCREMENT"), {"LENGTH": 1}),
    **dict.fromkeys(("FNOMIN", "FZMIN", "FZMAX"), {"FORCE": 1}),
    **dict.fromkeys(("ALPMIN", "ALPMAX", "CAMMIN", "CAMMAX"), {"ANGLE": 1}),
    **dict.fromkeys(("NOMPRES", "INFLPRES", "PRESMIN", "PRESMAX", "IP", "IP_NOM"), {"PRESSURE": 1}),
    **dict.fromkeys(("LONGVL", "VXLOW"), {"LENGTH": 1, "TIME": -1}),
    **dict.fromkeys(("VERTICAL_STIFFNESS", "LONGITUDINAL_STIFFNESS", "LATERAL_STIFFNESS",
                     "BOTTOM_STIFF"), {"FORCE": 1, "LENGTH": -1}),
    "YAW_STIFFNESS": {"FORCE": 1, "LENGTH": 1, "ANGLE": -1},
    "VERTICAL_DAMPING": {"FORCE": 1, "TIME": 1, "LENGTH": -1},
    **dict.fromkeys(("MASS", "BELT_MASS", "MBELT"), {"MASS": 1}),
    **dict.fromkeys(("IXX", "IYY", "BELT_IXX", "BELT_IYY"), {"MASS": 1, "LENGTH": 2}),
    "GRAVITY": {"LENGTH": 1, "TIME": -2},
    **dict.fromkeys(("FREQ_LONG", "FREQ_LAT", "FREQ_YAW", "FREQ_WINDUP"), {"TIME": -1}),
}
#: numbers outside the coefficient sections that carry no unit
DIMENSIONLESS_KEYS = frozenset((
    "FITTYP", "USE_MODE", "FILE_VERSION", "MFSAFE1", "MFSAFE2", "MFSAFE3", "ASPECT_RATIO",
    "KPUMIN", "KPUMAX", "DREFF", "BREFF", "FREFF", "ROAD_DIRECTION", "N_TIRE_STATES",
    "USER_SUB_ID", "DAMP_LAT", "DAMP_LONG", "DAMP_YAW", "DAMP_WINDUP", "DAMP_RESIDUAL",
    "DAMP_VLOW", "ELLIPS_ORDER", "ELLIPS_NWIDTH", "ELLIPS_NLENGTH"))
COEFFICIENT_SECTIONS = {
    "SCALING_COEFFICIENTS": SCALING_KEYS,
    "LONGITUDINAL_COEFFICIENTS": FX_KEYS + FX_KEYS_61 + FX_COMBINED_KEYS + COMBINED_KEYS_61[:1],
    "LATERAL_COEFFICIENTS": FY_KEYS + FY_KEYS_61 + FY_KEYS_52 + FY_COMBINED_KEYS + COMBINED_KEYS_61[1:],
    "ALIGNING_COEFFICIENTS": MZ_KEYS + MZ_KEYS_61 + MZ_COMBINED_KEYS,
}
"""Each coefficient the MF functions read is written, a default (0, or 1 for a scaling factor)
explicitly; combined-slip coefficients only when the set carries them."""
#: validity-range sections: (section, minimum key, maximum key, ValidityRanges field)
RANGES = (("LONG_SLIP_RANGE", "KPUMIN", "KPUMAX", "slip_ratio"),
          ("SLIP_ANGLE_RANGE", "ALPMIN", "ALPMAX", "slip_angle_rad"),
          ("INCLINATION_ANGLE_RANGE", "CAMMIN", "CAMMAX", "inclination_rad"),
          ("VERTICAL_FORCE_RANGE", "FZMIN", "FZMAX", "load_N"),
          ("INFLATION_PRESSURE_RANGE", "PRESMIN", "PRESMAX", "pressure_Pa"))
DIMENSION_KEYS = (("WIDTH", "width_m"), ("ASPECT_RATIO", "aspect_ratio"),
                  ("RIM_RADIUS", "rim_radius_m"), ("RIM_WIDTH", "rim_width_m"))
_REFERENCE_KEYS = {("MODEL", "FITTYP"), ("MODEL", "LONGVL"), ("DIMENSION", "UNLOADED_RADIUS"),
                   ("VERTICAL", "FNOMIN"), ("OPERATING_CONDITIONS", "NOMPRES")}
_ENTRY = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)\s*=\s*(.*)$")
_QUOTED = re.compile(r"^'([^']*)'\s*(?:[$!].*)?$")


@dataclasses.dataclass(frozen=True)
class ValidityRanges(Record):
    """The ranges a parameter set is valid over (ISO-W; None: not stated)."""

    slip_ratio: tuple[float, float] | None = None
    slip_angle_rad: tuple[float, float] | None = None
    inclination_rad: tuple[float, float] | None = None
    load_N: tuple[float, float] | None = None
    pressure_Pa: tuple[float, float] | None = None




def ranges_of(params: MFParameters) -> ValidityRanges:
    """The validity ranges a parameter set states in its range sections."""
    got = {}
    for section, lo, hi, field in RANGES:
        s = params.sections.get(section, {})
        if isinstance(s.get(lo), (int, float)) and isinstance(s.get(hi), (int, float)):
            got[field] = (float(s[lo]), float(s[hi]))
    return ValidityRanges(**got)


def version_label(params: MFParameters, fmt: str | None = None) -> str:
    """'MF 6.1 (FITTYP 61)', 'PAC2002 (no FITTYP: MF 5.2 equations)', ... (``fmt``: the
    PROPERTY_FILE_FORMAT, default the set's)."""
    fmt = fmt or params.model.get("PROPERTY_FILE_FORMAT")
    if not params.provenance.parameters.get("fittyp_in_file", True):
        return f"{fmt} (no FITTYP: MF 5.2 / PAC2002 equations)"
    label = f"MF {VERSIONS[params.fittyp]} (FITTYP {params.fittyp})"
    return f"{label}, PROPERTY_FILE_FORMAT '{fmt}'" if fmt else label


@dataclasses.dataclass
class _Parsed:
    sections: dict[str, dict]
    lines: dict[tuple[str, str], int]       # (section, key) -> line number
    headers: dict[str, int]                 # section -> line of its [header]
    n_lines: int


def _parse(path: Path) -> _Parsed:
    raw = read_bytes(path, ".tir file")
    if b"\x00" in raw:
        raise InputError("binary content, expected a .tir property file (text)", path=path)
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError:     # older TNO files carry Latin-1 in comments (e.g. a degree sign)
        text = raw.decode("latin-1")
    out = _Parsed({}, {}, {}, 0)
    current = None
    rows = text.splitlines()
    out.n_lines = len(rows)
    for i, row in enumerate(rows, start=1):
        line = row.strip()
        if not line or line[0] in "!$":
            continue
        if line.startswith("["):
            name = line.split("$", 1)[0].split("!", 1)[0].strip()
            if not name.endswith("]"):
                raise InputError(f"bad section header '{line}': expected [NAME]", path=path, line=i)
            current = name[1:-1].strip().upper()
            if current in out.sections:
                raise InputError(f"section [{current}] repeated (first at line {out.headers[current]})",
                                 path=path, line=i)
            out.sections[current] = {}
            out.headers[current] = i
            continue
        if current is None:
            raise InputError("entry before the first [SECTION]", path=path, line=i)
        m = _ENTRY.match(line)
        if m is None:
            body = line.split("$", 1)[0].split("!", 1)[0].strip()
            if body.startswith("{") or _numbers(body):
                out.sections[current].setdefault("_table", []).append(row.rstrip())
                continue
            raise InputError(f"expected KEY = value or a table row, found '{line}'", path=path, line=i)
        key = m.group(1).upper()
        out.sections[current][key] = _value(m.group(2).strip(), path, i, key)
        out.lines[(current, key)] = i
    if not out.sections:
        raise InputError("no [SECTION] in the file: not a .tir property file", path=path,
                         line=max(out.n_lines, 1))
    return out


def _numbers(text: str) -> bool:
    try:
        return bool(text.split()) and all(math.isfinite(float(t)) for t in text.split())
    except ValueError:
        return False


def _value(text: str, path, line: int, key: str):
    q = _QUOTED.match(text)
    if q:
        return q.group(1).strip()
    body = re.split(r"[$!]", text, maxsplit=1)[0].strip()
    try:
        number = float(body)
    except ValueError:
        raise InputError(f"{key}: expected a number or a quoted string, found '{body}'",
                         path=path, line=line) from None
    if not math.isfinite(number):
        raise InputError(f"{key}: expected a finite number, found '{body}'", path=path, line=line)
    return int(number) if re.fullmatch(r"[-+]?\d+", body) else number


def parse_tir(path: str | Path) -> dict[str, dict]:
    """Sections of a ``.tir`` file as written in it (file units): {SECTION: {KEY: number or
    string, "_table": [lines]}}."""
    return _parse(Path(path)).sections


def _unit_factors(path: Path, p: _Parsed) -> tuple[dict[str, float], dict[str, str]]:
    if "UNITS" not in p.sections:
        raise InputError("[UNITS] missing: the units of the file are unknown", path=path, line=p.n_lines)
    units = p.sections["UNITS"]
    factors, names = {}, {}
    for base in _BASE + ("PRESSURE",):
        if base not in units:
            if base == "PRESSURE":
                continue
            raise InputError(f"[UNITS] {base} missing", path=path, line=p.headers["UNITS"])
        name = str(units[base]).strip().lower()
        if name not in FILE_UNITS[base]:
            raise InputError(f"[UNITS] {base} = '{units[base]}' is not supported (supported: "
                             f"{', '.join(sorted(FILE_UNITS[base]))})", path=path,
                             line=p.lines[("UNITS", base)])
        factors[base], names[base] = FILE_UNITS[base][name], name
    factors.setdefault("PRESSURE", factors["FORCE"] / factors["LENGTH"] ** 2)
    return factors, names


def _to_si(p: _Parsed, factors: dict[str, float]) -> tuple[dict[str, dict], list[str]]:
    """Every dimensional number of the file in SI; the entries whose dimension is unknown in a
    non-SI file are left out and named."""
    si = all(v == 1.0 for v in factors.values())
    out, unconverted = {}, []
    for name, entries in p.sections.items():
        if name in ("MDI_HEADER", "UNITS"):
            continue
        conv = {}
        for key, value in entries.items():
            if key == "_table":
                if not si and name != "SHAPE":
                    unconverted.append(f"[{name}] table")
                    continue
            elif isinstance(value, (int, float)) and key in KEY_DIMENSIONS:
                factor = math.prod(factors[b] ** e for b, e in KEY_DIMENSIONS[key].items())
                value = value * factor if factor != 1.0 else value
            elif (isinstance(value, (int, float)) and not si and key not in DIMENSIONLESS_KEYS
                  and not name.endswith("_COEFFICIENTS")):
                unconverted.append(f"[{name}] {key}")
                continue
            conv[key] = value
        out[name] = conv
    return out, unconverted


def read_tir(path: str | Path) -> MFParameters:
    """An :class:`MFParameters` (SI) from a ``.tir`` file; see the module docstring."""
    path = Path(path)
    p = _parse(path)
    factors, unit_names = _unit_factors(path, p)
    sec, unconverted = _to_si(p, factors)

    def where(section, key=None):
        if key is not None and (section, key) in p.lines:
            return p.lines[(section, key)]
        return p.headers.get(section, p.n_lines)

    def need(section, key):
        if section not in sec:
            raise InputError(f"section [{section}] missing (needed for {key})", path=path, line=p.n_lines)
        if key not in sec[section]:
            raise InputError(f"[{section}] {key} missing", path=path, line=where(section))
        value = sec[section][key]
        if isinstance(value, str):
            raise InputError(f"[{section}] {key}: expected a number, found '{value}'", path=path,
                             line=where(section, key))
        return float(value)

    model = sec.get("MODEL")
    if model is None:
        raise InputError("section [MODEL] missing (FITTYP or PROPERTY_FILE_FORMAT)", path=path,
                         line=p.n_lines)
    fmt = str(model.get("PROPERTY_FILE_FORMAT", "")).upper()
    fittyp_in_file = "FITTYP" in model
    if fittyp_in_file:
        fittyp = int(need("MODEL", "FITTYP"))
        try:
            family(fittyp)
        except InputError as exc:
            raise InputError(f"[MODEL] {exc.message}", path=path, line=where("MODEL", "FITTYP")) from None
    elif fmt in ("PAC2002", "MF_05"):
        fittyp = 52
    else:
        raise InputError("[MODEL] FITTYP missing and PROPERTY_FILE_FORMAT is not 'PAC2002' or "
                         f"'MF_05' (found '{model.get('PROPERTY_FILE_FORMAT', '')}'): the Magic "
                         "Formula version is unknown", path=path, line=where("MODEL", "PROPERTY_FILE_FORMAT"))
    conditions = sec.get("TIRE_CONDITIONS", {})
    if "NOMPRES" in sec.get("OPERATING_CONDITIONS", {}):
        nompres = need("OPERATING_CONDITIONS", "NOMPRES")
    elif "IP_NOM" in conditions:
        nompres = need("TIRE_CONDITIONS", "IP_NOM")
    elif family(fittyp) == 61:
        nompres = need("OPERATING_CONDITIONS", "NOMPRES")
    else:
        nompres = 0.0
    coefficients, kept = {}, {}
    for name, entries in sec.items():
        if name in COEFFICIENT_SECTIONS or name == "OTHER_COEFFICIENTS":
            for k, v in entries.items():
                if k == "_table" or isinstance(v, str):
                    kept.setdefault(name, {})[k] = v
                else:
                    coefficients[k] = float(v)
        else:
            kept[name] = {k: v for k, v in entries.items() if (name, k) not in _REFERENCE_KEYS}
    for section, key in (("VERTICAL", "FNOMIN"), ("DIMENSION", "UNLOADED_RADIUS")):
        if not need(section, key) > 0:
            raise InputError(f"[{section}] {key} must be positive", path=path, line=where(section, key))
    for key in ("LFZO", "LMUY"):     # the equations divide by them
        if coefficients.get(key, 1.0) == 0.0 or (key == "LFZO" and coefficients.get(key, 1.0) < 0):
            line = next(n for (section, k), n in p.lines.items() if k == key)
            raise InputError(f"{key} = {coefficients[key]!r}: must be "
                             f"{'positive' if key == 'LFZO' else 'non-zero'}", path=path, line=line)
    if nompres < 0:
        raise InputError("nominal pressure (NOMPRES / IP_NOM) must not be negative", path=path,
                         line=where("OPERATING_CONDITIONS", "NOMPRES"))
    longvl = model.get("LONGVL", 0.0)
    params = MFParameters(
        fittyp=fittyp, fnomin_N=need("VERTICAL", "FNOMIN"),
        unloaded_radius_m=need("DIMENSION", "UNLOADED_RADIUS"), nompres_Pa=nompres,
        longvl_m_per_s=float(longvl) if isinstance(longvl, (int, float)) else need("MODEL", "LONGVL"),
        coefficients=coefficients, sections=kept,
        provenance=Provenance(inputs={str(path): sha256_file(path)},
                              parameters={"file_units": unit_names, "fittyp_in_file": fittyp_in_file,
                                          "unconverted": unconverted}))
    return params


def operating_pressure(params: MFParameters) -> float:
    """The pressure a file states for its use: INFLPRES (MF 6.1) or IP (PAC2002), else NOMPRES."""
    for section, key in (("OPERATING_CONDITIONS", "INFLPRES"), ("TIRE_CONDITIONS", "IP")):
        value = params.sections.get(section, {}).get(key)
        if isinstance(value, (int, float)) and value > 0:
            return float(value)
    return params.nompres_Pa
