"""The ``workbench`` command: one subcommand per stage; thin (parse, call, print).

Each stage's commands live in ``workbench/commands/<name>.py`` with ``register(subparsers)``
adding its parser and setting ``func`` to a handler ``handler(args) -> int``. Handlers return
an exit code; every user-visible result is printed as text, or as JSON with ``--json``.
A :class:`~workbench.errors.WorkbenchError` becomes one line on stderr and its exit code
(:data:`EXIT_CODES`); so does, as a last resort, an operating-system error reading or writing a
file (named) that a reader or writer did not turn into an InputError itself.
"""

from __future__ import annotations

import argparse
import importlib
import re
import sys

from . import __version__
from .errors import WorkbenchError

#: subcommand modules under workbench.commands, in the order of the workflow
COMMANDS = ("datasets", "materials", "dic", "coupon", "tire", "ttc", "tir", "reproduce")


#: exit codes of every command (also in ``workbench --help`` and the README)
EXIT_CODES = {0: "done", 1: "a solve or fit that failed (or a result written but not called good: "
              "an inadmissible fit, a dataset check with problems)",
              2: "bad input: a file, option or value to fix (one line on stderr names it)"}


class _Parser(argparse.ArgumentParser):
    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        # values that start with a minus and a digit are values ('--slip-angle -12:12:2',
        # '--sa -4deg'), not options: argparse alone takes only plain negative numbers
        self._negative_number_matcher = re.compile(r"^-\.?\d")

    def error(self, message):  # one line and exit 2, as for every other bad input
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="workbench", description=__doc__.splitlines()[0],
                     formatter_class=argparse.RawDescriptionHelpFormatter,
                     epilog="exit codes:\n" + "\n".join(f"  {k}  {v}" for k, v in EXIT_CODES.items()))
    parser.add_argument("--version", action="version", version=f"workbench {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name in COMMANDS:
        try:
            module = importlib.import_module(f"workbench.commands.{name}")
        except ModuleNotFoundError as exc:
            if exc.name != f"workbench.commands.{name}":
                raise
            continue  # stage not built in this checkout
        module.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help(sys.stderr)
        return 2
    try:
        return int(args.func(args) or 0)
    except WorkbenchError as exc:
        print(f"workbench: error: {exc}", file=sys.stderr)
        return exc.exit_code
    except BrokenPipeError:  # output piped into `head` and closed: not an error of ours
        sys.stderr.close()
        return 0
    except OSError as exc:   # a file the readers did not vet (their own errors name the line)
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"workbench: error: {where}{exc.strerror or exc}", file=sys.stderr)
        return 2
    except UnicodeDecodeError as exc:
        print(f"workbench: error: an input file is not UTF-8 text ({exc.reason} at byte "
              f"{exc.start})", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("workbench: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
