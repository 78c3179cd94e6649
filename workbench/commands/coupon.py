"""``workbench coupon simulate|invert|plot``: coupon virtual tests and the cord-modulus fit."""

from __future__ import annotations

from pathlib import Path

from ..catalogue.datasets import fe_models_root, find_dataset, lab_data_root
from ..coupon.inverse import fit_cord_modulus, predict, prediction_fits, read_curves, read_models
from ..coupon.model import read_coupon
from ..coupon.virtual import simulate
from ..fe.model import FEModel
from ..records import write_atomic
from ..report.coupon import plot_curves
from ..units import parse_quantity
from . import add_json_flag, add_sweep_flags, emit, sweep_options, table

ENGINES = FEModel.ENGINES

DEFAULT_DATA = "hoosier_lc0/coupons"         # dataset id in the lab-data catalogue


def register(sub) -> None:
    p = sub.add_parser("coupon", help="coupon virtual tests and inverse cord-modulus estimation")
    s = p.add_subparsers(dest="action", metavar="ACTION", required=True)
    a = s.add_parser("simulate", help="virtual tensile / planar test of one coupon model")
    a.add_argument("model", help="coupon model TOML (fe_models/coupons/tc0d.toml)")
    a.add_argument("--cord-modulus", help="cord modulus with unit (default: the cord card's)")
    a.add_argument("--refine", type=float, default=1.0, help="mesh refinement factor")
    a.add_argument("--vtu", help="write the final deformed state here (ParaView)")
    a.add_argument("--surface-field", metavar="FILE.json",
                   help="write the top-surface field at the last step (E_xx, E_yy, E_xy, u, v at "
                        "the top cells) as JSON for `workbench dic compare`")
    a.add_argument("--engine", choices=ENGINES, default="kernel",
                   help="FE engine: kernel (compiled, default) or sfepy (SfePy's own terms, the "
                        "reference: same forces to round-off, slower)")
    add_json_flag(a)
    a.set_defaults(func=_simulate)
    a = s.add_parser("invert", help="fit the cord modulus to TC0D + TC90D (eqs. 4.30-4.31)")
    _data_options(a)
    a.add_argument("--fit-ply-thickness", action="store_true", help="fit the ply thickness too")
    a.add_argument("--refine", type=float, default=1.0,
                   help="mesh refinement factor (the data's mesh is the default)")
    a.add_argument("--initial-modulus", default="2 GPa", help="start value with unit")
    add_sweep_flags(a)
    add_json_flag(a)
    a.set_defaults(func=_invert)
    a = s.add_parser("plot", help="plot the dataset's curves (and model curves) to a PNG")
    _data_options(a)
    a.add_argument("--cord-modulus", help="overlay virtual tests at this modulus (with unit)")
    a.add_argument("--out", default="reports/coupon_curves.png", help="PNG to write")
    add_json_flag(a)
    a.set_defaults(func=_plot)


def _data_options(a) -> None:
    a.add_argument("--data", default=DEFAULT_DATA,
                   help=f"coupon dataset: a folder, or a dataset id of the lab-data catalogue "
                        f"(default {DEFAULT_DATA})")
    a.add_argument("--lab-data", help="lab-data folder of the catalogue (default: ./lab_data, "
                                      "else the repository's)")
    a.add_argument("--models", help="coupon model folder (default: fe_models/coupons beside the "
                                    "lab-data folder)")


def _sources(args) -> tuple[Path, Path]:
    """(dataset folder, model folder): --data as a folder, else a catalogue id; --models, else
    the catalogue's fe_models/coupons (never the working directory)."""
    data = Path(args.data)
    if not data.is_dir():
        data = Path(find_dataset(args.data, lab_data_root(args.lab_data)).root)
    models = Path(args.models) if args.models else fe_models_root(lab_data=args.lab_data) / "coupons"
    return data, models


