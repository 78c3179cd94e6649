"""The static-tire stage (section 5.2): the spring rate of each load-deflection run (fig. 5.5),
and table 5.3 with the FE model's rates when the tire-model stage ran, like for like
(:func:`~workbench.tire.deflect.compare_rates`: the FE path over each static test's own linear
region, and both over one fixed range)."""

from __future__ import annotations

import dataclasses

from ..io.loaddeflection import read_load_deflection_dataset
from ..metrics.spring_rate import SpringRate, spring_rate
from ..report.tire import static_section
from ..tire.deflect import RateComparison, compare_rates
from ..units import from_si
from .base import Context, Inputs, Stage, StageOutput, headline_row
from .tire_model import TireModelOutput


@dataclasses.dataclass(frozen=True)
class StaticTireOutput(StageOutput):
    rates: tuple[SpringRate, ...] = ()                 # of every test run
    comparisons: tuple[RateComparison, ...] = ()       # table 5.3: the FE case against the static tests at its pressure

    def comparison_at(self, pressure_Pa: float) -> RateComparison | None:
        """The table 5.3 comparison at ``pressure_Pa`` (within 1 Pa), if the stage made one."""
        return next((c for c in self.comparisons if abs(c.pressure_Pa - pressure_Pa) < 1.0), None)


def run(ctx: Context, tire_model: TireModelOutput | None) -> StaticTireOutput | None:
    ds = ctx.dataset("load_deflection")
    if ds is None:
        return None
    tests = read_load_deflection_dataset(ds)
    rates = [spring_rate(t) for t in tests]
    model = tire_model.deflection if tire_model is not None else None
    comparisons = []
    for c in model.cases if model else ():
        pairs = [(t, r) for t, r in zip(tests, rates)
                 if r.condition == "static" and abs(t.pressure_Pa - c.pressure_Pa) < 100.0]
        if pairs:
            comparisons.append(compare_rates(c, *map(list, zip(*pairs))))
    model_curves = [(c.pressure_Pa, c.deflection_m, c.load_N) for c in model.cases] if model else ()
    section = static_section(tests, rates, ctx.figdir, ctx.outdir, comparisons=comparisons,
                             model_curves=model_curves, synthetic=ds.synthetic,
                             notes=f"Test data: dataset {ds.id}."
                                   + (" FE model rates from the tire-model stage." if model else ""))
    summary = {"dataset": ds.id, "synthetic": ds.synthetic,
               "test_spring_rates": [{"session": r.session, "pressure_Pa": r.pressure_Pa,
                                      "condition": r.condition, "spring_rate_N_per_m": r.rate_N_per_m,
                                      "r2": r.r2, "method": r.method, "load_range_N": list(r.load_range_N)}
                                     for r in rates]}
    if comparisons:
        summary["model_vs_static_test"] = [
            dict(pressure_Pa=x.pressure_Pa, **x.summary()["tests_own_range"], fixed_range=x.summary()["fixed_range"])
            for x in comparisons]
        summary["predictions_vs_tests"] = [
            headline_row(f"spring rate at {from_si(r['pressure_Pa'], 'psi'):.3g} psi", "N/m", r["model_N_per_m"],
                         r["test_N_per_m"], "blind prediction (FE tire)", r["error_percent"])
            for r in summary["model_vs_static_test"]]
    return StaticTireOutput(section, summary, rates=tuple(rates), comparisons=tuple(comparisons))


STAGE = Stage("static_tire", run, Inputs(datasets=("load_deflection",), upstream=("tire_model",)))
