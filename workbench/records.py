"""Records: frozen dataclasses passed between stages, with JSON round trip and provenance.

Every stage returns a record and takes records; nothing reaches back into an earlier stage's
files. ``to_json()`` gives plain JSON (numpy arrays as lists, DataFrames as column dicts, SI
values); ``from_json()`` rebuilds the record from the dataclass's type hints. ``Provenance`` holds
what a result came from: SHA-256 of each input file, the parameters, the workbench version. Its
``key()`` is a hash of exactly those, so a result can be cached by its inputs.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import types
import typing
from pathlib import Path
from typing import Any, ClassVar, TypeVar

import numpy as np
import pandas as pd

from . import __version__
from .errors import InputError

R = TypeVar("R", bound="Record")


def sha256_file(path: str | Path) -> str:
    """SHA-256 of a file's bytes, hex."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def to_plain(value: Any) -> Any:
    """JSON-ready copy of ``value``: records, arrays, DataFrames, tuples, numpy scalars."""
    if isinstance(value, Record):
        return value.to_dict()
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: to_plain(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, np.ndarray):
        return to_plain(value.tolist())
    if isinstance(value, (np.floating, float)):
        v = float(value)
        return v if np.isfinite(v) else None
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    if isinstance(value, dict):
        return {str(k): to_plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_plain(v) for v in value]
    if isinstance(value, Path):
        return str(value)
    if type(value).__name__ == "DataFrame":  # pandas, imported lazily
        return {str(c): to_plain(value[c].to_numpy()) for c in value.columns}
    return value


def _from_plain(value: Any, hint: Any) -> Any:
    """Inverse of :func:`to_plain` guided by a type hint."""
    if value is None:
        return None
    origin = typing.get_origin(hint)
    args = typing.get_args(hint)
    if origin in (typing.Union, types.UnionType):
        non_none = [a for a in args if a is not type(None)]
        return _from_plain(value, non_none[0]) if len(non_none) == 1 else value
    if hint is np.ndarray or origin is np.ndarray:
        return np.asarray([np.nan if v is None else v for v in value] if isinstance(value, list)
                          and value and not isinstance(value[0], list) else value, dtype=float)
    if isinstance(hint, type) and issubclass(hint, Record):
        return hint.from_dict(value)
    if isinstance(hint, type) and dataclasses.is_dataclass(hint):
        hints = typing.get_type_hints(hint)
        return hint(**{k: _from_plain(v, hints.get(k, Any)) for k, v in value.items()})
    if getattr(hint, "__name__", "") == "DataFrame":
        return pd.DataFrame({k: np.asarray(v) for k, v in value.items()})
    if origin is dict:
        vh = args[1] if len(args) == 2 else Any
        return {k: _from_plain(v, vh) for k, v in value.items()}
    if origin is tuple:
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_from_plain(v, args[0]) for v in value)
        if args:
            return tuple(_from_plain(v, a) for v, a in zip(value, args))
        return tuple(value)
    if origin is list:
        return [_from_plain(v, args[0] if args else Any) for v in value]
    if hint is float:
        return float("nan") if value is None else float(value)
    return value


class Record:
    """Mixin for frozen dataclasses: ``to_dict``/``to_json`` and ``from_dict``/``from_json``."""

    kind: ClassVar[str] = ""

    def to_dict(self) -> dict:
        out = {f.name: to_plain(getattr(self, f.name)) for f in dataclasses.fields(self)
               if f.metadata.get("json", True)}
        return out

    def to_json(self, indent: int | None = 2) -> str:
        return json.dumps(self.to_dict(), indent=indent, allow_nan=False)

    @classmethod
    def from_dict(cls: type[R], data: dict) -> R:
        hints = typing.get_type_hints(cls)
        names = {f.name for f in dataclasses.fields(cls) if f.init}
        return cls(**{k: _from_plain(v, hints[k]) for k, v in data.items() if k in names})

    @classmethod
    def from_json(cls: type[R], text: str) -> R:
        return cls.from_dict(json.loads(text))


@dataclasses.dataclass(frozen=True)
class Provenance(Record):
    """Where a result came from.

    ``inputs`` maps an input's name (path or dataset id) to the SHA-256 of its bytes;
    ``parameters`` are the options that shaped the result (SI values).
    """

    inputs: dict[str, str] = dataclasses.field(default_factory=dict)
    parameters: dict[str, Any] = dataclasses.field(default_factory=dict)
    workbench_version: str = __version__
    synthetic: bool = False

    @classmethod
    def of_files(cls, paths, parameters: dict | None = None, synthetic: bool = False) -> "Provenance":
        return cls(inputs={str(p): sha256_file(p) for p in paths}, parameters=dict(parameters or {}),
                   synthetic=synthetic)

    def merged(self, *others: "Provenance", **parameters) -> "Provenance":
        """Provenance of a result computed from several upstream results."""
        inputs = dict(self.inputs)
        params = dict(self.parameters)
        synthetic = self.synthetic
        for o in others:
            inputs.update(o.inputs)
            params.update(o.parameters)
            synthetic = synthetic or o.synthetic
        params.update(parameters)
        return Provenance(inputs=inputs, parameters=params, synthetic=synthetic)

    def key(self) -> str:
        """Cache key: SHA-256 of inputs, parameters and version (stable JSON)."""
        text = json.dumps(to_plain(self.to_dict()), sort_keys=True, allow_nan=False)
        return hashlib.sha256(text.encode()).hexdigest()


def check_output_path(path: str | Path, folder: bool = False) -> Path:
    """``path`` as a Path if a file (``folder``: a folder of files) can be written there (its
    parent may not exist yet); an InputError naming it if it is a folder (``folder``: a file)
    or lies under an existing file. Commands call it before their work, so a bad ``--out``
    costs nothing and leaves nothing."""
    path = Path(path)
    if not folder and path.is_dir():
        raise InputError("is a folder, expected an output file name", path=path)
    if folder and path.exists() and not path.is_dir():
        raise InputError("is a file, expected an output folder", path=path)
    blocker = next((p for p in path.parents if p.exists() and not p.is_dir()), None)
    if blocker is not None:
        raise InputError(f"cannot write here: '{blocker}' is a file, not a folder", path=path)
    return path


def write_atomic(path: str | Path, text: str | bytes) -> Path:
    """Write to a temporary name beside ``path`` and rename: never a half-written result, and
    no temporary file left behind when the write fails. An output path that cannot be a file
    (a folder, or a path under an existing file) is a one-line InputError naming it."""
    path = check_output_path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp")
    try:
        if isinstance(text, bytes):
            tmp.write_bytes(text)
        else:
            tmp.write_text(text)
        tmp.replace(path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return path
