"""TNO ``.tir`` property files (MF-Tyre / MF-Swift layout): writer and reader.

Layout written: [MDI_HEADER], [UNITS] (SI only), [MODEL] (FITTYP, LONGVL, ...), [DIMENSION]
(UNLOADED_RADIUS, ...), [OPERATING_CONDITIONS] (NOMPRES, for MF 6.1), [VERTICAL] (FNOMIN, ...),
[SCALING_COEFFICIENTS], [LONGITUDINAL_COEFFICIENTS], [LATERAL_COEFFICIENTS],
[ALIGNING_COEFFICIENTS], then any other section the parameter set carries. Numbers are written
with ``repr`` (shortest round-trip form), so a written file read back evaluates to identical
forces. Axes are ISO-W, as in every TNO file.

The reader takes ``KEY = value $comment`` lines, ``!`` and ``$`` comment lines, quoted strings and
``{...}`` table blocks; it reads SI files only (an [UNITS] entry other than meter, newton,
radians, kg, second is an error naming the line) and FITTYP 61 or 52.
"""

from __future__ import annotations

import re
from pathlib import Path

from ..errors import InputError
from ..records import Provenance, sha256_file, write_atomic
from .magic_formula import (FX_KEYS, FX_KEYS_61, FY_KEYS, FY_KEYS_52, FY_KEYS_61, MZ_KEYS, MZ_KEYS_61,
                            SCALING_KEYS, MFParameters, VERSIONS, coefficient_keys)

SI_UNITS = {"LENGTH": ("meter", "metre", "m"), "FORCE": ("newton", "n"),
            "ANGLE": ("radians", "radian", "rad"), "MASS": ("kg", "kilogram"),
            "TIME": ("second", "sec", "s")}
COEFFICIENT_SECTIONS = {
    "SCALING_COEFFICIENTS": SCALING_KEYS,
    "LONGITUDINAL_COEFFICIENTS": FX_KEYS + FX_KEYS_61,
    "LATERAL_COEFFICIENTS": FY_KEYS + FY_KEYS_61 + FY_KEYS_52,
    "ALIGNING_COEFFICIENTS": MZ_KEYS + MZ_KEYS_61,
}
"""Each coefficient the MF functions read is written, a default (0, or 1 for a scaling factor)
explicitly, so another tool does not substitute its own default."""
_LINE = re.compile(r"^\s*([A-Za-z_][A-Za-z0-9_]*)\s*=\s*(.*?)\s*$")


def _fmt(value) -> str:
    if isinstance(value, str):
        return f"'{value}'"
    if isinstance(value, bool):
        return str(int(value))
    if isinstance(value, int):
        return str(value)
    return repr(float(value))


def _section(name: str, entries: dict) -> list[str]:
    lines = [f"${'-' * 60}{name.lower()}", f"[{name}]"]
    for key, value in entries.items():
        if key == "_table":
            lines += value
        else:
            lines.append(f"{key:<25}= {_fmt(value)}")
    return lines


def tir_text(params: MFParameters, comments: tuple[str, ...] = ()) -> str:
    """The ``.tir`` text of ``params``."""
    sec = {k: dict(v) for k, v in params.sections.items()}
    head = ["[MDI_HEADER]", "FILE_TYPE                = 'tir'", "FILE_VERSION             = 3.0",
            "FILE_FORMAT              = 'ASCII'", f"! : TIRE_VERSION : MF{VERSIONS[params.fittyp].replace('.', '')}"]
    synthetic = params.provenance.synthetic
    head += [f"! : COMMENT : {c}" for c in comments + (
        ("fitted to SYNTHETIC data: not a real tire",) if synthetic else ())]
    lines = head + _section("UNITS", {"LENGTH": "meter", "FORCE": "newton", "ANGLE": "radians",
                                      "MASS": "kg", "TIME": "second"})
    lines += _section("MODEL", {"FITTYP": params.fittyp, "LONGVL": params.longvl_m_per_s,
                                **{k: v for k, v in sec.pop("MODEL", {}).items()
                                   if k not in ("FITTYP", "LONGVL")}})
    lines += _section("DIMENSION", {"UNLOADED_RADIUS": params.unloaded_radius_m,
                                    **{k: v for k, v in sec.pop("DIMENSION", {}).items()
                                       if k != "UNLOADED_RADIUS"}})
    ops = {k: v for k, v in sec.pop("OPERATING_CONDITIONS", {}).items() if k != "NOMPRES"}
    if params.nompres_Pa > 0:
        ops = {"INFLPRES": ops.pop("INFLPRES", params.nompres_Pa), "NOMPRES": params.nompres_Pa, **ops}
    if ops:
        lines += _section("OPERATING_CONDITIONS", ops)
    lines += _section("VERTICAL", {"FNOMIN": params.fnomin_N,
                                   **{k: v for k, v in sec.pop("VERTICAL", {}).items() if k != "FNOMIN"}})
    placed = set()
    values = params.values()   # every coefficient the version reads, defaults made explicit
    used = set(coefficient_keys(params.fittyp)) | set(SCALING_KEYS) | set(params.coefficients)
    for name, keys in COEFFICIENT_SECTIONS.items():
        entries = {k: values[k] for k in keys if k in used}
        entries.update(sec.pop(name, {}))
        placed.update(entries)
        lines += _section(name, entries)
    rest = {k: v for k, v in params.coefficients.items() if k not in placed}
    if rest:
        lines += _section("OTHER_COEFFICIENTS", rest)
    for name, entries in sec.items():
        lines += _section(name, entries)
    return "\n".join(lines) + "\n"