def _simulate(args) -> int:
    model = read_coupon(args.model).refined(args.refine)
    E = parse_quantity(args.cord_modulus, "pressure") if args.cord_modulus else None
    result = simulate(model, E, progress=True, vtu_path=args.vtu, engine=args.engine)
    if args.surface_field:
        write_atomic(args.surface_field, result.surface_field().to_json())
    out = {"coupon": result.coupon, "test": result.test, "engine": result.engine,
           "cord_modulus_Pa": result.cord_modulus_Pa,
           "displacement_m": result.displacement_m, "force_N": result.force_N,
           "sensor_strain": result.sensor_strain, "n_dofs": result.n_dofs,
           "wall_s": result.wall_s, "solver": result.solver}
    return emit(args, out, lambda r: f"{r['coupon']} ({r['test']}), cord modulus "
                f"{r['cord_modulus_Pa'] / 1e6:.0f} MPa, {r['n_dofs']} DOFs, engine {r['engine']}, "
                f"{r['wall_s']:.1f} s\n"
                + table([[d * 1e3, f] + [v[i] for v in r["sensor_strain"].values()]
                         for i, (d, f) in enumerate(zip(r["displacement_m"], r["force_N"]))],
                        ["displacement_mm", "force_N"] + [f"strain {k}" for k in r["sensor_strain"]]))


def _invert(args) -> int:
    data, model_dir = _sources(args)
    models = {k: m.refined(args.refine) for k, m in read_models(model_dir).items()}
    curves = read_curves(data)
    sweep = sweep_options(args)
    fit = fit_cord_modulus(models, curves, parse_quantity(args.initial_modulus, "pressure"),
                           fit_ply_thickness=args.fit_ply_thickness, progress=True, sweep=sweep)
    preds = predict(models, fit, curves, progress=True, sweep=sweep)
    out = {"cord_modulus_Pa": fit.modulus_summary(),
           "ply_thickness_m": {"value": fit.ply_thickness_m, "stderr": fit.ply_thickness_stderr_m},
           "correlation": fit.correlation, "objective": fit.objective_N2,
           "curve_fits": fit.curve_fits, "synthetic": fit.synthetic,
           "n_simulations": fit.n_simulations, "wall_s": fit.wall_s,
           "predictions": {}}
    stats = prediction_fits(preds, curves, models)
    for name, res in preds.items():   # one name for the grip travel, as coupon simulate says
        out["predictions"][name] = {"displacement_m": res.displacement_m, "force_N": res.force_N,
                                    "sensor_strain": res.sensor_strain,
                                    "curve_fits": [f for f in stats if f.coupon == name]}

    def text(r):
        E = r["cord_modulus_Pa"]
        lines = [f"cord modulus {E['value'] / 1e6:.1f} MPa (joint fit); 95 % with specimen "
                 f"scatter {E['interval95'][0] / 1e6:.1f} - {E['interval95'][1] / 1e6:.1f} MPa "
                 f"(specimens {E['specimens_combined'] / 1e6:.1f} +/- {E['stderr'] / 1e6:.1f}, "
                 f"{E['dof']:.1f} dof, angle bias removed); residual SE "
                 f"{E['stderr_residual'] / 1e6:.1f} MPa (noise only)"
                 + ("   [synthetic data]" if r["synthetic"] else ""),
                 f"objective (eq. 4.30) {r['objective']:.4g} N^2, {r['n_simulations']} virtual "
                 f"tests, {r['wall_s']:.0f} s"]
        lines.append(table([[c.coupon, c.specimen, c.residual_mean_N, c.residual_sd_N, c.n_points,
                             c.modulus_estimate_Pa / 1e6] for c in r["curve_fits"]],
                           ["coupon", "specimen", "MR_N", "STD_N", "points", "E_alone_MPa"]))
        for name, p in r["predictions"].items():
            lines.append(f"prediction {name}: force at max displacement {p['force_N'][-1]:.2f} N"
                         + "".join(f"; {c.specimen} MR {c.residual_mean_N:.2f} N, STD "
                                   f"{c.residual_sd_N:.2f} N" for c in p["curve_fits"]))
        return "\n".join(lines)

    return emit(args, out, text)


def _plot(args) -> int:
    data, model_dir = _sources(args)
    curves = read_curves(data)
    sims = {}
    if args.cord_modulus:
        E = parse_quantity(args.cord_modulus, "pressure")
        models = read_models(model_dir)
        sims = {c: simulate(m, E, progress=True) for c, m in models.items()
                if any(cv.coupon == c for cv in curves)}
    path = plot_curves(curves, sims, args.out)
    return emit(args, {"figure": str(path), "curves": len(curves)},
                f"wrote {path} ({len(curves)} curves)")
