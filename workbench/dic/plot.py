"""Contour overlays of DIC fields on the reference image (PNG), as in the study's figs 4.18-4.22.

Quantities: ``u``, ``v`` (px, or mm with ``in_mm``), ``exx``, ``eyy``, ``exy``, ``e1``, ``e2``
(principal strains), ``corr``. Failed points are left blank (transparent), so the image shows
through where the correlation could not follow the speckle.
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..io.dicexport import DICField
from ..records import write_atomic
from .compare import FieldComparison
from .strain import principal

QUANTITIES = ("u", "v", "exx", "eyy", "exy", "e1", "e2", "corr")


def field_values(field: DICField, quantity: str, in_mm: bool = False) -> tuple[np.ndarray, str]:
    """Values of a quantity at the field's points and their axis label."""
    if quantity in ("u", "v"):
        if in_mm:
            return field.metres()[2 if quantity == "u" else 3] * 1e3, f"{quantity} (mm)"
        if field.u_px is None:
            raise InputError("field has no pixel displacements: plot it with mm")
        return getattr(field, f"{quantity}_px"), f"{quantity} (px)"
    if quantity in ("exx", "eyy", "exy"):
        return getattr(field, quantity), f"{quantity} ({field.strain_measure})"
    if quantity in ("e1", "e2"):
        e1, e2, _ = principal(field.exx, field.eyy, field.exy)
        return (e1 if quantity == "e1" else e2), f"{quantity} principal ({field.strain_measure})"
    if quantity == "corr":
        return field.corr, "ZNCC"
    raise InputError(f"unknown quantity '{quantity}' (known: {', '.join(QUANTITIES)})")


def plot_field(field: DICField, quantity: str, path: str | Path, image: np.ndarray | None = None,
               in_mm: bool = False, title: str | None = None, alpha: float = 0.65) -> Path:
    """Filled contours of one quantity over the reference image; writes a PNG."""
    import matplotlib  # heavy (about 1 s): only when a figure is drawn

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    values, label = field_values(field, quantity, in_mm)
    if in_mm:
        x, y, _, _ = field.metres()
        x, y, unit = x * 1e3, y * 1e3, "mm"
        factor = (field.scale_m_per_px or np.nan) * 1e3
    else:
        if field.x_px is None:
            raise InputError("field has only metric positions: plot it with mm")
        x, y, unit, factor = field.x_px, field.y_px, "px", 1.0
    fig, ax = plt.subplots(figsize=(6.4, 5.2), dpi=110)
    if image is not None:
        if not np.isfinite(factor):
            raise InputError("an image underlay in mm needs a field with a pixel scale")
        h, w = np.shape(image)
        ax.imshow(image, cmap="gray", extent=(-0.5 * factor, (w - 0.5) * factor,
                                              (h - 0.5) * factor, -0.5 * factor))
    finite = np.isfinite(values)
    if finite.sum() < 3:
        raise InputError(f"no {quantity} values to plot: every point failed")
    lo, hi = np.percentile(values[finite], [1, 99])
    levels = np.linspace(lo, hi if hi > lo else lo + 1e-12, 21)
    if field.grid_shape is not None:
        shape = field.grid_shape
        cs = ax.contourf(x.reshape(shape), y.reshape(shape), np.ma.masked_invalid(
            values.reshape(shape)), levels=levels, cmap="jet", alpha=alpha, extend="both")
    else:
        cs = ax.tricontourf(x[finite], y[finite], values[finite], levels=levels, cmap="jet",
                            alpha=alpha, extend="both")
    fig.colorbar(cs, ax=ax, label=label)
    if image is None:
        ax.invert_yaxis()
    ax.set_aspect("equal")
    ax.set_xlabel(f"x ({unit})")
    ax.set_ylabel(f"y ({unit})")
    ax.set_title(title or f"{field.label} {quantity}".strip())
    return save_figure(fig, path)


def plot_comparison(comparison: FieldComparison, quantity: str, path: str | Path) -> Path:
    """DIC, FE and DIC - FE maps of one quantity side by side (FE frame, mm); writes a PNG."""
    import matplotlib  # heavy (about 1 s): only when a figure is drawn

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if quantity not in comparison.dic:
        raise InputError(f"comparison has no '{quantity}' (has {', '.join(comparison.dic)})")
    x, y = comparison.x_m * 1e3, comparison.y_m * 1e3
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.6), dpi=110)
    panels = (("DIC", comparison.dic[quantity]), ("FE", comparison.fe[quantity]),
              ("DIC - FE", comparison.difference[quantity]))
    both = np.concatenate([p[1][np.isfinite(p[1])] for p in panels[:2]])
    if both.size < 3:
        raise InputError(f"no {quantity} values where DIC and FE overlap")
    shared = np.linspace(*np.percentile(both, [1, 99]), 21)
    for ax, (name, vals) in zip(axes, panels):
        ok = np.isfinite(vals)
        if ok.sum() < 3:
            ax.set_title(f"{name}: no data")
            continue
        levels = shared if name != "DIC - FE" else 21
        cs = ax.tricontourf(x[ok], y[ok], vals[ok], levels=levels, cmap="jet")
        bar = fig.colorbar(cs, ax=ax, orientation="horizontal", pad=0.25)
        bar.ax.locator_params(nbins=5)
        ax.set_aspect("equal")
        ax.set_title(f"{name} {quantity}")
        ax.set_xlabel("x (mm)")
    axes[0].set_ylabel("y (mm)")
    return save_figure(fig, path)


def save_figure(fig, path) -> Path:
    import matplotlib.pyplot as plt  # heavy (about 1 s): only when a figure is drawn

    buffer = io.BytesIO()
    fig.tight_layout()
    fig.savefig(buffer, format="png")
    plt.close(fig)
    return write_atomic(Path(path), buffer.getvalue())
