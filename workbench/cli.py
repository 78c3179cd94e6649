"""The ``workbench`` command: one subcommand per stage; thin (parse, call, print).

Each stage's commands live in ``workbench/commands/<name>.py`` with ``register(subparsers)``
adding its parser and setting ``func`` to a handler ``handler(args) -> int``. Handlers return
an exit code; every user-visible result is printed as text, or as JSON with ``--json``.
The index of commands and their one-line help is :data:`workbench.commands.COMMANDS`; only the
module of the command given is imported (the others appear in ``--help`` by their index line):
each imports its whole stack at its top, and all of them together take about 3 s to import
against 0.5 s for one, on every call of the command.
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
from .commands import COMMANDS
from .errors import WorkbenchError

#: exit codes of every command (also in ``workbench --help`` and the README)
EXIT_CODES = {0: "done", 1: "a solve or fit that failed (or a result written but not called good: "
              "an inadmissible fit, a dataset check with problems)",
              2: "bad input: a file, option or value to fix (one line on stderr names it)"}


class _HelpFormatter(argparse.RawDescriptionHelpFormatter):
    """Help text is prose: a '%' in it is a percent sign ("90 % band"), unless the text uses
    argparse's own ``%(default)s`` expansions."""

    def _expand_help(self, action):
        text = self._get_help_string(action)
        return super()._expand_help(action) if "%(" in text else text


class _Parser(argparse.ArgumentParser):
    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", _HelpFormatter)
        super().__init__(*args, **kwargs)
        # values that start with a minus and a digit are values ('--slip-angle -12:12:2',
        # '--sa -4deg'), not options: argparse alone takes only plain negative numbers
        self._negative_number_matcher = re.compile(r"^-\.?\d")

    def error(self, message):  # one line and exit 2, as for every other bad input
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser(commands=None) -> argparse.ArgumentParser:
    """The parser with the full subparsers of ``commands`` (names; None: every command) and the
    others as their index line."""
    parser = _Parser(prog="workbench", description=__doc__.splitlines()[0],
                     epilog="exit codes:\n" + "\n".join(f"  {k}  {v}" for k, v in EXIT_CODES.items()))
    parser.add_argument("--version", action="version", version=f"workbench {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name, help_text in COMMANDS.items():
        if commands is None or name in commands:
            importlib.import_module(f"workbench.commands.{name}").register(sub)
        else:
            sub.add_parser(name, help=help_text)
    return parser


def _command_of(argv: list[str]) -> str | None:
    """The command an argument list names: its first argument that is not an option."""
    return next((a for a in argv if not a.startswith("-")), None)


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser({_command_of(argv)})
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
