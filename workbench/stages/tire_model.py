"""The tire-model stage (sections 5.1-5.2): the FE tire built from the cards the rubber and
coupon stages handed on (:mod:`~workbench.stages.specimen_tire`), wedge inflation against the PHB
contour, and the virtual load-deflection test at the pressures of tire.toml's [reproduce] (the
study's 8, 10, 12, 14 psi to 250 lbf; pressures in parallel). Where fitted cards replaced any,
the test runs again with the model file's published cards at [reproduce] published_pressures
(10 psi: half the cost of a second full sweep)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

from ..records import to_plain
from ..report import Figure
from ..report.tire import deflection_figures, fe_tire_section, inflation_figure
from ..tire.deflect import SWEEP_MESH, LoadDeflectionResult, deflect
from ..tire.inflate import InflationResult, inflate
from ..units import from_si
from .base import Context, Inputs, Stage, StageOutput
from .coupon import CouponOutput
from .rubber import RubberOutput
from .specimen_tire import CARD_RULE, specimen_tire


@dataclasses.dataclass(frozen=True)
class TireModelOutput(StageOutput):
    inflation: InflationResult | None = None
    deflection: LoadDeflectionResult | None = None             # with the tire's cards (fitted or not)
    published_deflection: LoadDeflectionResult | None = None   # with the model file's cards, if fitted ones replaced any


def run(ctx: Context, rubber: RubberOutput | None, coupon: CouponOutput | None) -> TireModelOutput | None:
    tires = specimen_tire(ctx, rubber, coupon)
    if tires is None:
        return None
    published, tire = tires
    plan = published.study_tests
    mesh = SWEEP_MESH if plan.ring == "sweep" else None
    figdir = ctx.figdir
    inflation = inflate(tire, plan.inflation_pressure_Pa, kind="wedge", out_dir=figdir)
    inflation_png = inflation_figure(inflation, figdir)
    result = deflect(tire, plan.pressures_Pa, plan.max_load_N, out_dir=figdir, mesh_overrides=mesh,
                     sweep=ctx.sweep)
    figures_png = deflection_figures(result, figdir)
    fitted = any(o.how == "fitted" for o in tire.origins.values())
    reference = deflect(published, plan.published_pressures_Pa, plan.max_load_N, mesh_overrides=mesh,
                        sweep=ctx.sweep) \
        if fitted and plan.published_pressures_Pa else None
    figures = [Figure(str(Path(f).relative_to(ctx.outdir)), cap) for f, cap in (
        (inflation_png, f"Inflated carcass mid-surface at {from_si(plan.inflation_pressure_Pa, 'psi'):.3g} psi "
                        "against the PHB contour (fig. 5.2)"),
        *[(f, f"Contact pressure at {from_si(plan.max_load_N, 'lbf'):.0f} lbf (fig. 5.10)")
          for f in figures_png if f.name.endswith("_contact.png")])]
    ring = "SWEEP_MESH (5 deg over +/-25 deg of the contact, 30 deg elsewhere)" if mesh else "tire.toml [mesh]"
    section = fe_tire_section(inflation, result, figures, reference=reference, card_rule=CARD_RULE,
                              ring=ring, weighed_kg=published.weighed_mass_kg, published=published.published)
    ref = {round(c.pressure_Pa, 1): c.spring_rate_N_per_m for c in reference.cases} if reference else {}
    summary = {"inflation": inflation.summary(), "deflect": result.summary(), "cards": tire.card_summary(),
               "card_rule": CARD_RULE,
               "spring_rates": [{"pressure_Pa": c.pressure_Pa,
                                 ("fitted_cards_N_per_m" if fitted else "model_file_cards_N_per_m"):
                                     c.spring_rate_N_per_m,
                                 "published_cards_N_per_m": ref.get(round(c.pressure_Pa, 1))}
                                for c in result.cases],
               "published_cards": None if reference is None else {
                   "deflect": reference.summary(),
                   "note": "the same test with the model file's published cards (tables 4.1-4.2), "
                           "only at [reproduce] published_pressures to save its FE cost"},
               "contact_centre_pressure_Pa": [float(c.centre_pressure_Pa[-1]) for c in result.cases]}
    return TireModelOutput(section, to_plain(summary), inflation=inflation, deflection=result,
                           published_deflection=reference)


STAGE = Stage("tire_model", run, Inputs(models=("{study}",), upstream=("rubber", "coupon")))
