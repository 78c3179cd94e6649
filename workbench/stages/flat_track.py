"""The flat-track stage (chapter 6): the TTC runs' conditions, the study's and the
direction-averaged curves, their metrics, the Magic Formula fit and its ``.tir`` (a fit, not a
validation), and the study's single curve of every condition for the rolling stage."""

from __future__ import annotations

import dataclasses
from pathlib import Path

from ..metrics.curves import SlipSweep
from ..records import to_plain
from ..report.ttc import ttc_section
from ..tire.dimensions import read_dimensions
from ..validation.compare import summary_row
from ..validation.fe_validation import flat_track_curves
from ..validation.flat_track import analyse_dataset
from ..validation.tir_writer import validity_ranges, write_tir
from .base import Context, Inputs, Stage, StageOutput, headline_row


@dataclasses.dataclass(frozen=True)
class FlatTrackOutput(StageOutput):
    curves: tuple[SlipSweep, ...] = ()     # the study's curve of every condition (and on S_X): the tests of rolling


def run(ctx: Context) -> FlatTrackOutput | None:
    ds = ctx.dataset("flat_track")
    if ds is None:
        return None
    ft = analyse_dataset(ds)
    ctx.figdir.mkdir(parents=True, exist_ok=True)
    section = ttc_section(ctx.figdir, flat_track=ft)
    section = dataclasses.replace(section, figures=ctx.in_report(section.figures))
    # [DIMENSION] of the .tir from the tire model
    dims = read_dimensions(ctx.model_dir) if (ctx.model_dir / "tire.toml").is_file() else None
    comments = (f"fitted by workbench reproduce to dataset {ds.id}: "
                + ", ".join(Path(f.path).name for f in ds.files),)
    if dims is None:
        comments += (f"WIDTH, ASPECT_RATIO, RIM_RADIUS, RIM_WIDTH unknown: no {ctx.model_dir}/tire.toml",)
    tir = write_tir(ft.fit.parameters, ctx.outdir / "flat_track" / f"{ctx.study}_fit.tir", comments,
                    dimensions=dims, ranges=validity_ranges([c for r in ft.runs for c in r.fit_curves]))
    summary = {"dataset": ds.id, "synthetic": ds.synthetic, "tir": str(tir.relative_to(ctx.outdir)),
               "mf_admissible": ft.fit.admissible,
               "mf_curve_errors": [to_plain(e) for e in ft.fit.curve_errors],
               "comparisons": [summary_row(c) for comps in ft.comparisons for c in comps]}
    summary["predictions_vs_tests"] = [
        row for c in summary["comparisons"] for row in (
            headline_row(f"{c['test']} at {c['load_N']:.0f} N: slip stiffness", c["stiffness_unit"],
                         c["stiffness_model"], c["stiffness_test"], "Magic Formula fit"),
            headline_row(f"{c['test']} at {c['load_N']:.0f} N: peak friction coefficient", "1",
                         c["peak_mu_model"], c["peak_mu_test"], "Magic Formula fit"))]
    return FlatTrackOutput(section, summary, curves=flat_track_curves(ft.runs))


STAGE = Stage("flat_track", run, Inputs(datasets=("flat_track",), models=("{study}",)))
