"""DIC fields as CSV: the workbench's ``FIELDS.csv`` and exports of commercial DIC software.

One header line, then one row per point, comma separated. Column names (case and spaces
ignored) are ``x``, ``y`` (reference position), ``u``, ``v`` (displacement), each with a unit:
a suffix ``_px`` (pixels), ``_mm``, ``_m``, ``_in`` (any length of :mod:`workbench.units`), or
``x [mm]`` / ``x (mm)``; a bare ``x`` takes ``length_unit`` from the dataset's ``[columns]``.
Then ``exx``, ``eyy``, ``exy`` (dimensionless tensor components, Green-Lagrange unless
``[columns] strain_measure`` says ``engineering`` or ``log``) and optionally ``corr`` (ZNCC).
An empty or ``NaN`` displacement marks a failed point. The workbench writes
``x_px, y_px, u_px, v_px, exx, eyy, exy, corr`` and, given a scale, ``x_mm, y_mm, u_mm, v_mm``.
"""

from __future__ import annotations

import dataclasses
import math
import re
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..records import Provenance, Record, sha256_file, write_atomic
from ..textfile import read_text
from ..units import to_si

FIELD_COLUMNS = ("x_px", "y_px", "u_px", "v_px", "exx", "eyy", "exy", "corr")
MM_COLUMNS = ("x_mm", "y_mm", "u_mm", "v_mm")
STRAIN_MEASURES = ("green-lagrange", "engineering", "log")


