"""Flat-track files to curves and a Magic Formula fit in one call (for the CLI and reports).

``analyse_files(paths)`` reads each run, segments it, bins its curves and, when asked, fits the
Magic Formula to the pure-slip direction-averaged curves (cornering; drive/brake at SA = 0 on the
SAE slip ratio). ``analyse_dataset(dataset)`` does the same for a catalogue dataset of format
"ttc" (its ``[test] axes`` and ``synthetic`` flag apply).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Sequence

from ..errors import InputError
from ..io.ttc import TTCRun, read_ttc
from .curves import SlipSweep
from .mf_fit import MFFit, fit_magic_formula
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


def run_curves(run: TTCRun) -> RunCurves:
    """Segment ``run``; its curves on the machine's slip; its pure-slip mean curves for a fit."""
    seg = segment_run(run)
    curves = all_curves(run, seg)
    if seg.test == "drive-brake":
        fit_src = all_curves(run, seg, slip="sx_sae") if "sx_sae" in run.channels else []
    else:
        fit_src = curves
    fit_curves = tuple(d["mean"] for c, d in fit_src if "mean" in d and abs(c.slip_angle_deg) < 0.5)
    return RunCurves(run=run, segmentation=seg, curves=tuple(curves), fit_curves=fit_curves)


def analyse_files(paths: Sequence[str | Path], fit: bool = True, dataset=None,
                  file_axes: str | None = None, **fit_kw) -> FlatTrack:
    """Curves of every file and (``fit=True``) one MF fit to all their pure-slip mean curves."""
    runs = tuple(run_curves(read_ttc(p, dataset, file_axes=file_axes)) for p in paths)
    if not fit:
        return FlatTrack(runs=runs)
    curves = [c for r in runs for c in r.fit_curves]
    if not curves:
        raise InputError("no pure-slip condition with both sweep directions to fit: "
                         + ", ".join(str(p) for p in paths))
    return FlatTrack(runs=runs, fit=fit_magic_formula(curves, **fit_kw))


def analyse_dataset(dataset, fit: bool = True, **fit_kw) -> FlatTrack:
    """:func:`analyse_files` over the files of a catalogue dataset of format "ttc"."""
    paths = [dataset.path(f) for f in dataset.files if f.attributes.get("format", dataset.format) == "ttc"]
    if not paths:
        raise InputError(f"dataset '{dataset.id}' has no files of format 'ttc'")
    return analyse_files(paths, fit=fit, dataset=dataset, **fit_kw)
