"""From an image pair to a :class:`~workbench.io.dicexport.DICField`: correlate, then strain.

``analyse_pair`` is the function the CLI and the pipeline call; ``field_from_correlation`` turns
any :class:`~workbench.dic.subsets.Correlation` (one frame of a sequence too) into the field
record, with Green-Lagrange strain from plane fits over ``strain_window`` grid points and, given
a scale, positions and displacements in metres.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..errors import InputError
from ..io.dicexport import DICField
from ..records import Provenance
from .correlate import correlate
from .strain import plane_fit_gradients, strain_tensor
from .subsets import Correlation, CorrelationSettings, make_grid


def scale_from_length(length_m: float, length_px: float) -> float:
    """Metres per pixel from a known length seen in the image (e.g. a gauge mark distance)."""
    if not (length_m > 0 and length_px > 0):
        raise InputError(f"known length ({length_m} m) and its pixels ({length_px}) must be > 0")
    return length_m / length_px


def field_from_correlation(corr: Correlation, strain_window: int = 15,
                           scale_m_per_px: float | None = None,
                           measure: str = "green-lagrange", label: str = "") -> DICField:
    """Strain by plane fits on the correlation grid; failed points NaN, their ZNCC kept."""
    grads = plane_fit_gradients(corr.u_px, corr.v_px, corr.settings.step_px, strain_window)
    exx, eyy, exy = strain_tensor(grads, measure)
    failed = np.asarray(corr.status) != 0

    def nan(a):
        return np.where(failed, np.nan, a).ravel()

    params = dict(corr.provenance.parameters, strain_window=strain_window, strain_measure=measure,
                  scale_m_per_px=scale_m_per_px)
    field = DICField(exx=nan(exx), eyy=nan(eyy), exy=nan(exy), corr=np.asarray(corr.corr).ravel(),
                     x_px=np.asarray(corr.x_px).ravel(), y_px=np.asarray(corr.y_px).ravel(),
                     u_px=nan(corr.u_px), v_px=nan(corr.v_px), grid_shape=tuple(corr.u_px.shape),
                     strain_measure=measure, label=label,
                     provenance=dataclasses.replace(corr.provenance, parameters=params))
    return field.with_scale(scale_m_per_px) if scale_m_per_px is not None else field


def analyse_pair(reference: np.ndarray, deformed: np.ndarray,
                 settings: CorrelationSettings = CorrelationSettings(), strain_window: int = 15,
                 roi_px: tuple[int, int, int, int] | None = None, mask: np.ndarray | None = None,
                 scale_m_per_px: float | None = None,
                 seeds_px: list[tuple[float, float]] | None = None,
                 provenance: Provenance | None = None,
                 progress: bool = False) -> tuple[Correlation, DICField]:
    """Correlate a pair on a subset grid and compute its strain field."""
    grid = make_grid(np.shape(reference), settings, roi_px, mask)
    prov = provenance or Provenance()
    prov = dataclasses.replace(prov, parameters=dict(prov.parameters, **settings.to_dict(),
                                                     roi_px=grid.roi_px))
    corr = correlate(reference, deformed, grid, settings, seeds_px=seeds_px, provenance=prov,
                     progress=progress)
    return corr, field_from_correlation(corr, strain_window, scale_m_per_px)


def field_from_truth(motion, width_px: int, height_px: int, step_px: int = 8) -> DICField:
    """The exact field of a synthetic affine motion on a grid (for ``truth.csv``)."""
    ys, xs = np.arange(0, height_px, step_px), np.arange(0, width_px, step_px)
    yy, xx = np.meshgrid(ys.astype(float), xs.astype(float), indexing="ij")
    u, v = motion.displacement(xx, yy)
    exx, eyy, exy = (np.full(xx.size, e) for e in motion.green_lagrange())
    return DICField(exx=exx, eyy=eyy, exy=exy, corr=np.full(xx.size, np.nan), x_px=xx.ravel(),
                    y_px=yy.ravel(), u_px=u.ravel(), v_px=v.ravel(), grid_shape=xx.shape,
                    label="synthetic truth", provenance=Provenance(synthetic=True))