@dataclasses.dataclass(frozen=True)
class DICField(Record):
    """Displacement and strain at points of a specimen surface, from DIC (ours or a lab's).

    Positions and displacements in pixels (``*_px``, reference image, y down) and/or metres
    (``*_m``); ``scale_m_per_px`` links them when both are known. ``exx, eyy, exy`` are
    dimensionless tensor components of ``strain_measure``; ``corr`` the ZNCC per point (NaN if
    the source gave none). A failed point has NaN displacement and strain. ``grid_shape``
    (rows, cols) when the points form a row-major regular grid.
    """

    exx: np.ndarray
    eyy: np.ndarray
    exy: np.ndarray
    corr: np.ndarray
    x_px: np.ndarray | None = None
    y_px: np.ndarray | None = None
    u_px: np.ndarray | None = None
    v_px: np.ndarray | None = None
    x_m: np.ndarray | None = None
    y_m: np.ndarray | None = None
    u_m: np.ndarray | None = None
    v_m: np.ndarray | None = None
    scale_m_per_px: float | None = None
    grid_shape: tuple[int, int] | None = None
    strain_measure: str = "green-lagrange"
    label: str = ""
    provenance: Provenance = dataclasses.field(default_factory=Provenance)

    def __post_init__(self):
        if self.strain_measure not in STRAIN_MEASURES:
            raise InputError(f"unknown strain measure '{self.strain_measure}' "
                             f"(known: {', '.join(STRAIN_MEASURES)})")
        if self.x_px is None and self.x_m is None:
            raise InputError("a DIC field needs positions in pixels or in metres")

    @property
    def size(self) -> int:
        return len(self.exx)

    @property
    def failed(self) -> np.ndarray:
        u = self.u_px if self.u_px is not None else self.u_m
        v = self.v_px if self.v_px is not None else self.v_m
        return ~(np.isfinite(u) & np.isfinite(v))

    def with_scale(self, scale_m_per_px: float) -> "DICField":
        """The same field with metre positions and displacements from a scale (m per px)."""
        if self.x_px is None:
            raise InputError("field has no pixel positions to scale")
        if not (scale_m_per_px > 0 and math.isfinite(scale_m_per_px)):
            raise InputError(f"scale must be a positive length per pixel, got {scale_m_per_px}")
        s = float(scale_m_per_px)
        return dataclasses.replace(self, x_m=self.x_px * s, y_m=self.y_px * s, u_m=self.u_px * s,
                                   v_m=self.v_px * s, scale_m_per_px=s)

    def metres(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(x_m, y_m, u_m, v_m); a one-line error when the field has no scale."""
        if self.x_m is None:
            raise InputError("DIC field has no physical scale: give --scale LENGTH_PER_PX "
                             "(e.g. '0.05 mm', from a known length or the camera metadata)")
        return self.x_m, self.y_m, self.u_m, self.v_m


def write_fields_csv(field: DICField, path: str | Path) -> Path:
    """Write ``FIELDS.csv`` (see the module docstring); failed points as NaN, corr kept."""
    if field.x_px is None:
        raise InputError("FIELDS.csv needs pixel positions; this field has only metres")
    cols = {name: getattr(field, name) for name in FIELD_COLUMNS}
    if field.x_m is not None:
        cols.update({f"{q}_mm": getattr(field, f"{q}_m") * 1e3 for q in ("x", "y", "u", "v")})
    names = list(cols)
    table = np.column_stack([np.asarray(cols[n], dtype=float) for n in names])
    lines = [",".join(names)]
    lines += [",".join("NaN" if not math.isfinite(v) else f"{v:.9g}" for v in row) for row in table]
    return write_atomic(path, "\n".join(lines) + "\n")


_UNIT_FORMS = (re.compile(r"^(?P<q>[a-z]+)\s*[\[(]\s*(?P<u>[^\])]+?)\s*[\])]$"),
               re.compile(r"^(?P<q>[a-z]+)_(?P<u>.+)$"))


def _split(name: str) -> tuple[str, str | None]:
    """``"x_mm" -> ("x", "mm")``, ``"X [mm]" -> ("x", "mm")``, ``"exx" -> ("exx", None)``."""
    text = name.strip().lower()
    for form in _UNIT_FORMS:
        m = form.match(text)
        if m and m.group("q") in ("x", "y", "u", "v"):
            return m.group("q"), m.group("u")
    return text, None


def _length_factor(unit: str, path: Path, column: str) -> float | None:
    """Metres per unit, or None for pixels; InputError for anything else."""
    if unit in ("px", "pixel", "pixels"):
        return None
    try:
        return float(to_si(1.0, unit, "length"))
    except InputError:
        raise InputError(f"column '{column}' has unit '{unit}', expected px or a length "
                         "(mm, m, in)", path=path, line=1) from None


def read_dic_export(path: str | Path, dataset=None) -> DICField:
    """Read a DIC export or ``FIELDS.csv`` -> :class:`DICField` (metres where units say so)."""
    path = Path(path)
    columns = getattr(dataset, "columns", {}) or {}
    text = read_text(path, "DIC field CSV file")
    lines = [(n, ln) for n, ln in enumerate(text.splitlines(), start=1) if ln.strip()]
    if len(lines) < 2:
        raise InputError("no data rows (expected a header line and one row per point)", path=path)
    header = [h.strip() for h in lines[0][1].split(",")]
    data = np.full((len(lines) - 1, len(header)), np.nan)
    for r, (n, ln) in enumerate(lines[1:]):
        cells = ln.split(",")
        if len(cells) != len(header):
            raise InputError(f"{len(cells)} values, header has {len(header)}", path=path, line=n)
        for c, cell in enumerate(cells):
            cell = cell.strip()
            if cell == "" or cell.lower() == "nan":
                continue
            try:
                data[r, c] = float(cell)
            except ValueError:
                raise InputError(f"column '{header[c]}' has '{cell}', expected a number",
                                 path=path, line=n) from None
            if not math.isfinite(data[r, c]):  # NaN marks a failed point; infinity is no value
                raise InputError(f"column '{header[c]}' has '{cell}', expected a finite number "
                                 "(or NaN/empty for a failed point)", path=path, line=n)
    found: dict[tuple[str, str | None], int] = {}
    for c, h in enumerate(header):
        q, unit = _split(h)
        if unit is None and q in ("x", "y", "u", "v"):
            unit = columns.get("length_unit")
            if unit is None:
                raise InputError(f"column '{h}' has no unit: name it {q}_px or {q}_mm, or set "
                                 "[columns] length_unit in dataset.toml", path=path, line=1)
        key = (q, None if unit is None else unit.strip())
        if key in found:
            raise InputError(f"two '{h}' columns (columns {found[key] + 1} and {c + 1}; keep one)",
                             path=path, line=1)
        found[key] = c
    for q in ("exx", "eyy", "exy"):
        if (q, None) not in found:
            raise InputError(f"missing column '{q}' (have {', '.join(header)})", path=path, line=1)
    pixel, metric = {}, {}
    for (q, unit), c in found.items():
        if q not in ("x", "y", "u", "v"):
            continue
        factor = _length_factor(unit, path, header[c])
        if factor is None:
            pixel[q] = data[:, c]
        else:
            metric[q] = data[:, c] * factor
    for group, name in ((pixel, "px"), (metric, "length")):
        if group and set(group) != {"x", "y", "u", "v"}:
            missing = sorted({"x", "y", "u", "v"} - set(group))
            raise InputError(f"{name} columns lack {', '.join(missing)}", path=path, line=1)
    if not pixel and not metric:
        raise InputError("no position/displacement columns x, y, u, v", path=path, line=1)
    for q in ("x", "y"):
        g = pixel.get(q, metric.get(q))
        if not np.isfinite(g).all():
            raise InputError(f"position column '{q}' has empty cells", path=path)
    scale = None
    if pixel and metric:
        ratio = metric["x"] / np.where(pixel["x"] != 0, pixel["x"], np.nan)
        ratio = ratio[np.isfinite(ratio)]
        if ratio.size:
            scale = float(np.median(ratio))
            if np.abs(ratio - scale).max() > 1e-6 * scale:
                raise InputError("pixel and length positions are not related by one scale",
                                 path=path)
    measure = str(columns.get("strain_measure", "green-lagrange"))
    corr = data[:, found[("corr", None)]] if ("corr", None) in found else np.full(len(data), np.nan)
    outside = np.flatnonzero(np.abs(np.nan_to_num(corr)) > 1 + 1e-9)
    if outside.size:   # a ZNCC is a correlation coefficient: -1..1
        n = lines[1 + int(outside[0])][0]
        raise InputError(f"column 'corr' has {corr[outside[0]]:g}, a ZNCC must be within -1..1",
                         path=path, line=n)
    strain = {q: data[:, found[(q, None)]] for q in ("exx", "eyy", "exy")}
    grid = _grid_shape(pixel.get("x", metric.get("x")), pixel.get("y", metric.get("y")))
    provenance = (dataset.provenance(file=path.name) if dataset is not None
                  else Provenance(inputs={str(path): sha256_file(path)}))
    return DICField(exx=strain["exx"], eyy=strain["eyy"], exy=strain["exy"], corr=corr,
                    x_px=pixel.get("x"), y_px=pixel.get("y"), u_px=pixel.get("u"),
                    v_px=pixel.get("v"), x_m=metric.get("x"), y_m=metric.get("y"),
                    u_m=metric.get("u"), v_m=metric.get("v"), scale_m_per_px=scale,
                    grid_shape=grid, strain_measure=measure, label=path.stem,
                    provenance=provenance)


def _grid_shape(x: np.ndarray, y: np.ndarray) -> tuple[int, int] | None:
    """(rows, cols) if the points are a full row-major grid, else None."""
    xs, ys = np.unique(x), np.unique(y)
    if xs.size * ys.size != x.size:
        return None
    yy, xx = np.meshgrid(ys, xs, indexing="ij")
    if np.array_equal(xx.ravel(), x) and np.array_equal(yy.ravel(), y):
        return (int(ys.size), int(xs.size))
    return None
