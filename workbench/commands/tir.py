"""``workbench tir show|eval``: Magic Formula property files (.tir) read and evaluated.

    workbench tir show FILE.tir --json
    workbench tir eval FILE.tir --load 4000N --slip-angle -8:8:4 [--slip-ratio -0.1:0.1:0.05]
                       [--ia 2deg] [--pressure 2.2bar] [--axes iso-w|sae] [--pure] --json

Axes: ``iso-w`` (default; the file's own, TNO/TYDEX W: y left, z up, Fy < 0 for a positive
slip angle) or ``sae`` (SAE J670: y right, z down). Between the two the slip angle, Fy and Mz
change sign; the slip ratio, Fx, the inclination and the load do not. The slip angle and
inclination are read and printed in the chosen axes. Combined-slip formulas are used when the
file describes combined slip (USE_MODE ending in 4), pure slip otherwise or with ``--pure``.
A point outside the file's validity ranges is evaluated and reported as a warning on stderr.
"""

from __future__ import annotations

import math
import sys

import numpy as np

from ..errors import InputError, NotBuiltError
from ..units import from_si, parse_positive, parse_quantity
from ..validation.magic_formula import combined_forces, family, pure_forces, to_axes
from ..validation.tir import DIMENSION_KEYS, operating_pressure, ranges_of, read_tir, version_label
from . import add_json_flag, emit, table

MAX_POINTS = 100_000


def register(sub) -> None:
    p = sub.add_parser("tir", help="Magic Formula .tir property files: show, evaluate")
    s = p.add_subparsers(dest="action", metavar="ACTION", required=True)

    a = s.add_parser("show", help="version, dimensions, nominal load and pressure, validity "
                     "ranges and coefficients of a .tir file (SI)")
    a.add_argument("file", metavar="FILE", help=".tir file (MF 6.1/6.2, MF-Tyre 5.x, PAC2002)")
    add_json_flag(a)
    a.set_defaults(func=_show)

    a = s.add_parser("eval", help="forces and aligning moment at given load, slips, camber")
    a.add_argument("file", metavar="FILE", help=".tir file (MF 6.1/6.2, MF-Tyre 5.x, PAC2002)")
    a.add_argument("--load", required=True, help="normal load (a magnitude), e.g. '4000 N'")
    a.add_argument("--slip-angle", default="0", help="slip angle(s): a value, a list 'a,b,c' or "
                   "START:STOP:STEP (inclusive), deg if no unit, e.g. -8:8:4 (default 0)")
    a.add_argument("--slip-ratio", default="0", help="slip ratio(s) kappa, same forms, e.g. "
                   "-0.1:0.1:0.05 (default 0)")
    a.add_argument("--ia", default="0", help="inclination angle, e.g. '2 deg' (deg if no unit)")
    a.add_argument("--pressure", help="inflation pressure, e.g. '2.2 bar' (default: the file's "
                   "INFLPRES / IP, else NOMPRES)")
    a.add_argument("--axes", choices=("iso-w", "sae"), default="iso-w",
                   help="axes of the slip angle, inclination and results (default iso-w)")
    a.add_argument("--pure", action="store_true", help="pure-slip formulas Fx0(kappa), "
                   "Fy0(alpha), Mz0(alpha) even for a combined-slip file")
    add_json_flag(a)
    a.set_defaults(func=_eval)


def _values(text: str, dimension: str, default_unit: str, what: str) -> np.ndarray:
    """``a``, ``a,b,c`` or ``START:STOP:STEP`` (inclusive) in SI."""
    def one(t):
        try:
            return parse_quantity(t.strip(), dimension, default_unit)
        except InputError as exc:
            raise InputError(f"{what}: {exc.message}") from None

    text = str(text)
    if ":" in text:
        parts = [one(t) for t in text.split(":")]
        if len(parts) != 3 or not parts[2] > 0 or parts[1] < parts[0]:
            raise InputError(f"{what} '{text}': expected START:STOP:STEP with STEP > 0 and "
                             "STOP >= START")
        n = int(math.floor((parts[1] - parts[0]) / parts[2] + 1e-9)) + 1
        if n > MAX_POINTS:
            raise InputError(f"{what} '{text}': {n} points, at most {MAX_POINTS}")
        grid = parts[0] + parts[2] * np.arange(n)
        grid[np.abs(grid) < 1e-9 * parts[2]] = 0.0     # -1:1:0.1 passes through 0, not 1e-17
        return grid
    return np.array([one(t) for t in text.split(",") if t.strip()] or [one(text)])


