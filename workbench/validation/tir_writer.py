"""Writing TNO ``.tir`` property files (the layout of :mod:`workbench.validation.tir`).

Written: [MDI_HEADER] (with comment lines naming the data and the workbench version), [UNITS]
(SI, ANGLE = 'radian'), [MODEL] (FITTYP, PROPERTY_FILE_FORMAT, USE_MODE, TYRESIDE, LONGVL),
[DIMENSION] (UNLOADED_RADIUS, WIDTH, ASPECT_RATIO, RIM_RADIUS, RIM_WIDTH), [OPERATING_CONDITIONS],
[VERTICAL], the validity ranges ([LONG_SLIP_RANGE], [SLIP_ANGLE_RANGE],
[INCLINATION_ANGLE_RANGE], [VERTICAL_FORCE_RANGE], [INFLATION_PRESSURE_RANGE]), the coefficient
sections with every coefficient the version reads (defaults explicit, so another tool does not
substitute its own), then any other section the set carries. Numbers are written with ``repr``
(shortest round-trip form): a written file read back evaluates to identical forces. Axes are
ISO-W, as in every TNO file.

A set read from a file keeps its PROPERTY_FILE_FORMAT, USE_MODE and TYRESIDE. Written for a set
that has none: PROPERTY_FILE_FORMAT 'USER' for MF 6.1 / 6.2 (as TNO's MF-Tyre 6 files for ADAMS),
'MF_05' for FITTYP 52; TYRESIDE 'LEFT'. USE_MODE for a set that has none: its last digit is the
switch of the MF-Tyre 5 / PAC2002 files (3: Fx, Fy, Mz uncombined, 4: combined); 3 or 4 for
FITTYP 52, 113 or 114 (the three-digit form of MF-Tyre 6 files) for 61 / 62; combined (4) only
when the set carries combined-slip coefficients, which the workbench's fit does not produce.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Sequence

from .. import __version__
from ..errors import InputError
from ..records import write_atomic
from ..tire.dimensions import TireDimensions
from .magic_formula import SCALING_KEYS, MFParameters, coefficient_keys, family
from .tir import COEFFICIENT_SECTIONS, DIMENSION_KEYS, RANGES, ValidityRanges, version_label


def validity_ranges(curves: Sequence) -> ValidityRanges:
    """Ranges of the data a fit used, from its SAE J670 curves
    (:class:`~workbench.metrics.curves.SlipSweep`), in ISO-W: alpha_iso = -alpha_sae; the
    slip ratio from drive/brake curves (0 when there are none), the slip angle from cornering
    curves (0 when there are none)."""
    if not curves:
        raise InputError("no curves: the validity ranges are unknown")
    corner = [c for c in curves if c.test == "cornering"]
    drive = [c for c in curves if c.test == "drive-brake"]
    sa = [float(x) for c in corner for x in c.slip] or [c.slip_angle_deg for c in drive]
    kappa = [float(x) for c in drive for x in c.slip] or [0.0]

    def span(xs):
        return (float(min(xs)), float(max(xs)))

    lo, hi = span(sa)
    return ValidityRanges(slip_ratio=span(kappa), slip_angle_rad=(math.radians(-hi), math.radians(-lo)),
                          inclination_rad=tuple(math.radians(x) for x in span([c.ia_deg for c in curves])),
                          load_N=span([c.load_N for c in curves]),
                          pressure_Pa=span([c.pressure_Pa for c in curves]))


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


def _default_model(params: MFParameters) -> dict:
    combined = params.combined and not params.friction_ellipse
    fam61 = family(params.fittyp) == 61
    return {"PROPERTY_FILE_FORMAT": "USER" if fam61 else "MF_05",
            "USE_MODE": (110 if fam61 else 0) + (4 if combined else 3), "TYRESIDE": "LEFT"}


def tir_text(params: MFParameters, comments: tuple[str, ...] = (),
             dimensions: TireDimensions | None = None, ranges: ValidityRanges | None = None) -> str:
    """The ``.tir`` text of ``params``; ``dimensions`` and ``ranges`` replace what it carries."""
    unconverted = params.provenance.parameters.get("unconverted")
    if unconverted:
        comments = comments + ("not carried over from a non-SI file (dimension unknown): "
                               + ", ".join(unconverted),)
    sec = {k: dict(v) for k, v in params.sections.items()}
    model = sec.pop("MODEL", {})
    fittyp = {"FITTYP": params.fittyp} if params.provenance.parameters.get("fittyp_in_file", True) else {}
    defaults = _default_model(params)
    model = {**fittyp, **{k: model.get(k, v) for k, v in defaults.items()},
             "LONGVL": params.longvl_m_per_s,
             **{k: v for k, v in model.items() if k not in ("FITTYP", "LONGVL", *defaults)}}
    head = ["[MDI_HEADER]", "FILE_TYPE                = 'tir'", "FILE_VERSION             = 3.0",
            "FILE_FORMAT              = 'ASCII'",
            f"! : TIRE_VERSION : {version_label(params, model['PROPERTY_FILE_FORMAT'])}"]
    synthetic = params.provenance.synthetic
    head += [f"! : COMMENT : {c}" for c in comments + (
        ("fitted to SYNTHETIC data: not a real tire",) if synthetic else ())]
    head.append(f"! : COMMENT : written by workbench {__version__}")
    lines = head + _section("UNITS", {"LENGTH": "meter", "FORCE": "newton", "ANGLE": "radian",
                                      "MASS": "kg", "TIME": "second", "PRESSURE": "pascal"})
    lines += _section("MODEL", model)
    dim = {k: v for k, v in sec.pop("DIMENSION", {}).items() if k != "UNLOADED_RADIUS"}
    if dimensions is not None:
        dim.update({key: getattr(dimensions, field) for key, field in DIMENSION_KEYS})
    lines += _section("DIMENSION", {"UNLOADED_RADIUS": params.unloaded_radius_m, **dim})
    ops = {k: v for k, v in sec.pop("OPERATING_CONDITIONS", {}).items() if k != "NOMPRES"}
    if params.nompres_Pa > 0 and "IP_NOM" not in sec.get("TIRE_CONDITIONS", {}):
        ops = {"INFLPRES": ops.pop("INFLPRES", params.nompres_Pa), "NOMPRES": params.nompres_Pa, **ops}
    if ops:
        lines += _section("OPERATING_CONDITIONS", ops)
    lines += _section("VERTICAL", {"FNOMIN": params.fnomin_N,
                                   **{k: v for k, v in sec.pop("VERTICAL", {}).items() if k != "FNOMIN"}})
    for section, lo, hi, field in RANGES:
        entries = sec.pop(section, {})
        given = getattr(ranges, field) if ranges is not None else None
        if given is not None:
            entries = {**entries, lo: float(given[0]), hi: float(given[1])}
        if entries:
            lines += _section(section, entries)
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


def write_tir(params: MFParameters, path: str | Path, comments: tuple[str, ...] = (),
              dimensions: TireDimensions | None = None, ranges: ValidityRanges | None = None) -> Path:
    """Write ``params`` as a ``.tir`` file (atomically); see :func:`tir_text`."""
    return write_atomic(path, tir_text(params, comments, dimensions, ranges))
