"""``workbench reproduce STUDY``: the whole workflow on lab_data/STUDY -> reports/STUDY/index.html.

Stages whose inputs are unchanged come from the report folder's cache (workbench.cache);
``--force STAGE`` re-runs one, ``--no-cache`` runs all and stores nothing."""

from __future__ import annotations

from ..errors import InputError
from ..pipeline import reproduce, stage_names
from . import add_json_flag, add_sweep_flags, emit, sweep_options


def register(sub) -> None:
    p = sub.add_parser("reproduce", help="run a study's whole workflow and write its HTML report")
    p.add_argument("study", help="study folder under lab_data, e.g. hoosier_lc0")
    p.add_argument("--out", default=None, help="report folder (default reports/STUDY)")
    p.add_argument("--lab-data", default=None, help="lab-data folder (default ./lab_data)")
    p.add_argument("--fe-models", default=None,
                   help="model folder (default fe_models beside the lab-data folder)")
    p.add_argument("--stages", default=None, type=_stages,
                   help=f"comma-separated subset of the stages {', '.join(stage_names())} "
                        "(default all)")
    p.add_argument("--force", default=None, metavar="STAGES", type=_stages,
                   help="comma-separated stages to re-run even when their inputs are unchanged")
    p.add_argument("--no-cache", action="store_true",
                   help="run every stage and store nothing in the report folder's .cache/")
    p.add_argument("--uncertainty", action="store_true",
                   help="also run the uncertainty stage: the spring rate's Morris ranking and "
                        "90 % band over uncertainty.toml's inputs and the crown study, into the "
                        "report's summary table (about an hour more on 2 cores)")
    add_sweep_flags(p)
    add_json_flag(p)
    p.set_defaults(func=_run)


def _stages(text: str) -> list[str]:
    return [s.strip() for s in text.split(",") if s.strip()]


def _check_stages(option: str, names: list[str] | None) -> None:
    """Stage names known, checked before anything runs or is written."""
    if names is None:
        return
    unknown = [s for s in names if s not in stage_names()]
    if unknown or not names:
        raise InputError(f"{option}: unknown stage(s) {', '.join(unknown) or '(none given)'} "
                         f"(known: {', '.join(stage_names())})")


def _run(args) -> int:
    _check_stages("--stages", args.stages)
    _check_stages("--force", args.force)
    stages = args.stages
    summary = reproduce(args.study, args.out, args.lab_data, args.fe_models, stages=stages, force=args.force,
                        cache=not args.no_cache, sweep=sweep_options(args),
                        uncertainty=args.uncertainty)
    return emit(args, summary, lambda s: f"report: {s['report']}\nstages: {', '.join(s['stages'])}")
