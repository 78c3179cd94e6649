"""``workbench reproduce STUDY``: the whole workflow on lab_data/STUDY -> reports/STUDY/index.html."""

from __future__ import annotations

from . import add_json_flag, emit


def register(sub) -> None:
    p = sub.add_parser("reproduce", help="run a study's whole workflow and write its HTML report")
    p.add_argument("study", help="study folder under lab_data, e.g. hoosier_lc0")
    p.add_argument("--out", default=None, help="report folder (default reports/STUDY)")
    p.add_argument("--lab-data", default=None)
    p.add_argument("--fe-models", default=None)
    p.add_argument("--stages", default=None, help="comma-separated subset of the stages (default all)")
    add_json_flag(p)
    p.set_defaults(func=_run)


def _run(args) -> int:
    from ..pipeline import reproduce

    stages = [s.strip() for s in args.stages.split(",")] if args.stages else None
    summary = reproduce(args.study, args.out, args.lab_data, args.fe_models, stages=stages)
    return emit(args, summary, lambda s: f"report: {s['report']}\nstages: {', '.join(s['stages'])}")
