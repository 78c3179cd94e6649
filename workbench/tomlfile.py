"""Reading the workbench's TOML files (dataset.toml, material cards, model definitions) with
one-line errors naming the file."""

from __future__ import annotations

import tomllib
from pathlib import Path

from .errors import InputError


def read_toml(path: str | Path, missing: str = "file not found") -> dict:
    """The parsed TOML of ``path``; InputError ``path: <missing>`` or ``path: not valid TOML``."""
    path = Path(path)
    try:
        return tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise InputError(missing, path=path) from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"not valid TOML ({exc})", path=path) from None
