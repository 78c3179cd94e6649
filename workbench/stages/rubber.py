"""The rubber stage (section 4.4.1): table 4.1 fits of the tensile dataset's stabilised loading
curves, the fig. 4.11 small-range lesson, and the FE rubber card by :data:`CARD_RULE`."""

from __future__ import annotations

import dataclasses
from pathlib import Path

from ..catalogue.datasets import Dataset, dataset_digest, specimen_density_kg_per_m3, tensile_sessions
from ..errors import InputError
from ..materials.card import MaterialCard, write_card
from ..materials.cyclic import session_scatter, stable_curves
from ..materials.fit import MaterialFit, fit_hyperelastic
from ..records import to_plain
from ..report import html_table
from ..report.materials import materials_section
from .base import Context, Inputs, Stage, StageOutput, headline_row

#: the rubber stage's choice of the FE card (the study's, section 4.4.1), stated in the report;
#: ``{density}``: the tensile dataset's [specimen] density as it gives it (:func:`card_rule`)
CARD_RULE = ("the Yeoh fit (eq. 4.26, relative error eq. 4.28) of the stabilised loading curves "
             "that reach 30 % strain, over their whole stretch range, with density {density} "
             "and K/G = 1000 (section 4.4.1); handed on only if Drucker-stable over "
             "its check range, otherwise no card (the coupon and tire stages then keep their "
             "model files' cards and say so)")


@dataclasses.dataclass(frozen=True)
class RubberOutput(StageOutput):
    fits: tuple[MaterialFit, ...] = ()        # neo-Hookean, Mooney-Rivlin, Yeoh (table 4.1)
    card: MaterialCard | None = None          # the FE card by CARD_RULE; None: refused

    @property
    def yeoh(self) -> MaterialFit:
        return next(f for f in self.fits if f.model == "yeoh")


def card_rule(ds: Dataset) -> str:
    """:data:`CARD_RULE` with the density the tensile dataset ``ds`` gives (``[specimen]
    density``, and its ``density_source`` in parentheses when it names one)."""
    density = str(ds.specimen.get("density", "(none given in the tensile dataset's [specimen] table)"))
    source = ds.specimen.get("density_source")
    return CARD_RULE.format(density=f"{density} ({source})" if source else density)


def large_strain_curves(ds: Dataset, lab_data: Path) -> tuple[list, list]:
    """The stabilised uniaxial loading curves of the tensile dataset ``ds``: (those reaching
    30 % strain, the fits' data; the others, the small-range lesson's)."""
    curves = stable_curves(tensile_sessions(ds.root, mode="uniaxial", lab_data=lab_data))
    large = [c for c in curves if c.stretch.max() > 1.3]
    if not large:
        raise InputError(f"{ds.id}: no session reaches 30 % strain; the Yeoh fit needs large-strain data")
    return large, [c for c in curves if c.stretch.max() <= 1.3]


def fe_card(yeoh: MaterialFit, name: str, ds: Dataset, digest: str):
    """(card, None) by CARD_RULE from the Yeoh fit ``yeoh`` of the tensile dataset ``ds``
    (``digest``: its dataset_digest; the density: its ``[specimen] density``), or (None, why)
    when the fit is Drucker-unstable inside its check range. A card to write from a dataset
    that gives no density is an InputError."""
    if not yeoh.stable:
        return None, (f"the Yeoh fit is Drucker-unstable inside its check range "
                      f"{tuple(round(v, 3) for v in yeoh.stability.check_range)}: {'; '.join(yeoh.warnings())}")
    density = specimen_density_kg_per_m3([ds])
    if density is None:
        raise InputError(f"{ds.id}: no [specimen] density (with its unit, e.g. density = \"1.15 g/cm^3\"): "
                         f"the rubber card needs the specimens' density", path=Path(ds.root) / "dataset.toml")
    return MaterialCard(name=name, model="yeoh", parameters=yeoh.values, density_kg_per_m3=density,
                        bulk_to_shear=1000.0, provenance=yeoh.provenance.merged(
                            dataset=ds.id, dataset_sha256=digest,
                            rule="the rubber stage's Yeoh fit of the stabilised curves, Drucker-stable")), None


def run(ctx: Context) -> RubberOutput | None:
    ds = ctx.dataset("tensile")
    if ds is None:
        return None
    large, small = large_strain_curves(ds, ctx.lab_data)
    fits = [fit_hyperelastic(m, large, error="relative") for m in ("neo_hookean", "mooney_rivlin", "yeoh")]
    lesson = fit_hyperelastic("mooney_rivlin", small or large, stretch_range=(1.0, 1.09))
    yeoh = fits[-1]
    scatter = {name: session_scatter(group) for name, group in (("large strain", large), ("small strain", small))
               if len(group) > 1}
    scatter_html = html_table(
        [[name, ", ".join(s.labels), s.mean_relative_sd, s.within_specimen_relative_sd,
          s.between_specimen_relative_sd] for name, s in scatter.items()],
        ["sessions", "curves", "mean relative SD", "within specimen", "between specimens"],
        caption="Scatter of the stabilised loading curves (relative SD of stress at common stretch)")
    digest = dataset_digest(ds)
    card, refused = fe_card(yeoh, f"{ctx.study}_tread", ds, digest)
    rule = card_rule(ds)
    section = materials_section(fits, ctx.figdir, ctx.outdir, lesson=lesson, scatter_html=scatter_html,
                                notes=f"Fitted to {len(large)} stabilised loading curves "
                                      f"({', '.join(c.label for c in large)}) of dataset {ds.id}. "
                                      f"FE card rule: {rule}. "
                                      + (f"No card handed on: {refused}." if refused else
                                         "The Yeoh card is Drucker-stable and handed on."))
    summary = {"fits": {f.model: f.summary() for f in fits}, "small_range_lesson": lesson.summary(),
               "session_scatter": to_plain(scatter), "card": None, "card_rule": rule,
               "card_refused": refused, "dataset": ds.id, "dataset_sha256": digest,
               "synthetic": ds.synthetic,
               "predictions_vs_tests": [
                   headline_row(f"{f.model} {mode} stress: mean relative error (eq. 4.28)", "1", None, None, "fit",
                                100.0 * e["mean_rel_error"])
                   for f in fits for mode, e in f.summary().get("modes", {}).items()]}
    if card is not None:
        summary["card"] = str(write_card(card, ctx.outdir / "materials" / "tread_yeoh.toml")
                              .relative_to(ctx.outdir))
    return RubberOutput(section, summary, fits=tuple(fits), card=card)


STAGE = Stage("rubber", run, Inputs(datasets=("tensile",)))
