"""Readers: one per instrument or file format, each returning a typed record in SI.

Formats register themselves here (meshio's habit): ``READERS[format] = (module, function)``.
A reader is ``read(path, dataset=None) -> record``; ``dataset`` is the
:class:`~workbench.catalogue.datasets.Dataset` the file belongs to, whose ``dataset.toml`` may
supply units and specimen geometry the file lacks. Readers parse and convert units; they fit nothing.
"""

from __future__ import annotations

import importlib
from typing import Callable

from ..errors import InputError

#: format name used in dataset.toml -> (module under workbench.io, function name)
READERS: dict[str, tuple[str, str]] = {
    "tensile": ("tensile", "read_tensile"),
    "ttc": ("ttc", "read_ttc"),
    "load-deflection": ("loaddeflection", "read_load_deflection"),
    "dic-export": ("dicexport", "read_dic_export"),
}


def reader_for(fmt: str) -> Callable:
    """The reader function of a format name; InputError for an unknown one."""
    if fmt not in READERS:
        raise InputError(f"unknown file format '{fmt}' (known: {', '.join(sorted(READERS))})")
    module, func = READERS[fmt]
    try:
        mod = importlib.import_module(f"workbench.io.{module}")
    except ModuleNotFoundError as exc:
        if exc.name == f"workbench.io.{module}":
            raise InputError(f"reader for format '{fmt}' is not built in this version") from None
        raise
    return getattr(mod, func)
