"""Subcommand modules of the ``workbench`` CLI and the helpers they share."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any, Callable

from ..errors import InputError
from ..parallel import SweepOptions
from ..records import to_plain

#: the commands (modules of this package), in the order of the workflow, with the one-line help
#: each module's ``register`` gives its parser
COMMANDS = {
    "datasets": "list, show and check datasets in lab_data/",
    "materials": "fit hyperelastic and viscoelastic rubber models",
    "dic": "2D digital image correlation: displacement and strain fields",
    "coupon": "coupon virtual tests and inverse cord-modulus estimation",
    "tire": "tire model: section mesh, 3D mesh, mass, virtual tests",
    "ttc": "flat-track (TTC/Calspan) runs: conditions, curves, MF fit, .tir",
    "tir": "Magic Formula .tir property files: show, evaluate",
    "reproduce": "run a study's whole workflow and write its HTML report",
}


def add_json_flag(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", action="store_true", help="print the result as JSON on stdout")


def add_sweep_flags(parser: argparse.ArgumentParser) -> None:
    """--workers / --scheduler / --serial: how a command's independent FE runs are spread."""
    parser.add_argument("--workers", type=int, default=2,
                        help="worker processes of the local Dask cluster (default 2: the cores)")
    parser.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                        help="an existing Dask scheduler to submit the runs to (default: a "
                             "LocalCluster started for the command)")
    parser.add_argument("--serial", action="store_true",
                        help="run the cases one after the other in this process (same results)")


def sweep_options(args: argparse.Namespace):
    """The SweepOptions of :func:`add_sweep_flags`'s flags."""
    if args.workers < 1:
        raise InputError(f"--workers must be >= 1, got {args.workers}")
    return SweepOptions(workers=args.workers, scheduler=args.scheduler, serial=args.serial)


def emit(args: argparse.Namespace, result: Any, text: Callable[[Any], str] | str) -> int:
    """Print ``result`` as JSON (``--json``) or as the text ``text(result)``; return 0."""
    if getattr(args, "json", False):
        json.dump(to_plain(result), sys.stdout, indent=2, allow_nan=False)
        sys.stdout.write("\n")
    else:
        sys.stdout.write((text(result) if callable(text) else text).rstrip("\n") + "\n")
    return 0


def table(rows: list[list[Any]], header: list[str]) -> str:
    """A plain fixed-width text table."""
    cells = [[str(c) for c in header]] + [[_fmt(c) for c in r] for r in rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(header))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(r, widths)) for r in cells]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def _fmt(c: Any) -> str:
    if isinstance(c, float):
        return f"{c:.4g}"
    return str(c)
