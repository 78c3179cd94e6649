"""Report section for flat-track data: table 6.4, figures in the style of figs. 6.8-6.11.

A Magic Formula compared with the very curves it was fitted to is a goodness of fit, not a
validation: the section and the table say "fit" then (:func:`is_goodness_of_fit`). Validation
is a model that was not fitted to the data (the FE tire) against the tests.

Renders records only (runs, segmentations, curves, comparisons, MF fits); computes nothing the
records do not hold. Synthetic inputs are labelled in the section heading and in every figure title.
"""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from ..validation.compare import summary_row
from . import Figure, Section, escape, html_table
from .comparison import comparison_figures, table_6_4
from .figures import SLIP_AXIS_LABEL, condition_title, pyplot, save_figure, synthetic_tag


def run_figures(run, seg, curves, out_dir: str | Path, comparisons: Sequence = (),
                stem: str | None = None) -> list[Figure]:
    """Figures of one run: the raw sweeps of every condition with the study's single curve
    (figs. 6.8(a) / 6.10) and the model curve of each comparison on that condition (e.g. the
    Magic Formula), then each comparison as in figs. 6.9 / 6.11.

    ``curves`` is :func:`workbench.validation.segment.all_curves` output; ``comparisons`` are
    :class:`~workbench.validation.compare.Comparison` records whose test curve is one of them.
    """
    plt = pyplot()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    stem = stem or Path(run.path).stem
    synthetic = run.provenance.synthetic
    slip_q = next((d[k].slip_quantity for _, d in curves for k in d), seg.slip_quantity)
    force_ch = "fy_N" if seg.test == "cornering" else "fx_N"
    sign = -1.0 if (run.axes == "iso-w" and seg.test == "cornering") else 1.0
    n = len(curves)
    cols = min(n, 2)
    rows = int(np.ceil(n / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(6 * cols, 4 * rows), squeeze=False)
    for ax, (cond, d) in zip(axes.flat, curves):
        ids = [i for i, s in enumerate(seg.sweeps) if s.condition == cond.index]
        for direction, colour in (("up", "tab:blue"), ("down", "tab:red")):
            sel = np.isin(seg.sample_sweep, [i for i in ids if seg.sweeps[i].direction == direction])
            sae = direction if sign > 0 else {"up": "down", "down": "up"}[direction]
            ax.plot(run[slip_q][sel] * sign, run[force_ch][sel] * sign, ".", ms=1.5, color=colour,
                    alpha=0.4, label=f"raw, SAE {sae}")
        if "study" in d:
            ax.plot(d["study"].slip, d["study"].force_N, "k-", lw=1.5, label="study's single curve")
            for c in comparisons:
                if c.test.same_condition(d["study"]):
                    ax.plot(c.model.slip, c.model.force_N, "m-", lw=1.0, label=c.model.label or c.model.source)
        if "mean" in d:
            ax.plot(d["mean"].slip, d["mean"].force_N, "g--", lw=1.0, label="direction-averaged")
        ax.set_title(condition_title(cond), fontsize=9)
        ax.set_xlabel(SLIP_AXIS_LABEL[slip_q])
        ax.set_ylabel(f"{force_ch[:2].upper()} [N] (SAE J670)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    for ax in list(axes.flat)[n:]:
        ax.axis("off")
    fig.suptitle(f"{synthetic_tag(synthetic)}{Path(run.path).name}: raw sweeps by direction", fontsize=10)
    fig.tight_layout()
    figures = [save_figure(fig, out, f"{stem}_raw_sweeps.png",
                           f"{synthetic_tag(synthetic)}Raw {seg.test} sweeps of {Path(run.path).name} by "
                           "sweep direction, with the study's single curve (figs. 6.8(a), 6.10 style).")]
    plt.close(fig)
    return figures + comparison_figures(comparisons, out, stem, synthetic)


def is_goodness_of_fit(comparison, fit) -> bool:
    """Whether ``comparison`` is a Magic Formula curve against data the MF ``fit`` was fitted to
    (every input file of its test curve is an input of the fit)."""
    if fit is None or comparison.model.source != "magic-formula":
        return False
    used = set(fit.parameters.provenance.inputs)
    return bool(used) and set(comparison.test.provenance.inputs) <= used


def fit_table(fit) -> str:
    """MF fit: RMS per curve and the admissibility constraints (c <= 0), pass/fail."""
    rows = [[e.force, e.pressure_Pa / 1e3, e.load_N, e.ia_deg, e.rms_N, 100 * e.rms_relative]
            for e in fit.curve_errors]
    t1 = html_table(rows, ["force", "P [kPa]", "Fz [N]", "IA [deg]", "RMS [N]", "RMS [% of peak]"],
                    caption=f"Magic Formula {fit.parameters.fittyp} fit")
    t2 = html_table([[k, v, "ok" if v <= 1e-9 else "VIOLATED"] for k, v in fit.constraints.items()],
                    ["constraint c <= 0", "c", "status"], caption="Physical admissibility")
    return t1 + t2


def ttc_section(out_dir: str | Path, runs: Sequence = (), comparisons: Sequence = (), fit=None,
                title: str | None = None, flat_track=None) -> Section:
    """A :class:`Section`: per run (``runs``: (TTCRun, Segmentation, all_curves output[,
    comparisons on its curves])) its conditions and figures; table 6.4 of all comparisons (the
    run's and ``comparisons``); the MF fit's table. ``flat_track``
    (:class:`workbench.validation.flat_track.FlatTrack`) supplies runs, their MF comparisons
    and the fit. The default title says "goodness of fit" when every comparison is the MF
    against its own data (:func:`is_goodness_of_fit`), "comparison" otherwise."""
    runs = [tuple(r) if len(r) == 4 else (*r, ()) for r in runs]
    if flat_track is not None:
        runs += [(*r.as_tuple(), comps) for r, comps in zip(flat_track.runs, flat_track.comparisons)]
        fit = fit if fit is not None else flat_track.fit
    every = [c for *_, comps in runs for c in comps] + list(comparisons)
    synthetic = (any(r.provenance.synthetic for r, *_ in runs)
                 or any(c.test.provenance.synthetic or c.model.provenance.synthetic for c in every)
                 or bool(fit is not None and fit.parameters.provenance.synthetic))
    parts, figures = [], []
    for run, seg, curves, comps in runs:
        rows = [[c.index, c.pressure_Pa / 1e3, c.load_N, c.ia_deg, c.slip_angle_deg, c.n_up, c.n_down,
                 c.duration_s] for c in seg.conditions]
        parts.append(f"<p>{escape(Path(run.path).name)}: {escape(run.title)}; {seg.test} run, "
                     f"{run.unit_system} file units, warm-up until {seg.warmup_end_s:.1f} s.</p>")
        parts.append(html_table(rows, ["#", "P [kPa]", "Fz [N]", "IA [deg]", "SA [deg]", "up", "down", "held [s]"],
                                caption="Steady conditions found"))
        figures += run_figures(run, seg, curves, out_dir, comparisons=comps)
    self_fit = bool(every) and all(is_goodness_of_fit(c, fit) for c in every)
    if title is None:
        title = ("Flat-track data and Magic Formula fit: goodness of fit (TTC / Calspan)"
                 if self_fit or (fit is not None and not every) else
                 "Flat-track comparison (TTC / Calspan)")
    if self_fit:
        parts.insert(0, "<p>The Magic Formula is compared with the curves it was fitted to: the "
                        "statistics measure how well the fit reproduces its own data (goodness of "
                        "fit), not whether a model predicts the tire.</p>")
    if every:
        parts.append(table_6_4([summary_row(c) for c in every], caption=(
            "Goodness of fit: the Magic Formula against the curves it was fitted to (table 6.4 "
            "layout; not a validation)" if self_fit else "Statistics of the steady-state response (table 6.4 layout)")))
    if comparisons:
        figures += comparison_figures(comparisons, out_dir, "comparison", synthetic)
    if fit is not None:
        parts.append(fit_table(fit))
    prov = {"inputs": sorted({k for r, *_ in runs for k in r.provenance.inputs})}
    return Section(title=("SYNTHETIC DATA: " if synthetic else "") + title, body_html="\n".join(parts),
                   figures=tuple(figures), synthetic=synthetic, provenance=prov)
