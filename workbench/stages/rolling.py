"""The rolling stage (chapter 6): steady-state rolling of the FE tire built from the specimen
stages' cards, at the flat-track loads of tire.toml's inflation pressure ([reproduce]), IA = 0,
with mu the flat-track tests' apparent peak |F|/Fz (the model file has none); then the study's
validation against the flat-track stage's curves (table 6.4, figs. 6.8-6.11) and the Magic
Formula fit of the FE sweeps as a ``.tir``.

The slip ratio is SAE S_X (eq. 6.3); the flat-track SR of eq. 6.4 of every point is reported
too. The sweeps are tire.toml's [reproduce] rolling_slip_angles / _ratios
(:class:`~workbench.tire.model.StudyTests`): each point is a steady FE solve (measured at
52.6 k DOFs on 2 cores: 3-7 Newton iterations of about 0.9 s between neighbouring slips, 30-55
for the first steps out of free rolling; benchmarks/tire_cornering.py)."""

from __future__ import annotations

import dataclasses

from ..errors import InputError
from ..metrics.vertical import loaded_radius_line
from ..parallel import SweepOptions
from ..records import to_plain
from ..report.rolling import rolling_section
from ..tire.model import TireModel
from ..tire.roll import ROAD_SPEED_M_S, RollingResult, roll
from ..validation.fe_validation import (FEValidation, apparent_mu, fe_magic_formula, fe_sweeps, validate,
                                        write_fe_tir)
from ..validation.mf_fit import MFFit
from .base import Context, Inputs, Stage, StageOutput, headline_row
from .coupon import CouponOutput
from .flat_track import FlatTrackOutput
from .rubber import RubberOutput
from .specimen_tire import CARD_RULE, specimen_tire

#: the slip ratio of the drive/brake sweeps: SAE S_X (eq. 6.3)
DEFINITION = "sae"


@dataclasses.dataclass(frozen=True)
class RollingOutput(StageOutput):
    results: tuple[RollingResult, ...] = ()      # one per load
    validation: FEValidation | None = None       # table 6.4
    fit: MFFit | None = None                     # the Magic Formula of the FE sweeps (None: refused)


def rolling_conditions(tests, pressure_Pa: float, rtol: float = 0.05) -> list[tuple[float, float]]:
    """(pressure, load) of every flat-track load at ``pressure_Pa`` and IA = 0 (one per load
    within ``rtol``: the first curve's measured values)."""
    out: list[tuple[float, float]] = []
    for c in tests:
        if abs(c.pressure_Pa - pressure_Pa) <= rtol * pressure_Pa and abs(c.ia_deg) < 0.5 \
                and not any(abs(c.load_N - load) <= rtol * load for _, load in out):
            out.append((c.pressure_Pa, c.load_N))
    return sorted(out, key=lambda pl: pl[1])


def roll_cases(tire: TireModel, conditions, mu: float, mu_source: str,
               sweep: SweepOptions = SweepOptions()) -> list[RollingResult]:
    """:func:`workbench.tire.roll.roll` at each (pressure, load) with the sweeps of the tire's
    [reproduce] plan, the loads spread as ``sweep`` says (``reproduce --workers/--scheduler/--serial``)."""
    n = len(conditions)
    with sweep.executor(n) as ex:
        return ex.map(roll_case, [tire] * n, [p for p, _ in conditions], [w for _, w in conditions],
                      [mu] * n, [mu_source] * n)


def roll_case(tire: TireModel, pressure_Pa: float, load_N: float, mu: float, mu_source: str) -> RollingResult:
    """One condition of :func:`roll_cases` (module level: it is pickled to a worker)."""
    plan = tire.study_tests
    return roll(tire, pressure_Pa, load_N, mu, mu_source, speed_m_s=ROAD_SPEED_M_S,
                slip_angles_deg=plan.rolling_slip_angles_deg, slip_ratios=plan.rolling_slip_ratios,
                definition=DEFINITION)


