"""``workbench ttc inspect|curves|fit|compare|plot``: flat-track (TTC/Calspan) run files.

    workbench ttc inspect RUN.dat --json
    workbench ttc curves RUN.dat --pressure 10psi --fz 150lbf --ia "0 deg" --json
    workbench ttc fit RUN1.dat RUN2.mat [--tir OUT.tir] --json
    workbench ttc compare A.dat B.dat --json
    workbench ttc compare RUN.dat FILE.tir --json
    workbench ttc compare RUN.dat ROLL.json --json      (the FE tire: `workbench tire roll --json`)
    workbench ttc plot RUN.dat --out DIR [--tir FIT.tir] --json
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import InputError
from ..io.ttc import CHANNELS, read_ttc
from ..metrics.slip import peak_mu
from ..records import check_output_path
from ..report.ttc import run_figures
from ..tire.dimensions import read_dimensions
from ..units import parse_positive, parse_quantity
from ..validation.compare import compare, pair_curves, stiffness, summary_row
from ..validation.fe_validation import flat_track_curves, read_rolling_json, validate
from ..validation.flat_track import analyse_files, mf_comparisons, run_curves
from ..validation.mf_admissibility import violations
from ..validation.mf_fit import model_curve
from ..validation.segment import Tolerances, all_curves, condition_curves, segment_run
from ..validation.tir import ranges_of, read_tir, version_label
from ..validation.tir_writer import validity_ranges, write_tir
from . import add_json_flag, emit, table
from .tir import warn_ranges

FILE_AXES_HELP = "tire axes of the file: sae (Calspan, default) or iso-w; results are SAE J670"


def _run_options(a) -> None:
    """Options every subcommand that reads runs shares."""
    a.add_argument("--file-axes", choices=("sae", "iso-w"), default="sae", help=FILE_AXES_HELP)
    a.add_argument("--warmup", help="drop everything before this time, with unit, e.g. '120 s' "
                   "(default: everything before the first steady condition)")
    a.add_argument("--test", choices=("cornering", "drive-brake"),
                   help="kind of run (default: detected from what is swept)")


def register(sub) -> None:
    p = sub.add_parser("ttc", help="flat-track (TTC/Calspan) runs: conditions, curves, MF fit, .tir")
    s = p.add_subparsers(dest="action", metavar="ACTION", required=True)

    a = s.add_parser("inspect", help="channels, units and the conditions found")
    _file_args(a)
    a.set_defaults(func=_inspect)

    a = s.add_parser("curves", help="force-slip curves per condition (SAE J670)")
    _file_args(a)
    _filter_args(a)
    a.add_argument("--direction", choices=("up", "down", "mean", "all"), default="all",
                   help="sweep direction of the curves: up, down, their mean, or all three "
                        "(default all)")
    a.add_argument("--bin-width", help="bin width on the slip axis: an angle for cornering "
                   "runs, e.g. '0.5 deg', a slip ratio for drive/brake runs, e.g. 0.01")
    a.add_argument("--slip", choices=("sr_loaded", "sx_sae"), default="sr_loaded",
                   help="slip ratio of drive/brake curves (default SR, the machine's)")
    a.set_defaults(func=_curves)

    a = s.add_parser("fit", help="fit the Magic Formula to the direction-averaged curves")
    a.add_argument("files", nargs="+", metavar="FILE", help="TTC run files (.dat or .mat)")
    _run_options(a)
    a.add_argument("--tir", help="write the fitted parameters to this .tir file (default: show "
                   "the fit, write nothing)")
    a.add_argument("--fittyp", type=int, choices=(61, 52), help="61 (MF 6.1, default) or 52")
    a.add_argument("--start", help="start from this .tir (its FITTYP, FNOMIN, NOMPRES, "
                   "UNLOADED_RADIUS and coefficients)")
    a.add_argument("--fnomin", help="nominal load, e.g. '200 lbf' (default: median load)")
    a.add_argument("--nompres", help="nominal pressure, e.g. '10 psi' (default: median)")
    a.add_argument("--unloaded-radius", help="UNLOADED_RADIUS, e.g. '9 in' (default: RL against "
                   "load extrapolated to zero load)")
    a.add_argument("--tire-model", metavar="DIR", help="tire model folder (e.g. fe_models/hoosier_lc0) "
                   "whose tire.toml [dimensions] give the .tir's WIDTH, ASPECT_RATIO, RIM_RADIUS, RIM_WIDTH")
    add_json_flag(a)
    a.set_defaults(func=_fit)

    a = s.add_parser("compare", help="table 6.4 metrics of FILE against REFERENCE, per condition")
    a.add_argument("file", metavar="FILE", help="TTC run file compared (.dat or .mat)")
    a.add_argument("reference", metavar="REFERENCE", help="TTC run file it is compared with; or "
                   "a .tir file: its Magic Formula compared with the run FILE; or the JSON of "
                   "`workbench tire roll --json` (or its roll.json, or a list of them): the FE "
                   "model's sweeps compared with the run FILE (FILE is then the reference)")
    _run_options(a)
    a.add_argument("--direction", choices=("up", "down", "mean", "study"), default="study",
                   help="curve compared (default: the study's single curve)")
    add_json_flag(a)
    a.set_defaults(func=_compare)

    a = s.add_parser("plot", help="figures 6.8-6.11 style PNGs of a run (and an MF fit)")
    _file_args(a)
    a.add_argument("--out", required=True, help="folder for the PNG files")
    a.add_argument("--tir", help="overlay this Magic Formula parameter set")
    a.set_defaults(func=_plot)


def _file_args(a) -> None:
    a.add_argument("file", metavar="FILE", help="TTC run file (.dat or .mat)")
    _run_options(a)
    add_json_flag(a)


def _filter_args(a) -> None:
    a.add_argument("--pressure", help="only this pressure, e.g. '10 psi'")
    a.add_argument("--fz", help="only this normal load FZ (a magnitude), e.g. '150 lbf'")
    a.add_argument("--ia", help="only this inclination angle, with unit, e.g. '0 deg'")
    a.add_argument("--sa", default=None,
                   help="drive/brake runs: only this slip angle, with unit, e.g. '2 deg' "
                        "(default 0 deg, the study's pure longitudinal slip)")


def _segment_kw(args) -> dict:
    kw = {"test": args.test}
    if args.warmup:
        kw["warmup_s"] = _option(args.warmup, "time", "--warmup")
    return kw


def _read(path: str, args):
    run = read_ttc(path, file_axes=args.file_axes)
    return run, segment_run(run, **_segment_kw(args))


def _inspect(args) -> int:
    run, seg = _read(args.file, args)

    result = {
        "file": run.path, "title": run.title, "synthetic": run.provenance.synthetic,
        "unit_system": run.unit_system, "file_axes": args.file_axes, "axes": run.axes,
        "samples": run.n_samples,
        "channels": [{"channel": ch, "unit": u, "field": CHANNELS[ch][0]} for ch, u in run.file_units.items()],
        "test": seg.test, "slip_quantity": seg.slip_quantity, "warmup_end_s": seg.warmup_end_s,
        "conditions": [c.to_dict() for c in seg.conditions]}

    def text(r):
        head = [f"{r['file']}: {r['title']}",
                f"  {r['samples']} samples, {r['unit_system']} units, file axes {r['file_axes']}, "
                f"{'SYNTHETIC' if r['synthetic'] else 'measured'}",
                "  channels: " + " ".join(f"{c['channel']}[{c['unit']}]" for c in r["channels"]),
                f"  {r['test']} run, warm-up until {r['warmup_end_s']:.1f} s, "
                f"{len(r['conditions'])} conditions:"]
        rows = [[c["index"], c["pressure_Pa"] / 1e3, c["load_N"], c["ia_deg"], c["speed_m_per_s"],
                 c["slip_angle_deg"], c["n_up"], c["n_down"], c["duration_s"]] for c in r["conditions"]]
        return "\n".join(head) + "\n" + table(rows, ["#", "P kPa", "Fz N", "IA deg", "V m/s",
                                                     "SA deg", "up", "down", "s"])

    return emit(args, result, text)


def _selected(args, seg):
    tol = Tolerances()
    want = {}
    if args.pressure:
        want["pressure_Pa"] = (parse_positive(args.pressure, "pressure", "--pressure"), tol.pressure_Pa)
    if args.fz:
        want["load_N"] = (parse_positive(args.fz, "force", "--fz"), tol.load_N)
    if args.ia is not None:
        want["ia_deg"] = (np.degrees(_option(args.ia, "angle", "--ia")), tol.ia_deg)
    if seg.test == "drive-brake":
        sa = "0 deg" if args.sa is None else args.sa
        want["slip_angle_deg"] = (np.degrees(_option(sa, "angle", "--sa")), tol.slip_angle_deg)
    chosen = [c for c in seg.conditions
              if all(abs(getattr(c, k) - v) <= t for k, (v, t) in want.items())]
    if not chosen:
        raise InputError(f"no condition matches {', '.join(f'{k}={v:.4g}' for k, (v, _) in want.items())} "
                         f"(found: {', '.join(f'P={c.pressure_Pa:.0f} Pa Fz={c.load_N:.0f} N IA={c.ia_deg:.1f}' for c in seg.conditions)})",
                         path=args.file)
    return chosen


def _option(text: str, dimension: str, flag: str) -> float:
    """A quantity option in SI; the error names the flag."""
    try:
        return parse_quantity(text, dimension)
    except InputError as exc:
        raise InputError(f"{flag}: {exc.message}") from None


def curve_json(curve) -> dict:
    """A curve as the ``ttc curves`` JSON: SAE J670 signs, stiffness a positive magnitude."""
    try:
        k = stiffness(curve)[0]
    except ValueError:            # the curve does not reach both sides of zero slip
        k = None
    out = {"pressure_Pa": curve.pressure_Pa, "load_N": curve.load_N, "ia_deg": curve.ia_deg,
           "direction": curve.direction}
    if curve.test == "cornering":
        out.update(slip_angle_deg=curve.slip, fy_N=curve.force_N, cornering_stiffness_N_per_deg=k)
    else:
        out.update(slip_ratio=curve.slip, fx_N=curve.force_N, longitudinal_stiffness_N=k)
    out["peak_mu"] = peak_mu(curve)
    return out


def _curves(args) -> int:
    run, seg = _read(args.file, args)
    dirs = ("up", "down", "mean") if args.direction == "all" else (args.direction,)
    slip = args.slip if seg.test == "drive-brake" else None
    bin_width = None
    if args.bin_width is not None:
        bin_width = (np.degrees(parse_positive(args.bin_width, "angle", "--bin-width"))
                     if seg.test == "cornering" else
                     parse_positive(args.bin_width, "dimensionless", "--bin-width", "1"))
    curves = []
    for c in _selected(args, seg):
        got = condition_curves(run, seg, c, slip=slip, bin_width=bin_width)
        curves += [curve_json(got[d]) for d in dirs if d in got]
    result = {"curves": curves}

    def text(r):
        rows = []
        for c in r["curves"]:
            k = c.get("cornering_stiffness_N_per_deg", c.get("longitudinal_stiffness_N"))
            rows.append([c["pressure_Pa"] / 1e3, c["load_N"], c["ia_deg"], c["direction"],
                         len(c.get("fy_N", c.get("fx_N"))), "-" if k is None else k, c["peak_mu"]])
        unit = "N/deg" if seg.test == "cornering" else "N"
        return table(rows, ["P kPa", "Fz N", "IA deg", "direction", "points", f"stiffness {unit}", "peak mu"])

    return emit(args, result, text)


def _fit(args) -> int:
    if args.tir:
        check_output_path(args.tir)
    kw = {}
    if args.start:
        start = read_tir(args.start)
        if args.fittyp and args.fittyp != start.fittyp:
            raise InputError(f"--fittyp {args.fittyp} but the start file has FITTYP {start.fittyp}",
                             path=args.start)
        kw.update(start=start, unloaded_radius_m=start.unloaded_radius_m)
    if args.unloaded_radius:
        kw["unloaded_radius_m"] = parse_positive(args.unloaded_radius, "length", "--unloaded-radius")
    if args.fnomin:
        kw["fnomin_N"] = parse_positive(args.fnomin, "force", "--fnomin")
    if args.nompres:
        kw["nompres_Pa"] = parse_positive(args.nompres, "pressure", "--nompres")
    ft = analyse_files(args.files, file_axes=args.file_axes, segment_kw=_segment_kw(args),
                       fittyp=args.fittyp or 61, progress=True, **kw)
    fit = ft.fit
    comments = tuple(f"fitted by workbench ttc fit to {Path(f).name}" for f in args.files)
    bad = violations(fit.constraints)
    if bad:
        comments += ("NOT PHYSICALLY ADMISSIBLE: " + ", ".join(f"{k} = {v:.3g}" for k, v in bad.items()),)
    dims = read_dimensions(args.tire_model) if args.tire_model else None
    if dims is None:
        comments += ("WIDTH, ASPECT_RATIO, RIM_RADIUS, RIM_WIDTH unknown: no tire model given",)
    if args.tir:   # validity ranges: those of the curves the fit used
        write_tir(fit.parameters, args.tir, comments, dimensions=dims,
                  ranges=validity_ranges([c for r in ft.runs for c in r.fit_curves]))
    result = {"tir": str(args.tir) if args.tir else None, "fittyp": fit.parameters.fittyp,
              "synthetic": fit.parameters.provenance.synthetic, "admissible": fit.admissible,
              "unloaded_radius_m": ft.unloaded_radius_m,
              "vertical_stiffness_N_per_m": ft.vertical_stiffness_N_per_m,
              "constraints": fit.constraints, "curve_errors": [e.to_dict() for e in fit.curve_errors],
              "stages": [{k: v for k, v in s.to_dict().items() if k != "message"} for s in fit.stages],
              "coefficients": fit.parameters.coefficients}

    def text(r):
        rows = [[e["force"], e["pressure_Pa"] / 1e3, e["load_N"], e["ia_deg"], e["rms_N"],
                 100 * e["rms_relative"]] for e in r["curve_errors"]]
        bad = [k for k, v in r["constraints"].items() if v > 1e-9]
        return (table(rows, ["force", "P kPa", "Fz N", "IA deg", "RMS N", "RMS % of peak"])
                + f"\nadmissible: {'yes' if r['admissible'] else 'NO: ' + ', '.join(bad)}"
                + f"\nUNLOADED_RADIUS {r['unloaded_radius_m']:.5g} m, VERTICAL_STIFFNESS "
                + f"{r['vertical_stiffness_N_per_m']:.5g} N/m (NaN: not measured)"
                + (f"\nwrote {r['tir']}" if r["tir"] else "\nno .tir written (give --tir FILE)"))

    emit(args, result, text)
    return 0 if fit.admissible else 1   # shown (and written) with its label, not called good


def _compare(args) -> int:
    if str(args.reference).lower().endswith(".tir"):
        return _compare_tir(args)
    if _is_json(args.reference):
        return _compare_rolling(args)

    def curves(path):
        run, seg = _read(path, args)
        return [d[args.direction] for _, d in all_curves(run, seg) if args.direction in d]

    pairs = pair_curves(curves(args.file), curves(args.reference))
    if not pairs:
        raise InputError(f"no condition of {args.reference} is in {args.file}")
    rows = [summary_row(compare(model, test)) for model, test in pairs]
    result = {"comparisons": rows}
    return emit(args, result, lambda r: _comparison_table(r["comparisons"], "stiffness", "stiffness ref"))


def _comparison_table(rows: list[dict], model: str, test: str) -> str:
    """The text table of summary rows (:func:`~workbench.validation.compare.summary_row`);
    ``model`` and ``test`` head the two stiffness columns."""
    return table([[x["test"], x["pressure_Pa"] / 1e3, x["load_N"], x["ia_deg"], x["area_error_percent"],
                   x["residual_mean_N"], x["residual_sd_N"], x["stiffness_model"], x["stiffness_test"]]
                  for x in rows],
                 ["test", "P kPa", "Fz N", "IA deg", "error %", "resid mean N", "resid SD N", model, test])


def _compare_tir(args) -> int:
    """Table 6.4 metrics of a .tir's Magic Formula (any version the reader takes, pure slip, SAE
    J670) against every condition of the run, the run being the test (``compare(model, test)``)."""
    params = read_tir(args.reference)
    run, seg = _read(args.file, args)
    curves = [(c, d[args.direction]) for c, d in all_curves(run, seg) if args.direction in d]
    if not curves:
        raise InputError(f"no {args.direction} curve in the run", path=args.file)
    corner = [x for _, x in curves if x.test == "cornering"]
    warn_ranges(args.reference, ranges_of(params), [x.load_N for _, x in curves],
                -np.radians(np.concatenate([x.slip for x in corner] or [[0.0]])),   # SAE -> ISO-W
                np.concatenate([x.slip for _, x in curves if x.test != "cornering"] or [[0.0]]),
                np.radians([x.ia_deg for _, x in curves]), [x.pressure_Pa for _, x in curves])
    rows = [summary_row(compare(model_curve(params, x, sx_per_sr=c.sx_per_sr), x)) for c, x in curves]
    result = {"tir": str(args.reference), "version": version_label(params), "comparisons": rows}
    return emit(args, result, lambda r: f"{r['tir']}: {r['version']} against {args.file}\n"
                + _comparison_table(r["comparisons"], "stiffness MF", "stiffness run"))


def _is_json(path: str) -> bool:
    """A .json name, or a file whose first non-blank byte opens a JSON object or array (TTC
    run files start with a header line or a MATLAB header)."""
    if str(path).lower().endswith(".json"):
        return True
    try:
        with open(path, "rb") as f:
            return f.read(256).lstrip()[:1] in (b"{", b"[")
    except OSError:       # the TTC reader names the file and the fault
        return False


def _compare_rolling(args) -> int:
    """Table 6.4 of the FE model's steady rolling sweeps (a rolling JSON, recognised by its keys)
    against the run's curves of the same pressure, load and camber, the run being the test;
    FE sweeps of the other kind of test are listed as skipped, FE sweeps without a
    condition of the run as missing (one line each)."""
    fe = read_rolling_json(args.reference)
    run = run_curves(read_ttc(args.file, file_axes=args.file_axes), **_segment_kw(args))
    kind = run.segmentation.test
    skipped = sorted({s.test for s in fe if s.test != kind})
    fe = [s for s in fe if s.test == kind]
    if not fe:
        raise InputError(f"the rolling result has no {kind} sweep ({args.file} is a {kind} run)",
                         path=args.reference)
    v = validate(fe, flat_track_curves([run], args.direction))
    if not v.comparisons:
        raise InputError(f"{len(v.missing)} FE sweep(s) without a comparable {args.direction} curve in "
                         f"{args.file}; first: {v.missing[0]}", path=args.reference)
    result = {"rolling": str(args.reference), "run": str(args.file),
              "skipped": [f"{t} sweeps: {args.file} is a {kind} run" for t in skipped], **v.summary()}

    def text(r):
        rows = [[x["test"], x["slip_quantity"], x["pressure_Pa"] / 1e3, x["load_N"], x["ia_deg"],
                 x["area_error_percent"], x["residual_mean_N"], x["residual_sd_N"], x["stiffness_model"],
                 x["stiffness_test"], x["stiffness_unit"], x["peak_mu_model"], x["peak_mu_test"]]
                for x in r["table_6_4"]]
        tag = " (SYNTHETIC test data)" if r["test_synthetic"] else ""
        return "\n".join([f"{r['rolling']}: FE model against {r['run']}{tag}; mu {r['mu']['value']:g} "
                          f"({r['mu']['source']})",
                          table(rows, ["test", "slip", "P kPa", "Fz N", "IA deg", "error %", "resid mean N",
                                       "resid SD N", "stiffness FE", "stiffness test", "unit", "peak mu FE",
                                       "peak mu test"])]
                         + [f"missing: {m}" for m in r["missing"]] + [f"skipped: {m}" for m in r["skipped"]])

    return emit(args, result, text)


def _plot(args) -> int:
    check_output_path(args.out, folder=True)
    run, seg = _read(args.file, args)
    curves = all_curves(run, seg)
    comps = mf_comparisons(curves, read_tir(args.tir)) if args.tir else ()
    figures = run_figures(run, seg, curves, args.out, comparisons=comps)
    result = {"figures": [{"path": f.path, "caption": f.caption} for f in figures], "out": args.out}
    return emit(args, result, lambda r: "\n".join(f"wrote {Path(r['out']) / f['path']}" for f in r["figures"]))