def _read(path):
    params = read_tir(path)
    unconverted = params.provenance.parameters.get("unconverted")
    if unconverted:
        print(f"workbench: warning: {path}: left out, dimension unknown in a non-SI file: "
              f"{', '.join(unconverted)}", file=sys.stderr)
    return params


def _show(args) -> int:
    params = _read(args.file)
    dims = params.sections.get("DIMENSION", {})
    result = {
        "file": str(args.file), "version": version_label(params), "fittyp": params.fittyp,
        "equations": "MF 6.1" if family(params.fittyp) == 61 else "MF 5.2 / PAC2002",
        "property_file_format": params.model.get("PROPERTY_FILE_FORMAT"),
        "use_mode": params.model.get("USE_MODE"), "combined": params.combined,
        "friction_ellipse": params.friction_ellipse,
        "file_units": params.provenance.parameters.get("file_units", {}),
        "dimensions": {"unloaded_radius_m": params.unloaded_radius_m,
                       **{field: dims.get(key) for key, field in DIMENSION_KEYS}},
        "fnomin_N": params.fnomin_N, "nompres_Pa": params.nompres_Pa,
        "operating_pressure_Pa": operating_pressure(params), "longvl_m_per_s": params.longvl_m_per_s,
        "validity": ranges_of(params).to_dict(), "coefficients": params.coefficients,
        "defaulted": list(params.defaulted()),
        "unconverted": params.provenance.parameters.get("unconverted", [])}

    def text(r):
        d = r["dimensions"]
        v = r["validity"]
        rows = [["version", r["version"]], ["equations", r["equations"]],
                ["combined slip", ("friction ellipse" if r["friction_ellipse"] else "yes")
                 if r["combined"] else "no"],
                ["FNOMIN", f"{r['fnomin_N']:.6g} N"], ["NOMPRES", f"{r['nompres_Pa']:.6g} Pa"],
                ["UNLOADED_RADIUS", f"{d['unloaded_radius_m']:.6g} m"]]
        rows += [[k, "-" if d[f] is None else f"{d[f]:.6g}"] for k, f in DIMENSION_KEYS]
        rows += [[k, "-" if x is None else f"{x[0]:.6g} .. {x[1]:.6g}"] for k, x in v.items()]
        rows += [["coefficients", f"{len(r['coefficients'])} in the file, {len(r['defaulted'])} "
                  f"defaulted" + (f" ({', '.join(r['defaulted'])})" if r["defaulted"] else "")]]
        return table(rows, ["", str(r["file"])])

    return emit(args, result, text)


