"""The coupon stage (sections 4.4.2-4.4.3): the cord modulus by the inverse FE fit of TC0D +
TC90D (eqs. 4.30-4.31) with the rubber stage's card, the TC45D and planar predictions, and the
cord card handed on (the fitted E with the coupons' cord area and spacing)."""

from __future__ import annotations

import dataclasses

from ..catalogue.datasets import dataset_digest
from ..coupon.inverse import (InverseResult, fit_cord_modulus, predict, prediction_fits, read_curves,
                              read_models)
from ..materials.card import MaterialCard, read_published
from ..records import to_plain
from ..report.coupon import PUBLISHED_CORD, coupon_section
from .base import Context, Inputs, Stage, StageOutput, headline_row
from .rubber import RubberOutput

#: the coupon models' cord card, whose [published] table holds the study's table 4.2
PUBLISHED_CORD_CARD = "coupons/materials/carcass_cord.toml"


@dataclasses.dataclass(frozen=True)
class CouponOutput(StageOutput):
    fit: InverseResult | None = None
    card: MaterialCard | None = None          # the rebar card of the fit (fe_card)


def fe_card(fit: InverseResult, name: str, dataset_id: str, digest: str) -> MaterialCard:
    """The rebar card of an inverse fit of coupon dataset ``dataset_id`` (``digest``: its
    dataset_digest): the fitted E with the coupons' cord area and spacing."""
    return MaterialCard(name=name, model="rebar",
                        parameters={"E": fit.cord_modulus_Pa, "area_m2": fit.cord_area_m2,
                                    "spacing_m": fit.cord_spacing_m},
                        provenance=fit.provenance.merged(
                            dataset=dataset_id, dataset_sha256=digest,
                            rule="cord modulus E of the inverse FE fit of TC0D + TC90D (eqs. 4.30-4.31)"))


def run(ctx: Context, rubber: RubberOutput | None) -> CouponOutput | None:
    ds = ctx.dataset("coupons")
    if ds is None:
        return None
    models = read_models(ctx.fe_models / "coupons")
    published = read_published(ctx.fe_models / PUBLISHED_CORD_CARD, PUBLISHED_CORD)
    card = rubber.card if rubber is not None else None
    if card is not None:
        models = {k: m.with_changes(rubber=card) for k, m in models.items()}
    curves = read_curves(ds.root)
    fit = fit_cord_modulus(models, curves, progress=True, sweep=ctx.sweep)
    preds = predict(models, fit, curves, progress=True, sweep=ctx.sweep)
    stats = prediction_fits(preds, curves, models)
    section = coupon_section(fit, preds, curves, ctx.figdir, published, stats)
    section = dataclasses.replace(section, figures=ctx.in_report(section.figures),
                                  synthetic=section.synthetic or ds.synthetic)
    summary = {"dataset": ds.id, "synthetic": ds.synthetic,
               "engine": sorted({r.engine for r in (*fit.fitted.values(), *preds.values())}),
               "rubber_card": "rubber stage fit" if card is not None else "coupon models' own card",
               "cord_modulus_Pa": fit.modulus_summary(),
               "objective": fit.objective_N2, "curve_fits": to_plain(fit.curve_fits),
               "predictions": {k: {"displacement_m": r.displacement_m, "force_N": r.force_N,
                                   "sensor_strain": r.sensor_strain} for k, r in preds.items()},
               "prediction_fits": to_plain(stats),
               "predictions_vs_tests": [
                   headline_row(f"{f['specimen']} force, mean residual (model - test)", "N", f["residual_mean_N"],
                                None, f"blind prediction, residual SD {f['residual_sd_N']:.3g} N")
                   for f in to_plain(stats)]}
    return CouponOutput(section, to_plain(summary), fit=fit,
                        card=fe_card(fit, f"{ctx.study}_cord_inverse", ds.id, dataset_digest(ds)))


STAGE = Stage("coupon", run, Inputs(datasets=("coupons",), models=("coupons",), upstream=("rubber",)))