def write_tir(params: MFParameters, path: str | Path, comments: tuple[str, ...] = ()) -> Path:
    """Write ``params`` as a ``.tir`` file (atomically)."""
    return write_atomic(path, tir_text(params, comments))


def parse_tir(path: str | Path) -> dict[str, dict]:
    """Sections of a ``.tir`` file: {SECTION: {KEY: number or string, "_table": [lines]}}."""
    path = Path(path)
    if not path.is_file():
        raise InputError("file not found", path=path)
    sections: dict[str, dict] = {}
    current = None
    for i, raw in enumerate(path.read_text(errors="replace").splitlines(), start=1):
        line = raw.strip()
        if not line or line[0] in "!$":
            continue
        if line.startswith("["):
            if not line.endswith("]"):
                raise InputError(f"bad section header '{line}'", path=path, line=i)
            current = line[1:-1].strip().upper()
            sections.setdefault(current, {})
            continue
        if current is None:
            raise InputError("entry before the first [SECTION]", path=path, line=i)
        m = _LINE.match(line.split("$", 1)[0])
        if not m:
            if line.startswith("{") or sections[current].get("_table") is not None:
                sections[current].setdefault("_table", []).append(raw.rstrip())
                continue
            raise InputError(f"expected KEY = value, found '{line}'", path=path, line=i)
        key, text = m.group(1).upper(), m.group(2).strip()
        sections[current][key] = _value(text, path, i, key)
    return sections


def _value(text: str, path, line: int, key: str):
    if len(text) >= 2 and text[0] == text[-1] == "'":
        return text[1:-1].strip()
    try:
        number = float(text)
    except ValueError:
        raise InputError(f"{key}: expected a number or a quoted string, found '{text}'",
                         path=path, line=line) from None
    return int(number) if re.fullmatch(r"[-+]?\d+", text) else number


def read_tir(path: str | Path) -> MFParameters:
    """An :class:`MFParameters` from a ``.tir`` file (SI units, FITTYP 61 or 52)."""
    path = Path(path)
    sec = parse_tir(path)
    if "UNITS" not in sec:
        raise InputError("[UNITS] missing: the units of the coefficients are unknown", path=path)
    for key, allowed in SI_UNITS.items():
        if key not in sec["UNITS"]:
            raise InputError(f"[UNITS] {key} missing", path=path)
        value = str(sec["UNITS"][key]).lower()
        if value not in allowed:
            raise InputError(f"[UNITS] {key} = '{value}': only SI .tir files are read "
                             f"(expected '{allowed[0]}')", path=path)

    def need(section, key):
        try:
            return sec[section][key]
        except KeyError:
            raise InputError(f"[{section}] {key} missing", path=path) from None

    fittyp = int(need("MODEL", "FITTYP"))
    if fittyp not in VERSIONS:
        raise InputError(f"[MODEL] FITTYP = {fittyp}: supported are 61 (MF 6.1) and 52 (MF 5.2)",
                         path=path)
    nompres = float(need("OPERATING_CONDITIONS", "NOMPRES")) if fittyp == 61 else \
        float(sec.get("OPERATING_CONDITIONS", {}).get("NOMPRES", 0.0))
    coefficients, kept = {}, {}
    for name, entries in sec.items():
        if name in COEFFICIENT_SECTIONS or name == "OTHER_COEFFICIENTS":
            for k, v in entries.items():
                if k == "_table" or isinstance(v, str):
                    kept.setdefault(name, {})[k] = v
                else:
                    coefficients[k] = float(v)
        elif name not in ("MDI_HEADER", "UNITS"):
            kept[name] = {k: v for k, v in entries.items()
                          if (name, k) not in (("MODEL", "FITTYP"), ("MODEL", "LONGVL"),
                                               ("DIMENSION", "UNLOADED_RADIUS"),
                                               ("VERTICAL", "FNOMIN"),
                                               ("OPERATING_CONDITIONS", "NOMPRES"))}
    return MFParameters(fittyp=fittyp, fnomin_N=float(need("VERTICAL", "FNOMIN")),
                        unloaded_radius_m=float(need("DIMENSION", "UNLOADED_RADIUS")),
                        nompres_Pa=nompres, longvl_m_per_s=float(sec["MODEL"].get("LONGVL", 0.0)),
                        coefficients=coefficients, sections=kept,
                        provenance=Provenance(inputs={str(path): sha256_file(path)}))
