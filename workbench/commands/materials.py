"""``workbench materials fit|prony|plot``: rubber characterisation (section 4.4.1)."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..catalogue.datasets import resolve_input, specimen_density_kg_per_m3, tensile_sessions
from ..errors import InputError
from ..io.viscoelastic import DMAData, read_viscoelastic
from ..materials.card import MaterialCard, write_card
from ..materials.cyclic import stable_curves
from ..materials.fit import fit_hyperelastic
from ..materials.viscoelastic import fit_dma, fit_relaxation, write_table
from ..records import check_output_path
from ..report.materials import plot_fits
from ..units import parse_positive
from . import add_json_flag, emit, table

#: data flags, named as the modes they carry (the JSON and the fit say the same names)
MODE_FLAGS = (("uniaxial", "uniaxial"), ("planar", "planar"), ("equibiaxial", "equibiaxial"))


def register(sub) -> None:
    p = sub.add_parser("materials", help="fit hyperelastic and viscoelastic rubber models")
    s = p.add_subparsers(dest="action", metavar="ACTION", required=True)

    f = s.add_parser("fit", help="fit a hyperelastic model to one or several modes jointly")
    _data_args(f)
    f.add_argument("--model", default="yeoh", help="neo_hookean, mooney_rivlin, yeoh, ogden1..3, "
                   "arruda_boyce, gent (default yeoh)")
    f.add_argument("--error", choices=("relative", "absolute"), default="relative",
                   help="relative (eq. 4.28, default) or absolute least squares")
    f.add_argument("--range", default=None, help="stretch range of the data used, e.g. 1.0:1.7")
    f.add_argument("--check-range", default=None,
                   help="stretch range where Drucker stability must hold (default: fitted range, "
                        "at least 0.5:2.0)")
    f.add_argument("--starts", type=_positive_int, default=None, help="number of starting points")
    f.add_argument("--out", default=None, help="write a material card (TOML) for the FE layer")
    f.add_argument("--name", default="rubber", help="material name in the card")
    f.add_argument("--density", default=None, help="density for the card, with unit (default: "
                   "[specimen] density of the data's dataset.toml)")
    f.add_argument("--bulk-to-shear", type=float, default=1000.0,
                   help="K0/G0 for the card, >= 100 (default 1000)")
    add_json_flag(f)
    f.set_defaults(func=_fit)

    r = s.add_parser("prony", help="fit a Prony series to relaxation or DMA data")
    r.add_argument("file", help="CSV: time_s,relaxation_ratio or frequency_Hz,storage_modulus_MPa,"
                   "loss_modulus_MPa")
    r.add_argument("--terms", type=_positive_int, default=3, help="Prony terms (default 3)")
    r.add_argument("--out", default=None, help="write the series in table 7.1 form (CSV)")
    add_json_flag(r)
    r.set_defaults(func=_prony)

    q = s.add_parser("plot", help="stress-stretch, Mooney-Rivlin and residual plots (PNG)")
    _data_args(q)
    q.add_argument("--model", action="append", default=None,
                   help="model(s) to fit and overlay (repeatable; default neo_hookean, "
                        "mooney_rivlin, yeoh)")
    q.add_argument("--error", choices=("relative", "absolute"), default="relative",
                   help="relative (eq. 4.28, default) or absolute least squares")
    q.add_argument("--range", default=None, help="stretch range of the data used, e.g. 1.0:1.7")
    q.add_argument("--out", default="materials_plots", help="output folder for the PNG files")
    add_json_flag(q)
    q.set_defaults(func=_plot)


def _data_args(p) -> None:
    for flag, mode in MODE_FLAGS:
        p.add_argument(f"--{flag}", action="append", default=[], metavar="FILE",
                       help=f"{mode} data: a file, a dataset folder or a dataset id (repeatable)")
    p.add_argument("--lab-data", default=None, help="lab-data folder (default ./lab_data)")


def _positive_int(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        n = 0
    if n < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got '{text}'")
    return n


def parse_range(text: str | None, what: str = "--range") -> tuple[float, float] | None:
    if text is None:
        return None
    try:
        lo, hi = (float(x) for x in text.split(":"))
    except ValueError:
        raise InputError(f"{what} '{text}': expected LO:HI stretches, e.g. 1.0:1.7") from None
    if not 0 < lo < hi:
        raise InputError(f"{what} '{text}': need 0 < LO < HI")
    return lo, hi


def _curves(args):
    curves = []
    for flag, mode in MODE_FLAGS:
        for spec in getattr(args, flag):
            curves += stable_curves(tensile_sessions(spec, mode=mode, lab_data=args.lab_data))
    if not curves:
        raise InputError("no data: give --uniaxial FILE (and optionally --planar, --equibiaxial)")
    return curves


def _data_density(args) -> float:
    """The [specimen] density the datasets of the data flags give (one value), for a card."""
    datasets = {ds.id: ds for flag, _ in MODE_FLAGS for spec in getattr(args, flag)
                for _, ds in resolve_input(spec, args.lab_data) if ds is not None}
    density = specimen_density_kg_per_m3(datasets.values())
    if density is None:
        raise InputError("no density for the card: give --density (with unit) or [specimen] density "
                         "in the data's dataset.toml")
    return density


def _fit(args) -> int:
    density = None if args.density is None else parse_positive(args.density, "density", "--density")
    if args.out:
        check_output_path(args.out)
    if not args.bulk_to_shear >= 100:   # checked before the fit: the card would refuse it after
        raise InputError(f"--bulk-to-shear must be >= 100 (nearly incompressible rubber), got "
                         f"{args.bulk_to_shear:g}")
    fit = fit_hyperelastic(args.model, _curves(args), error=args.error,
                           stretch_range=parse_range(args.range),
                           check_range=parse_range(args.check_range, "--check-range"),
                           starts=args.starts)
    summary = fit.summary()
    if args.out:
        if not fit.stable:
            summary["card"] = None
            summary["card_refused"] = "fit is Drucker-unstable in its check range; no card written"
        else:
            card = MaterialCard(name=args.name, model=fit.model, parameters=fit.values,
                                density_kg_per_m3=_data_density(args) if density is None else density,
                                bulk_to_shear=args.bulk_to_shear, provenance=fit.provenance)
            summary["card"] = str(write_card(card, args.out))

    def text(s):
        rows = [[k, v["value"], v["stderr"] if v["stderr"] is not None else "-"]
                for k, v in s["parameters"].items()]
        out = [f"{s['model']} fit ({s['error_measure']} error), stretch {s['stretch_range'][0]:.3g}.."
               f"{s['stretch_range'][1]:.3g}" + ("  [SYNTHETIC DATA]" if s["synthetic_data"] else ""),
               table(rows, ["parameter", "value (SI)", "stderr"]),
               table([[m, e["n_points"], e["mean_rel_error"], e["rms_error_Pa"]]
                      for m, e in s["modes"].items()], ["mode", "points", "mean rel error", "rms error Pa"]),
               f"residual mean {s['residual_mean']:.4g} Pa, SD {s['residual_sd']:.4g} Pa",
               f"Drucker stable over {s['check_range'][0]:.3g}..{s['check_range'][1]:.3g}: "
               f"{'yes' if s['stable'] else 'NO'} (stable range {s['stability_range'][0]:.3g}.."
               f"{s['stability_range'][1]:.3g})"]
        out += [f"warning: {w}" for w in s["warnings"]]
        if s.get("card"):
            out.append(f"card written: {s['card']}")
        if s.get("card_refused"):
            out.append(f"card NOT written: {s['card_refused']}")
        return "\n".join(out)

    emit(args, summary, text)
    return 0 if fit.stable or not args.out else 1


def _prony(args) -> int:
    if args.out:
        check_output_path(args.out)
    data = read_viscoelastic(args.file)
    if isinstance(data, DMAData):
        series = fit_dma(data.frequency_Hz, data.storage_modulus_Pa, data.loss_modulus_Pa,
                         args.terms, provenance=data.provenance)
    else:
        series = fit_relaxation(data.time_s, data.ratio, args.terms, provenance=data.provenance)
    result = {"terms": [{"g": g, "tau_s": t, "g_stderr": gs, "tau_stderr_s": ts} for g, t, gs, ts
                        in zip(series.g, series.tau_s, series.g_stderr, series.tau_stderr_s)],
              "instantaneous_modulus_Pa": series.instantaneous_modulus_Pa,
              "rms_error": series.rms_error, "source": series.source}
    if args.out:
        result["table"] = str(write_table(series, args.out))
    return emit(args, result, lambda r: table(
        [[i + 1, t["g"], t["tau_s"]] for i, t in enumerate(r["terms"])], ["i", "g_i", "tau_i (s)"])
        + f"\nfitted to {r['source']} data, rms error {r['rms_error']:.3g}")


def _plot(args) -> int:
    check_output_path(args.out, folder=True)
    curves = _curves(args)
    models = args.model or ["neo_hookean", "mooney_rivlin", "yeoh"]
    fits = [fit_hyperelastic(m, curves, error=args.error, stretch_range=parse_range(args.range))
            for m in models]
    paths = plot_fits(fits, Path(args.out))
    return emit(args, {"figures": [str(p) for p in paths]}, lambda r: "\n".join(r["figures"]))
