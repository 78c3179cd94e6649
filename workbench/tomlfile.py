"""Reading the workbench's TOML files (dataset.toml, material cards, model definitions) with
one-line errors naming the file and the key.

    data = read_toml(path)
    head = table(data, "coupon", path)
    n = value(head, "n_steps", int, path, "coupon", default=8, positive=True)

Every fault reads ``path: [table] key: what was expected, what was found``.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path
from typing import Any

from .errors import InputError
from .textfile import read_text

#: Python type -> the TOML words a user knows
_TYPE_NAMES = {str: "a string", int: "an integer", float: "a number", bool: "true or false",
               dict: "a table", list: "an array"}


def read_toml(path: str | Path, missing: str = "file not found") -> dict:
    """The parsed TOML of ``path``; InputError ``path: <missing>``, ``path: not valid TOML``, or
    any reason :func:`read_text` gives."""
    path = Path(path)
    text = read_text(path, "TOML file", missing)
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"not valid TOML ({exc})", path=path) from None


def table(data: dict, name: str, path: str | Path, required: bool = False) -> dict:
    """The sub-table ``[name]`` of ``data`` ({} when absent and not required)."""
    if name not in data:
        if required:
            raise InputError(f"no [{name}] table", path=path)
        return {}
    got = data[name]
    if not isinstance(got, dict):
        raise InputError(f"'{name}' must be a table [{name}], found {_found(got)}", path=path)
    return got


def value(section: dict, key: str, kind: type | tuple[type, ...], path: str | Path,
          where: str = "", default: Any = ..., positive: bool = False) -> Any:
    """``section[key]`` checked to be of ``kind`` (``float`` also takes an integer and must be
    finite; ``positive`` asks > 0); ``default`` when absent, else absent is an error.
    ``where`` is the table's name (``coupon``), or a label of its own (``[[files]] entry 2``)."""
    head = where if where.startswith("[") else f"[{where}]" if where else ""
    label = f"{head} {key}".strip()
    if key not in section:
        if default is ...:
            raise InputError(f"{head} lacks '{key}'" if head else f"'{key}' is missing", path=path)
        return default
    got = section[key]
    kinds = kind if isinstance(kind, tuple) else (kind,)
    ok = any(_is(got, k) for k in kinds)
    if not ok:
        expected = " or ".join(_TYPE_NAMES.get(k, k.__name__) for k in kinds)
        raise InputError(f"{label} must be {expected}, found {_found(got)}", path=path)
    if isinstance(got, (int, float)) and not isinstance(got, bool):
        if not math.isfinite(got):
            raise InputError(f"{label} must be a finite number, found {got}", path=path)
        if positive and not got > 0:
            raise InputError(f"{label} must be positive, found {got}", path=path)
        if float in kinds and int not in kinds:
            return float(got)
    return got


def _is(got: Any, kind: type) -> bool:
    if kind is float:
        return isinstance(got, (int, float)) and not isinstance(got, bool)
    if kind is int:
        return isinstance(got, int) and not isinstance(got, bool)
    return isinstance(got, kind)


def _found(got: Any) -> str:
    for k in (bool, int, float, str, dict, list):
        if isinstance(got, k):
            return f"{_TYPE_NAMES[k]} ({got!r})" if k not in (dict, list) else _TYPE_NAMES[k]
    return type(got).__name__