def _eval(args) -> int:
    params = _read(args.file)
    load = parse_positive(args.load, "force", "--load")
    pressure = (parse_positive(args.pressure, "pressure", "--pressure") if args.pressure
                else operating_pressure(params))
    if pressure <= 0 and params.nompres_Pa <= 0:
        pressure = None            # a file without any pressure: its equations have none
    gamma = parse_quantity(args.ia, "angle", default_unit="deg")
    alpha_axes = _values(args.slip_angle, "angle", "deg", "--slip-angle")
    kappa = _values(args.slip_ratio, "dimensionless", "1", "--slip-ratio")
    A, K = (x.ravel() for x in np.meshgrid(alpha_axes, kappa, indexing="ij"))
    alpha = -A if args.axes == "sae" else A          # the file's equations are ISO-W
    both = (A != 0) & (K != 0)
    combined = params.combined and not args.pure
    if combined and params.friction_ellipse:
        if np.any(both):
            raise NotBuiltError(f"{args.file}: combined slip by the friction ellipse (FE_METHOD = "
                                "'YES') is not built; evaluate with one slip zero, or --pure")
        combined = False
    elif not combined and np.any(both) and not args.pure:
        print(f"workbench: warning: {args.file} describes pure slip only (USE_MODE "
              f"{params.model.get('USE_MODE', 'absent')}): Fx0(kappa), Fy0(alpha), Mz0(alpha) "
              "at points with both slips", file=sys.stderr)
    warn_ranges(args.file, ranges_of(params), load, alpha, K, gamma, pressure)
    evaluate = combined_forces if combined else pure_forces
    with np.errstate(all="ignore"):   # non-finite results are reported below, once
        iso = evaluate(params.values(), params.fittyp, np.full_like(A, load), K, alpha, gamma, pressure)
    out = to_axes(iso, args.axes)
    finite = np.all([np.isfinite(np.broadcast_to(out[c], A.shape)) for c in out], axis=0)
    if not np.all(finite):
        i = int(np.argmin(finite))
        raise InputError(f"the coefficients give non-finite forces at {int((~finite).sum())} of "
                         f"{A.size} points (first: slip angle {np.degrees(A[i]):.6g} deg, slip ratio "
                         f"{K[i]:.6g})", path=args.file)
    # 12 digits: the slips as given, without the noise of the grid arithmetic and of the round
    # trip through radians (0:0.3:0.1 prints 0.3, not 0.30000000000000004)
    points = [{"slip_angle_deg": float(f"{np.degrees(a):.12g}"), "slip_ratio": float(f"{k:.12g}"),
               "fx_N": float(fx), "fy_N": float(fy), "mz_Nm": float(mz)}
              for a, k, fx, fy, mz in zip(A, K, *(np.broadcast_to(out[c], A.shape)
                                                  for c in ("fx_N", "fy_N", "mz_Nm")))]
    result = {"version": version_label(params), "axes": args.axes, "points": points}
    return emit(args, result, lambda r: f"{r['version']}, {r['axes']} axes, Fz = {load:.6g} N\n" + table(
        [[p["slip_angle_deg"], p["slip_ratio"], p["fx_N"], p["fy_N"], p["mz_Nm"]] for p in r["points"]],
        ["SA deg", "SR", "Fx N", "Fy N", "Mz N m"]))


def warn_ranges(path, rng, load, alpha_iso, kappa, gamma, pressure) -> None:
    """One stderr line per quantity (scalars or arrays, SI, ISO-W) that leaves the file's
    validity range ``rng`` (:class:`~workbench.validation.tir.ValidityRanges`)."""
    load, alpha_iso, kappa, gamma = (np.atleast_1d(np.asarray(x, float)) for x in (load, alpha_iso, kappa, gamma))
    checks = [("load", load, rng.load_N, 1.0, "N", "VERTICAL_FORCE_RANGE"),
              ("slip angle (ISO-W)", alpha_iso, rng.slip_angle_rad, from_si(1.0, "deg"), "deg",
               "SLIP_ANGLE_RANGE"),
              ("slip ratio", kappa, rng.slip_ratio, 1.0, "", "LONG_SLIP_RANGE"),
              ("inclination", gamma, rng.inclination_rad, from_si(1.0, "deg"), "deg",
               "INCLINATION_ANGLE_RANGE")]
    if pressure is not None:
        checks.append(("pressure", np.atleast_1d(np.asarray(pressure, float)), rng.pressure_Pa, 1.0, "Pa",
                       "INFLATION_PRESSURE_RANGE"))
    for name, x, r, scale, unit, section in checks:
        if r is None:
            continue
        out = (x < r[0] - 1e-12 * abs(r[0])) | (x > r[1] + 1e-12 * abs(r[1]))
        if np.any(out):
            bad = np.unique(x[out])
            print(f"workbench: warning: {path}: {name} {', '.join(f'{v * scale:.6g}' for v in bad[:5])}"
                  f"{' ...' if bad.size > 5 else ''} {unit} outside [{section}] "
                  f"{r[0] * scale:.6g} .. {r[1] * scale:.6g} {unit} ({int(out.sum())} of {x.size})",
                  file=sys.stderr)