def run(ctx: Context, rubber: RubberOutput | None, coupon: CouponOutput | None,
        flat_track: FlatTrackOutput | None) -> RollingOutput | None:
    tests = list(flat_track.curves) if flat_track is not None else []
    tires = specimen_tire(ctx, rubber, coupon)
    if tires is None or not tests:
        return None
    published, tire = tires
    pressure = published.study_tests.inflation_pressure_Pa
    conditions = rolling_conditions(tests, pressure)
    if not conditions:
        raise InputError(f"no flat-track curve at {pressure / 1e3:.1f} kPa ({ctx.model_dir}/tire.toml "
                         "[reproduce] inflation_pressure), IA 0: nothing to roll against")
    mu, mu_source = apparent_mu(tests, pressure)
    results = roll_cases(tire, conditions, mu, mu_source, ctx.sweep)
    fe = [s for r in results for s in fe_sweeps(r)]
    validation = validate(fe, tests)
    dims = tire.dimensions
    _, kz = loaded_radius_line([r.load_N for r in results], [r.free.loaded_radius_m for r in results])
    try:      # after minutes of FE, a fit the sweeps cannot carry leaves the validation standing
        fit, no_fit = fe_magic_formula(fe, dims), None
        tir = write_fe_tir(fit, fe, ctx.outdir / "rolling" / f"{ctx.study}_fe.tir", ctx.study, dims, kz)
    except InputError as exc:
        fit, tir, no_fit = None, None, exc.message
    tir_rel = None if tir is None else str(tir.relative_to(ctx.outdir))
    rolling = [r.summary() for r in results]
    plan = tire.study_tests
    steps = (f"Sweeps: slip angle {', '.join(f'{v:g}' for v in plan.rolling_slip_angles_deg)} deg; SAE "
             f"slip ratio S_X {', '.join(f'{v:g}' for v in plan.rolling_slip_ratios)} (eq. 6.3; the flat-track SR of "
             f"eq. 6.4 of every point is reported too); road speed {results[0].speed_m_per_s:.4g} m/s; "
             f"cards: {CARD_RULE}." + (f" No FE-derived .tir: {no_fit}." if no_fit else "")
             + "".join(f" NOT SOLVED at {r.load_N:.0f} N: {f.message}." for r in results for f in r.failed))
    section = rolling_section(validation, fe, tests, ctx.figdir, rolling=rolling, fit=fit, tir=tir_rel,
                              notes=steps, figure_prefix=f"{ctx.figdir.name}/")
    rows = [headline_row(f"{x['test']} ({x['slip_quantity']}) at {x['load_N']:.0f} N: {what}", unit, x[m], x[t],
                         "FE tire from the specimen cards; mu from the flat-track peaks")
            for x in validation.summary()["table_6_4"]
            for what, unit, m, t in (("slip stiffness", x["stiffness_unit"], "stiffness_model", "stiffness_test"),
                                     ("peak force", "N", "peak_force_model_N", "peak_force_test_N"))]
    summary = {"conditions": [{"pressure_Pa": p, "load_N": w} for p, w in conditions],
               "slip_angles_deg": list(plan.rolling_slip_angles_deg), "slip_ratios": list(plan.rolling_slip_ratios),
               "slip_ratio_definition": DEFINITION, "mu": {"value": mu, "source": mu_source},
               "cards": tire.card_summary(), "card_rule": CARD_RULE, "rolling": rolling,
               "validation": validation.summary(), "tir": tir_rel, "tir_refused": no_fit,
               "failed_points": [dict(f.to_dict(), load_N=r.load_N) for r in results for f in r.failed],
               "vertical_stiffness_N_per_m": kz,
               "mf_admissible": None if fit is None else fit.admissible,
               "mf_curve_errors": [] if fit is None else [to_plain(e) for e in fit.curve_errors],
               "synthetic_tests": validation.test_synthetic, "predictions_vs_tests": rows}
    return RollingOutput(section, to_plain(summary), results=tuple(results), validation=validation, fit=fit)


STAGE = Stage("rolling", run, Inputs(models=("{study}",), upstream=("rubber", "coupon", "flat_track")))
