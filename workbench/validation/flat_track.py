"""Flat-track files to curves and a Magic Formula fit in one call (for the CLI and reports).

``analyse_files(paths)`` reads each run, segments it, bins its curves and, when asked, fits the
Magic Formula to the pure-slip direction-averaged curves (cornering; drive/brake at SA = 0 on the
SAE slip ratio). ``analyse_dataset(dataset)`` does the same for a catalogue dataset of format
"ttc" (its ``[test] axes`` and ``synthetic`` flag apply).

The ``.tir``'s UNLOADED_RADIUS (unless given) and VERTICAL_STIFFNESS come from the data: the
loaded radius RL against the load over all steady samples is a straight line
RL = R0 - Fz / kz (least squares, :func:`~workbench.metrics.vertical.loaded_radius_line`), so
R0 is its intercept and kz = -1 / slope.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Sequence

import numpy as np

from ..errors import InputError
from ..io.ttc import TTCRun, read_ttc
from ..metrics.curves import SlipSweep
from ..metrics.vertical import loaded_radius_line
from .compare import Comparison, compare
from .magic_formula import MFParameters
from .mf_fit import MFFit, fit_magic_formula, model_curve
from .segment import Condition, Segmentation, all_curves, segment_run


@dataclasses.dataclass(frozen=True)
class RunCurves:
    """One run with its segmentation and, per condition, its up/down/mean/study curves."""

    run: TTCRun
    segmentation: Segmentation
    curves: tuple[tuple[Condition, dict[str, SlipSweep]], ...]
    fit_curves: tuple[SlipSweep, ...]   # pure-slip mean curves on the MF's slip (sx_sae)

    def as_tuple(self):
        """(run, segmentation, curves): what :func:`workbench.report.ttc.ttc_section` takes."""
        return self.run, self.segmentation, list(self.curves)


@dataclasses.dataclass(frozen=True)
class FlatTrack:
    runs: tuple[RunCurves, ...]
    fit: MFFit | None = None
    comparisons: tuple[tuple[Comparison, ...], ...] = ()   # per run: MF vs the study's curve
    unloaded_radius_m: float = float("nan")          # from RL vs load (or as given)
    vertical_stiffness_N_per_m: float = float("nan")


def mf_comparisons(curves, params: MFParameters) -> tuple[Comparison, ...]:
    """Table 6.4 metrics of the Magic Formula against the study's single curve of every condition
    (``curves``: :func:`~workbench.validation.segment.all_curves` output)."""
    return tuple(compare(model_curve(params, d["study"], sx_per_sr=c.sx_per_sr), d["study"])
                 for c, d in curves if "study" in d)


def vertical_line(runs: Sequence[RunCurves]) -> tuple[float, float]:
    """(R0, kz) of :func:`~workbench.metrics.vertical.loaded_radius_line` through every steady
    sample of ``runs`` (their RL channel); an error when the runs hold one load or RL grows
    with the load."""
    load = np.concatenate([r.run.load_N[r.segmentation.sample_condition >= 0] for r in runs])
    rl = np.concatenate([r.run["loaded_radius_m"][r.segmentation.sample_condition >= 0] for r in runs])
    if load.size < 3 or np.ptp(load) < 0.1 * np.max(load):
        raise InputError("the runs hold one load only: give the unloaded radius (--unloaded-radius)")
    r0, kz = loaded_radius_line(load, rl)
    if not 0 < kz < np.inf:
        raise InputError(f"loaded radius grows with load (slope {-1.0 / kz:.3g} m/N): the RL channel "
                         "cannot give the unloaded radius; give it (--unloaded-radius)")
    return r0, kz


def run_curves(run: TTCRun, **segment_kw) -> RunCurves:
    """Segment ``run`` (``segment_kw`` to :func:`segment_run`); its curves on the machine's slip;
    its pure-slip mean curves for a fit."""
    seg = segment_run(run, **segment_kw)
    curves = all_curves(run, seg)
    if seg.test == "drive-brake":
        fit_src = all_curves(run, seg, slip="sx_sae") if "sx_sae" in run.channels else []
    else:
        fit_src = curves
    fit_curves = tuple(d["mean"] for c, d in fit_src if "mean" in d and abs(c.slip_angle_deg) < 0.5)
    return RunCurves(run=run, segmentation=seg, curves=tuple(curves), fit_curves=fit_curves)


def analyse_files(paths: Sequence[str | Path], fit: bool = True, dataset=None,
                  file_axes: str | None = None, segment_kw: dict | None = None, **fit_kw) -> FlatTrack:
    """Curves of every file and (``fit=True``) one MF fit to all their pure-slip mean curves."""
    runs = tuple(run_curves(read_ttc(p, dataset, file_axes=file_axes), **(segment_kw or {}))
                 for p in paths)
    if not fit:
        return FlatTrack(runs=runs)
    curves = [c for r in runs for c in r.fit_curves]
    if not curves:
        raise InputError("no pure-slip condition with both sweep directions to fit: "
                         + ", ".join(str(p) for p in paths))
    given = fit_kw.get("unloaded_radius_m")
    try:
        r0, kz = vertical_line(runs)
    except InputError:
        if given is None:
            raise
        r0, kz = float("nan"), float("nan")
    r0 = r0 if given is None else given
    fit_kw["unloaded_radius_m"] = r0
    result = fit_magic_formula(curves, **fit_kw)
    if np.isfinite(kz):   # measured: into [VERTICAL] of the .tir
        sections = {**result.parameters.sections,
                    "VERTICAL": {**result.parameters.sections.get("VERTICAL", {}), "VERTICAL_STIFFNESS": kz}}
        result = dataclasses.replace(result, parameters=dataclasses.replace(result.parameters, sections=sections))
    comps = tuple(mf_comparisons(r.curves, result.parameters) for r in runs)
    return FlatTrack(runs=runs, fit=result, comparisons=comps, unloaded_radius_m=r0,
                     vertical_stiffness_N_per_m=kz)


def analyse_dataset(dataset, fit: bool = True, **fit_kw) -> FlatTrack:
    """:func:`analyse_files` over the files of a catalogue dataset of format "ttc"."""
    paths = [dataset.path(f) for f in dataset.files if f.attributes.get("format", dataset.format) == "ttc"]
    if not paths:
        raise InputError(f"dataset '{dataset.id}' has no files of format 'ttc'")
    return analyse_files(paths, fit=fit, dataset=dataset, **fit_kw)
