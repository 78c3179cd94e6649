"""User-facing errors: one line, naming the file, line or channel and what was expected.

The CLI prints ``str(error)`` and exits with the error's code, no traceback:

* 2: bad input (:class:`InputError`, :class:`NotBuiltError`: a file, option or value to fix);
* 1: a solve or fit that failed (:class:`SolverError`): the input was readable, the numerics
  did not converge; nothing that looks like a result is written;
* 0: done (a command may also return 1 for a result it wrote but does not call good, e.g. an
  inadmissible Magic Formula fit, and says so).

Anything else that escapes is a bug in the workbench and keeps its traceback (the CLI maps the
operating system's file errors to one line and code 2 as a last resort).
"""

from __future__ import annotations

from pathlib import Path


class WorkbenchError(Exception):
    """Base class of every error a user is meant to read and act on."""

    exit_code = 2


class InputError(WorkbenchError):
    """A bad input file, option or value.

    ``InputError("load column has text", path="a.csv", line=12)`` reads
    ``a.csv:12: load column has text``.
    """

    def __init__(self, message: str, path: str | Path | None = None, line: int | None = None,
                 channel: str | None = None):
        self.path = None if path is None else str(path)
        self.line = line
        self.channel = channel
        self.message = message
        where = self.path or ""
        if line is not None:
            where += f":{line}"
        if channel is not None:
            where += f" [{channel}]"
        super().__init__(f"{where}: {message}" if where else message)


class NotBuiltError(WorkbenchError):
    """A feature that is designed but not built yet: says so instead of returning something."""


class SolverError(WorkbenchError):
    """A solve that did not converge: says at which step, load and residual. No result is written."""

    exit_code = 1
