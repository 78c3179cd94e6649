"""``workbench datasets list|show ID|check [ID]``: the lab-data catalogue."""

from __future__ import annotations

from ..catalogue import check_dataset, find_dataset, list_datasets
from . import add_json_flag, emit, table


def register(sub) -> None:
    p = sub.add_parser("datasets", help="list, show and check datasets in lab_data/")
    p.add_argument("--lab-data", default=None, help="lab-data folder (default ./lab_data)")
    s = p.add_subparsers(dest="action", metavar="ACTION", required=True)
    a = s.add_parser("list", help="every dataset with its format and whether it is synthetic")
    add_json_flag(a)
    a.set_defaults(func=_list)
    a = s.add_parser("show", help="one dataset's metadata and files")
    a.add_argument("id")
    add_json_flag(a)
    a.set_defaults(func=_show)
    a = s.add_parser("check", help="hashes match dataset.toml and every file parses")
    a.add_argument("id", nargs="?", help="one dataset (default: all)")
    add_json_flag(a)
    a.set_defaults(func=_check)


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
