"""The uncertainty stage, only with ``reproduce --uncertainty`` (it multiplies the FE cost: about
an hour on 2 cores): the spring rate at tire.toml's inflation pressure over every input
``uncertainty.toml`` declares (Morris screen and a 90 % Latin-hypercube band, the cord modulus
from the coupon fit's interval with specimen scatter) on the tire the tire-model stage built
(the specimen stages' cards), and the crown study (generated against slick crown); the band
beside the static test's spring rate at that pressure."""

from __future__ import annotations

import dataclasses

from ..records import to_plain
from ..report.uncertainty import crown_figure, tornado_figure, uncertainty_section
from ..tire.deflect import SWEEP_MESH
from ..uncertainty.crown import CrownStudy, crown_study
from ..uncertainty.tire import (SectionBuilds, SpringRateEvaluator, TireSensitivity, estimate_inputs,
                                measured_inputs, tire_sensitivity)
from ..units import from_si
from .base import Context, Inputs, Stage, StageOutput, headline_row
from .coupon import CouponOutput
from .rubber import RubberOutput
from .specimen_tire import specimen_tire
from .static_tire import StaticTireOutput

#: the designs: Morris trajectories and Latin-hypercube band runs (issue 15 asks for at least 32
#: band runs)
TRAJECTORIES = 4
BAND_RUNS = 32


@dataclasses.dataclass(frozen=True)
class UncertaintyOutput(StageOutput):
    sensitivity: TireSensitivity | None = None
    crown: CrownStudy | None = None


def run(ctx: Context, rubber: RubberOutput | None, coupon: CouponOutput | None,
        static_tire: StaticTireOutput | None) -> UncertaintyOutput | None:
    tires = specimen_tire(ctx, rubber, coupon)
    if tires is None or not (ctx.model_dir / "uncertainty.toml").is_file():
        return None
    published, tire = tires
    plan = published.study_tests
    mesh = SWEEP_MESH if plan.ring == "sweep" else None
    pressure, max_load = plan.inflation_pressure_Pa, plan.max_load_N
    # the specimen stages' own fits: the band's spreads are those of the cards the tire took
    given = {"cord_modulus": coupon.fit if coupon is not None else None,
             "rubber": rubber.yeoh if rubber is not None else None}
    measured, factor, _ = measured_inputs(ctx.model_dir, given=given)
    inputs = estimate_inputs(tire) + measured
    fn = SpringRateEvaluator(tire, pressure, max_load, mesh_overrides=mesh, rubber_factor=factor)
    with ctx.sweep.executor(n_cases=BAND_RUNS) as ex:
        result = tire_sensitivity(fn, inputs, "spring_rate", "N/m", trajectories=TRAJECTORIES,
                                  band_runs=BAND_RUNS, executor=ex, feasible=SectionBuilds(tire, mesh, factor))
        crown = crown_study(tire, pressure, max_load, mesh, executor=ex)
    sens, crown_summary = result.summary(), crown.summary()
    # like for like: the band's runs are regressed over table 5.2's fixed range, so is this rate
    test = static_tire.comparison_at(pressure) if static_tire is not None else None
    test_rate = test.test_fixed_N_per_m if test is not None else None
    what = f"spring rate at {from_si(pressure, 'psi'):.3g} psi, 50 lbf to {from_si(max_load, 'lbf'):.0f} lbf"
    synthetic = any(u.synthetic for u in (rubber, coupon, static_tire) if u is not None)
    ctx.figdir.mkdir(parents=True, exist_ok=True)
    figures = ctx.in_report([tornado_figure(sens, ctx.figdir, "uncertainty_tornado.png", synthetic),
                             crown_figure(crown_summary, ctx.figdir, "uncertainty_crown.png", synthetic)])
    section = uncertainty_section(sens, crown_summary, test_rate, what, list(figures), synthetic)
    b = sens["band"]
    row = headline_row(f"{what}: FE 90 % band median", "N/m", b["p50"], test_rate,
                       f"blind prediction with its 90 % band {b['p05']:.4g}-{b['p95']:.4g} N/m "
                       f"({b['runs']} FE runs over the declared inputs)")
    return UncertaintyOutput(section, to_plain({"spring_rate": sens, "crown_study": crown_summary,
                                                "test_N_per_m": test_rate, "predictions_vs_tests": [row]}),
                             sensitivity=result, crown=crown)


STAGE = Stage("uncertainty", run,
              Inputs(datasets=("tensile", "coupons"), models=("{study}", "coupons"),
                     upstream=("rubber", "coupon", "static_tire")),
              on_request=True)
