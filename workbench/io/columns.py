"""Plain CSV files whose column names carry their units: ``stretch``, ``nominal_stress_MPa``,
``extension_mm``, ``force_N``, ``time_s``, ``frequency_Hz``.

The unit is the longest trailing ``_unit`` suffix that :mod:`workbench.units` knows; a name
without one is dimensionless. Values are returned in SI, keyed by the quantity name.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import InputError
from ..textfile import read_text
from ..units import UNITS, canonical_unit, to_si


def split_unit(column: str) -> tuple[str, str | None]:
    """``"nominal_stress_MPa" -> ("nominal_stress", "MPa")``; ``"stretch" -> ("stretch", None)``."""
    parts = column.strip().split("_")
    for k in range(1, len(parts)):
        unit = "_".join(parts[k:])
        if canonical_unit(unit) in UNITS:
            return "_".join(parts[:k]), unit
    return column.strip(), None


def read_unit_columns(path: str | Path, required: dict[str, str]) -> dict[str, np.ndarray]:
    """Read a header-line CSV into SI arrays; ``required`` maps quantity -> dimension.

    Every required quantity must be present with a unit of that dimension ("1" for
    dimensionless), every value a finite number: otherwise a one-line InputError naming the file,
    the line and the column.
    """
    path = Path(path)
    lines = [ln for ln in read_text(path, "CSV file").splitlines() if ln.strip()]
    if len(lines) < 2:
        raise InputError("no data rows (expected a header line and numbers)", path=path)
    header = [h.strip() for h in lines[0].split(",")]
    names = {}
    for i, h in enumerate(header):
        q, unit = split_unit(h)
        if q in names:
            raise InputError(f"two '{q}' columns, '{header[names[q][0]]}' and '{h}' (keep one)",
                             path=path, line=1)
        names[q] = (i, unit)
    out = {}
    for q, dim in required.items():
        if q not in names:
            raise InputError(f"missing column '{q}' (have {', '.join(header)})", path=path, line=1)
        i, unit = names[q]
        if dim == "1" and unit is not None:
            raise InputError(f"column '{header[i]}' should be dimensionless", path=path, line=1)
        if dim != "1" and unit is None:
            raise InputError(f"column '{header[i]}' needs a unit suffix, e.g. {q}_MPa", path=path, line=1)
        values = []
        for n, ln in enumerate(lines[1:], start=2):
            cells = ln.split(",")
            try:
                v = float(cells[i])
            except (ValueError, IndexError):
                raise InputError(f"column '{header[i]}': expected a number, found "
                                 f"'{cells[i].strip() if i < len(cells) else ''}'", path=path, line=n) from None
            if not np.isfinite(v):
                raise InputError(f"column '{header[i]}': value is not finite", path=path, line=n)
            values.append(v)
        arr = np.asarray(values)
        if unit is None or dim == "1":
            out[q] = arr
        else:
            try:
                out[q] = to_si(arr, unit, dim)
            except InputError as exc:
                raise InputError(f"column '{header[i]}': {exc.message}", path=path, line=1) from None
    return out
