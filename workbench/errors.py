"""User-facing errors: one line, naming the file, line or channel and what was expected.

The CLI prints ``str(error)`` and exits with code 2; no traceback. Anything else that escapes is a
bug in the workbench and keeps its traceback.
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
