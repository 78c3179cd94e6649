"""``workbench datasets list|show ID|check [ID]|add KIND FILES... --tire NAME|new-tire NAME``:
the lab-data catalogue, and loading new test data into it."""

from __future__ import annotations

import argparse

from ..catalogue.datasets import KINDS, find_dataset, list_datasets
from ..catalogue.ingest import add_files, check_dataset
from ..catalogue.scaffold import new_tire
from ..errors import InputError
from . import add_json_flag, emit, table


def register(sub) -> None:
    p = sub.add_parser("datasets", help="list, show and check datasets in lab_data/")
    p.add_argument("--lab-data", default=None, help="lab-data folder (default ./lab_data)")
    s = p.add_subparsers(dest="action", metavar="ACTION", required=True)
    a = s.add_parser("list", help="every dataset with its format and whether it is synthetic")
    add_json_flag(a)
    a.set_defaults(func=_list)
    a = s.add_parser("show", help="one dataset's metadata and files")
    a.add_argument("id", help="dataset id: its folder below lab_data, e.g. hoosier_lc0/tensile")
    add_json_flag(a)
    a.set_defaults(func=_show)
    a = s.add_parser("check", help="hashes match dataset.toml and every file parses")
    a.add_argument("id", nargs="?", help="one dataset (default: all)")
    add_json_flag(a)
    a.set_defaults(func=_check)
    a = s.add_parser("add", help="copy measured files into lab_data/TIRE/KIND after parsing each")
    a.add_argument("kind", choices=sorted(KINDS), help="the stage's data folder")
    a.add_argument("files", nargs="+", help="raw files as measured (only read, never changed)")
    a.add_argument("--tire", required=True, help="tire folder under lab_data (see new-tire)")
    a.add_argument("--meta", action="append", default=[], metavar="KEY=VALUE",
                   help="a [[files]] attribute of every file (coupon=TC0D, pressure='10 psi'), or "
                        "TABLE.KEY=VALUE for dataset.toml [dataset|specimen|test|columns]")
    a.add_argument("--lab-data", default=argparse.SUPPRESS, help="lab-data folder")
    add_json_flag(a)
    a.set_defaults(func=_add)
    a = s.add_parser("new-tire", help="scaffold lab_data/NAME and fe_models/NAME (values marked ESTIMATE)")
    a.add_argument("name", help="tire name: the folder created under lab_data and fe_models")
    a.add_argument("--lab-data", default=argparse.SUPPRESS, help="lab-data folder (created if missing)")
    a.add_argument("--fe-models", default=None, help="model folder (default: fe_models beside lab_data)")
    add_json_flag(a)
    a.set_defaults(func=_new_tire)


def _list(args) -> int:
    ds = list_datasets(args.lab_data)
    rows = [{"id": d.id, "title": d.title, "format": d.format, "synthetic": d.synthetic,
             "files": len(d.files)} for d in ds]
    return emit(args, {"datasets": rows}, lambda r: table(
        [[x["id"], x["format"], "yes" if x["synthetic"] else "no", x["files"], x["title"]]
         for x in r["datasets"]], ["id", "format", "synthetic", "files", "title"]))


def _show(args) -> int:
    d = find_dataset(args.id, args.lab_data)

    def text(r):
        lines = [f"{d.id}: {d.title}", f"  synthetic: {'yes' if d.synthetic else 'no'}",
                 f"  source: {d.source}", f"  format: {d.format}", f"  date: {d.date}"]
        for section in ("specimen", "test", "columns"):
            for k, v in getattr(d, section).items():
                lines.append(f"  {section}.{k}: {v}")
        lines += [f"  file {f.path}  sha256 {f.sha256[:16]}...  {f.attributes}" for f in d.files]
        return "\n".join(lines)

    return emit(args, d, text)


def _check(args) -> int:
    ds = [find_dataset(args.id, args.lab_data)] if args.id else list_datasets(args.lab_data)
    report = {d.id: check_dataset(d) for d in ds}
    ok = all(c.hash_ok and c.parsed for cs in report.values() for c in cs)
    rows = [[i, c.path, "ok" if c.hash_ok else "MISMATCH", "ok" if c.parsed else "FAILED", c.message]
            for i, cs in report.items() for c in cs]
    emit(args, {"ok": ok, "datasets": report},
         lambda r: table(rows, ["dataset", "file", "hash", "parse", "message"]) +
         f"\n{'all files ok' if ok else 'problems found'}")
    return 0 if ok else 1


def _add(args) -> int:
    meta = {}
    for pair in args.meta:
        key, eq, text = pair.partition("=")
        if not eq or not key.strip():
            raise InputError(f"--meta '{pair}': expected KEY=VALUE")
        meta[key.strip()] = text.strip()
    ds = add_files(args.kind, args.files, args.tire, meta, args.lab_data)
    added = ds.files[-len(args.files):]
    return emit(args, {"dataset": ds.id, "synthetic": ds.synthetic, "files": added}, lambda r: "\n".join(
        [f"{r['dataset']}: added {len(added)} file(s) (synthetic: {'yes' if ds.synthetic else 'no'})"]
        + [f"  {f.path}  sha256 {f.sha256[:16]}..." for f in added]))


def _new_tire(args) -> int:
    made = new_tire(args.name, getattr(args, "lab_data", None), args.fe_models)
    return emit(args, made, lambda r: f"lab data: {r['lab_data']}\nmodel: {r['fe_models']}/tire.toml "
                                      f"(every value an ESTIMATE from the template: edit it)")
