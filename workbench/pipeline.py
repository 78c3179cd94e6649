"""The whole workflow of a study as stages: lab data -> records -> report.

``reproduce("hoosier_lc0")`` runs every stage whose data is in ``lab_data/<study>/`` and whose
module is built, and writes ``reports/<study>/index.html`` plus ``results.json`` (every
number of the report, SI). Stages take records and return records; each is a function
``stage(context, done) -> StageResult | None`` (None: no data for it in this study), where
``done`` holds the results of the stages before it: the coupon stage takes the rubber stage's
material card, never its files.

    tensile/          rubber sessions      -> hyperelastic fits, material card (section 4.4.1)
    coupons/          coupon load-displ.   -> cord modulus by inverse FE (sections 4.4.2-4.4.3)
    load_deflection/  tire load frame      -> spring rates (section 5.2)
    flat_track/       TTC runs             -> curves, metrics, Magic Formula, .tir (chapter 6)

Each stage declares what it reads in :data:`STAGE_INPUTS` (datasets, model folders, upstream
stages); its result is cached under the digest of those inputs (:mod:`workbench.cache`), so a
second ``reproduce`` with nothing changed re-renders from the cache, and a changed input re-runs
only the stages that read it and those downstream.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path
from typing import Any, Callable

import numpy as np

from .catalogue import Dataset, find_dataset, lab_data_root
from .errors import InputError
from .parallel import SweepOptions
from .records import Record, to_plain, write_atomic
from .report import Section


@dataclasses.dataclass(frozen=True)
class Context:
    study: str
    lab_data: Path
    outdir: Path
    fe_models: Path
    sweep: SweepOptions = SweepOptions()     # how independent FE runs are spread (not a cache key)

    def dataset(self, name: str) -> Dataset | None:
        """``lab_data/<study>/<name>`` if it holds a dataset.toml, else None."""
        if not (self.lab_data / self.study / name / "dataset.toml").is_file():
            return None
        return find_dataset(f"{self.study}/{name}", self.lab_data)


@dataclasses.dataclass(frozen=True)
class StageResult:
    name: str
    section: Section
    summary: dict[str, Any]
    records: tuple[Record, ...] = ()


def rubber_stage(ctx: Context, done: dict) -> StageResult | None:
    """Table 4.1 fits of the stabilised loading curves; the fig. 4.11 small-range lesson; the FE
    card by RUBBER_CARD_RULE, with its dataset's id and digest."""
    from .catalogue import dataset_digest
    from .materials.card import write_card
    from .materials.cyclic import session_scatter
    from .materials.fit import fit_hyperelastic
    from .report import html_table
    from .report.materials import materials_section

    ds = ctx.dataset("tensile")
    if ds is None:
        return None
    large, small = rubber_curves(ds, ctx.lab_data)
    fits = [fit_hyperelastic(m, large, error="relative") for m in ("neo_hookean", "mooney_rivlin", "yeoh")]
    lesson = fit_hyperelastic("mooney_rivlin", small or large, stretch_range=(1.0, 1.09))
    yeoh = fits[-1]
    figdir = ctx.outdir / "figures"
    scatter = {name: session_scatter(group) for name, group in (("large strain", large), ("small strain", small))
               if len(group) > 1}
    scatter_html = html_table(
        [[name, ", ".join(s.labels), s.mean_relative_sd, s.within_specimen_relative_sd,
          s.between_specimen_relative_sd] for name, s in scatter.items()],
        ["sessions", "curves", "mean relative SD", "within specimen", "between specimens"],
        caption="Scatter of the stabilised loading curves (relative SD of stress at common stretch)")
    digest = dataset_digest(ds)
    card, refused = rubber_fe_card(yeoh, f"{ctx.study}_tread", ds.id, digest)
    section = materials_section(fits, figdir, ctx.outdir, lesson=lesson, scatter_html=scatter_html,
                                notes=f"Fitted to {len(large)} stabilised loading curves "
                                      f"({', '.join(c.label for c in large)}) of dataset {ds.id}. "
                                      f"FE card rule: {RUBBER_CARD_RULE}. "
                                      + (f"No card handed on: {refused}." if refused else
                                         "The Yeoh card is Drucker-stable and handed on."))
    summary = {"fits": {f.model: f.summary() for f in fits}, "small_range_lesson": lesson.summary(),
               "session_scatter": to_plain(scatter), "card": None, "card_rule": RUBBER_CARD_RULE,
               "card_refused": refused, "dataset": ds.id, "dataset_sha256": digest,
               "synthetic": ds.synthetic}
    if card is None:
        return StageResult("rubber", section, summary, tuple(fits))
    summary["card"] = str(write_card(card, ctx.outdir / "materials" / "tread_yeoh.toml").relative_to(ctx.outdir))
    return StageResult("rubber", section, summary, (*fits, card))


def rubber_curves(ds: Dataset, lab_data: Path) -> tuple[list, list]:
    """The stabilised uniaxial loading curves of the tensile dataset ``ds``: (those reaching
    30 % strain, the fits' data; the others, the small-range lesson's)."""
    from .materials.cyclic import stable_curves

    curves = stable_curves(ds.root, mode="uniaxial", lab_data=lab_data)
    large = [c for c in curves if c.stretch.max() > 1.3]
    if not large:
        raise InputError(f"{ds.id}: no session reaches 30 % strain; the Yeoh fit needs large-strain data")
    return large, [c for c in curves if c.stretch.max() <= 1.3]


def rubber_fe_card(yeoh, name: str, dataset_id: str, digest: str):
    """(card, None) by RUBBER_CARD_RULE from the Yeoh fit ``yeoh`` (a MaterialFit) of dataset
    ``dataset_id`` (``digest``: its dataset_digest), or (None, why) when the fit is
    Drucker-unstable inside its check range."""
    from .materials.card import MaterialCard

    if not yeoh.stable:
        return None, (f"the Yeoh fit is Drucker-unstable inside its check range "
                      f"{tuple(round(v, 3) for v in yeoh.stability.check_range)}: {'; '.join(yeoh.warnings())}")
    return MaterialCard(name=name, model="yeoh", parameters=yeoh.values, density_kg_per_m3=1122.0,
                        bulk_to_shear=1000.0, provenance=yeoh.provenance.merged(
                            dataset=dataset_id, dataset_sha256=digest,
                            rule="the rubber stage's Yeoh fit of the stabilised curves, Drucker-stable")), None


#: the rubber stage's choice of the FE card (the study's, section 4.4.1), stated in the report
RUBBER_CARD_RULE = ("the Yeoh fit (eq. 4.26, relative error eq. 4.28) of the stabilised loading curves "
                    "that reach 30 % strain, over their whole stretch range, with density 1122 kg/m^3 "
                    "(table 4.5) and K/G = 1000 (section 4.4.1); handed on only if Drucker-stable over "
                    "its check range, otherwise no card (the coupon and tire stages then keep their "
                    "model files' cards and say so)")


def flat_track_stage(ctx: Context, done: dict) -> StageResult | None:
    """TTC runs: conditions, study and direction-averaged curves, metrics, MF fit and .tir."""
    from .report.ttc import ttc_section
    from .validation.compare import summary_row
    from .validation.fe_validation import flat_track_curves
    from .validation.flat_track import analyse_dataset
    from .validation.tir import read_dimensions, validity_ranges, write_tir

    ds = ctx.dataset("flat_track")
    if ds is None:
        return None
    ft = analyse_dataset(ds)
    figdir = ctx.outdir / "figures"
    figdir.mkdir(parents=True, exist_ok=True)
    section = ttc_section(figdir, flat_track=ft)
    section = dataclasses.replace(section, figures=tuple(
        dataclasses.replace(f, path=f"{figdir.name}/{f.path}") for f in section.figures))
    model_dir = ctx.fe_models / ctx.study     # [DIMENSION] of the .tir from the tire model
    dims = read_dimensions(model_dir) if (model_dir / "tire.toml").is_file() else None
    comments = (f"fitted by workbench reproduce to dataset {ds.id}: "
                + ", ".join(Path(f.path).name for f in ds.files),)
    if dims is None:
        comments += (f"WIDTH, ASPECT_RATIO, RIM_RADIUS, RIM_WIDTH unknown: no {model_dir}/tire.toml",)
    tir = write_tir(ft.fit.parameters, ctx.outdir / "flat_track" / f"{ctx.study}_fit.tir", comments,
                    dimensions=dims, ranges=validity_ranges([c for r in ft.runs for c in r.fit_curves]))
    summary = {"dataset": ds.id, "synthetic": ds.synthetic, "tir": str(tir.relative_to(ctx.outdir)),
               "mf_admissible": ft.fit.admissible,
               "mf_curve_errors": [to_plain(e) for e in ft.fit.curve_errors],
               "comparisons": [summary_row(c) for comps in ft.comparisons for c in comps]}
    # the study's single curve of every condition (and on S_X), for the rolling stage's validation
    return StageResult("flat_track", section, summary, flat_track_curves(ft.runs))


def coupon_stage(ctx: Context, done: dict) -> StageResult | None:
    """Cord modulus by the inverse FE fit of TC0D + TC90D (eqs. 4.30-4.31) with the rubber
    card of the rubber stage; TC45D and planar predictions (section 4.4.3). Hands on the cord
    card (the fitted E, the coupons' cord area and spacing) with its dataset's id and digest."""
    from .catalogue import dataset_digest
    from .coupon.inverse import fit_cord_modulus, predict, prediction_fits, read_curves, read_models
    from .materials.card import MaterialCard
    from .report.coupon import coupon_section

    ds = ctx.dataset("coupons")
    if ds is None:
        return None
    models = read_models(ctx.fe_models / "coupons")
    rubber = next((r for r in done["rubber"].records if isinstance(r, MaterialCard)), None) \
        if "rubber" in done else None
    if rubber is not None:
        models = {k: m.with_changes(rubber=rubber) for k, m in models.items()}
    curves = read_curves(ds.root)
    fit = fit_cord_modulus(models, curves, progress=True, sweep=ctx.sweep)
    preds = predict(models, fit, curves, progress=True, sweep=ctx.sweep)
    stats = prediction_fits(preds, curves, models)
    section = coupon_section(fit, preds, curves, ctx.outdir / "figures", stats)
    section = dataclasses.replace(section, figures=tuple(
        dataclasses.replace(f, path=f"figures/{Path(f.path).name}") for f in section.figures), synthetic=section.synthetic or ds.synthetic)
    summary = {"dataset": ds.id, "synthetic": ds.synthetic,
               "engine": sorted({r.engine for r in (*fit.fitted.values(), *preds.values())}),
               "rubber_card": "rubber stage fit" if rubber is not None else "coupon models' own card",
               "cord_modulus_Pa": fit.modulus_summary(),
               "objective": fit.objective_N2, "curve_fits": to_plain(fit.curve_fits),
               "predictions": {k: {"displacement_m": r.displacement_m, "force_N": r.force_N,
                                   "sensor_strain": r.sensor_strain} for k, r in preds.items()},
               "prediction_fits": to_plain(stats)}
    cord = cord_fe_card(fit, f"{ctx.study}_cord_inverse", ds.id, dataset_digest(ds))
    return StageResult("coupon", section, to_plain(summary), (fit, cord))


def cord_fe_card(fit, name: str, dataset_id: str, digest: str):
    """The rebar card of an inverse fit (InverseResult) of coupon dataset ``dataset_id``
    (``digest``: its dataset_digest): the fitted E with the coupons' cord area and spacing."""
    from .materials.card import MaterialCard

    return MaterialCard(name=name, model="rebar",
                        parameters={"E": fit.cord_modulus_Pa, "area_m2": fit.cord_area_m2,
                                    "spacing_m": fit.cord_spacing_m},
                        provenance=fit.provenance.merged(
                            dataset=dataset_id, dataset_sha256=digest,
                            rule="cord modulus E of the inverse FE fit of TC0D + TC90D (eqs. 4.30-4.31)"))


def _stage_card(done: dict, stage: str, rebar: bool) -> "MaterialCard | None":
    """The material card (rebar or not) a stage handed on in its records, if it ran and did."""
    from .materials.card import MaterialCard

    if stage not in done:
        return None
    return next((r for r in done[stage].records if isinstance(r, MaterialCard)
                 and (r.model == "rebar") == rebar), None)


def stage_tire(ctx: Context, done: dict):
    """(the model file's TireModel, the tire the FE stages run: the specimen stages' cards in
    it, TIRE_CARD_RULE), or None without a tire.toml for the study."""
    from .tire.model import read_tire_model

    model_dir = ctx.fe_models / ctx.study
    if not (model_dir / "tire.toml").is_file():
        return None
    published = read_tire_model(model_dir)
    return published, published.with_cards(rubber=_stage_card(done, "rubber", rebar=False),
                                            cord=_stage_card(done, "coupon", rebar=True))


def dic_stage(ctx: Context, done: dict) -> StageResult | None:
    """DIC of the planar coupon's image pair (section 4.4.3.2, figures 4.22-4.23) against the
    top-surface field of the planar virtual test, run with the cards the rubber and coupon
    stages handed on (the coupon models' own cards where a stage did not run): ``dic run`` and
    ``dic compare`` of the CLI, strain error per component and at the model's sensor points."""
    from .coupon.inverse import read_models
    from .coupon.virtual import simulate
    from .dic.analysis import analyse_pair
    from .dic.compare import compare_with_fe, sensor_readings
    from .dic.images import dataset_pair, read_image
    from .report.dic import dic_section

    ds = ctx.dataset("dic")
    if ds is None:
        return None
    pair = dataset_pair(ds)
    models = read_models(ctx.fe_models / "coupons")
    if pair.coupon not in models:
        raise InputError(f"{ds.id}: specimen coupon '{pair.coupon}' has no model in "
                         f"{ctx.fe_models / 'coupons'} (has {', '.join(models)})")
    rubber, cord = _stage_card(done, "rubber", rebar=False), _stage_card(done, "coupon", rebar=True)
    model = models[pair.coupon].with_changes(
        **({"rubber": rubber} if rubber else {}),
        **({"cord_modulus_Pa": cord.parameters["E"]} if cord else {}))
    fe = simulate(model, progress=True)
    _, field = analyse_pair(read_image(pair.reference), read_image(pair.deformed), pair.settings,
                            pair.strain_window, scale_m_per_px=pair.scale_m_per_px)
    comparison = compare_with_fe(field, fe.surface_field(), pair.frame)
    readings = sensor_readings(comparison, [(x, 0.0) for x in fe.sensor_x_m], "exx",
                               radius_m=pair.settings.step_px * pair.scale_m_per_px)
    failed = int(np.count_nonzero(~np.isfinite(field.exx)))
    dic_summary = {"points": int(len(field.exx)), "failed": failed,
                   "corr_median": float(np.nanmedian(field.corr))}
    source = (f"{pair.coupon} virtual test, cord E {fe.cord_modulus_Pa / 1e6:.0f} MPa "
              f"({'coupon stage inverse fit' if cord else 'coupon model card'}), rubber "
              f"{'rubber stage fit' if rubber else 'coupon model card'}, engine {fe.engine}")
    section = dic_section(comparison, readings, source, dic_summary, ctx.outdir / "figures",
                          ctx.outdir, ds.synthetic,
                          band_m=0.5 * pair.settings.step_px * pair.scale_m_per_px,
                          notes=f"Images: dataset {ds.id}.")
    summary = {"dataset": ds.id, "synthetic": ds.synthetic, "fe_source": source,
               "dic": dic_summary, "strain_error": comparison.summary,
               "sensors": to_plain(readings), "fe_force_N": float(fe.force_N[-1])}
    return StageResult("dic", section, to_plain(summary))


def tire_model_stage(ctx: Context, done: dict) -> StageResult | None:
    """The FE tire (sections 5.1-5.2) built from the cards the rubber and coupon stages handed
    on (rubber: the fitted Yeoh card; cord: the inverse fit's E with the model's cord area and
    spacing; pinned cards kept: ``workbench.tire.model``): wedge inflation against the PHB
    contour and the virtual load-deflection test at the pressures of tire.toml's [reproduce]
    (the study's 8, 10, 12, 14 psi to 250 lbf; pressures in parallel). Where fitted cards
    replaced any, the test runs again with the model file's published cards at
    [reproduce] published_pressures (10 psi: half the cost of a second full sweep)."""
    from .report import Figure
    from .report.tire import deflection_figures, fe_tire_section, inflation_figure
    from .tire.deflect import SWEEP_MESH, deflect
    from .tire.inflate import inflate

    tires = stage_tire(ctx, done)
    if tires is None:
        return None
    published, tire = tires
    plan = published.study_tests
    mesh = SWEEP_MESH if plan.ring == "sweep" else None
    figdir = ctx.outdir / "figures"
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
        (inflation_png, f"Inflated carcass mid-surface at {plan.inflation_pressure_Pa / 6894.757:.3g} psi "
                        "against the PHB contour (fig. 5.2)"),
        *[(f, f"Contact pressure at {plan.max_load_N / 4.4482216:.0f} lbf (fig. 5.10)")
          for f in figures_png if f.name.endswith("_contact.png")])]
    ring = "SWEEP_MESH (5 deg over +/-25 deg of the contact, 30 deg elsewhere)" if mesh else "tire.toml [mesh]"
    section = fe_tire_section(inflation, result, figures, reference=reference, card_rule=TIRE_CARD_RULE,
                              ring=ring)
    ref = {round(c.pressure_Pa, 1): c.spring_rate_N_per_m for c in reference.cases} if reference else {}
    summary = {"inflation": inflation.summary(), "deflect": result.summary(), "cards": tire.card_summary(),
               "card_rule": TIRE_CARD_RULE,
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
    return StageResult("tire_model", section, to_plain(summary),
                       (inflation, result) + ((reference,) if reference else ()))


#: how the tire stage takes the specimen stages' cards (stated in the report and results.json)
TIRE_CARD_RULE = ("rubber: the rubber stage's Yeoh card replaces every region whose model-file card "
                  "is hyperelastic (tread, sidewall top and middle); cord: the coupon stage's inverse-fit "
                  "cord modulus E replaces the carcass cord card's E, cord area and spacing stay the "
                  "model's; a card pinned in tire.toml [pinned] is kept; a stage that did not run or "
                  "handed on no card leaves the model file's card")


def static_tire_stage(ctx: Context, done: dict) -> StageResult | None:
    """Load-deflection tests: spring rate of each run (fig. 5.5); table 5.3 with the FE model's
    rates when the tire-model stage ran, like for like (``workbench.tire.deflect.compare_rates``:
    the FE path over each static test's own linear region, and both over one fixed range)."""
    from .io.loaddeflection import read_load_deflection_dataset
    from .report.tire import static_section
    from .tire.deflect import compare_rates
    from .validation.spring_rate import spring_rate

    ds = ctx.dataset("load_deflection")
    if ds is None:
        return None
    tests = read_load_deflection_dataset(ds)
    rates = [spring_rate(t) for t in tests]
    model = done["tire_model"].records[1] if "tire_model" in done else None
    comparisons = []
    for c in model.cases if model else ():
        pairs = [(t, r) for t, r in zip(tests, rates)
                 if r.condition == "static" and abs(t.pressure_Pa - c.pressure_Pa) < 100.0]
        if pairs:
            comparisons.append(compare_rates(c, *map(list, zip(*pairs))))
    model_curves = [(c.pressure_Pa, c.deflection_m, c.load_N) for c in model.cases] if model else ()
    section = static_section(tests, rates, ctx.outdir / "figures", ctx.outdir, comparisons=comparisons,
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
    return StageResult("static_tire", section, summary, tuple(rates) + tuple(comparisons))


#: the rolling stage's slip ratio: SAE S_X (eq. 6.3); the flat-track SR of eq. 6.4 of every point
#: is reported too. The sweeps are tire.toml's [reproduce] rolling_slip_angles / _ratios
#: (workbench.tire.model.StudyTests): each point is a steady FE solve (measured at 52.6 k DOFs
#: on 2 cores: 3-7 Newton iterations of about 0.9 s between neighbouring slips, 30-55 for the
#: first steps out of free rolling; benchmarks/tire_cornering.py)
ROLLING_DEFINITION = "sae"


def rolling_conditions(tests, pressure_Pa: float, rtol: float = 0.05) -> list[tuple[float, float]]:
    """(pressure, load) of every flat-track load at ``pressure_Pa`` and IA = 0 (one per load
    within ``rtol``: the first curve's measured values)."""
    out: list[tuple[float, float]] = []
    for c in tests:
        if abs(c.pressure_Pa - pressure_Pa) <= rtol * pressure_Pa and abs(c.ia_deg) < 0.5 \
                and not any(abs(c.load_N - load) <= rtol * load for _, load in out):
            out.append((c.pressure_Pa, c.load_N))
    return sorted(out, key=lambda pl: pl[1])


def roll_cases(tire, conditions, mu: float, mu_source: str, sweep: SweepOptions = SweepOptions()) -> list:
    """:func:`workbench.tire.roll.roll` at each (pressure, load) with the sweeps of the tire's
    [reproduce] plan, the loads spread as ``sweep`` says (``reproduce --workers/--scheduler/--serial``)."""
    n = len(conditions)
    with sweep.executor(n) as ex:
        return ex.map(_roll_case, [tire] * n, [p for p, _ in conditions], [w for _, w in conditions],
                      [mu] * n, [mu_source] * n)


def _roll_case(tire, pressure_Pa: float, load_N: float, mu: float, mu_source: str):
    """One condition of :func:`roll_cases` (module level: it is pickled to a worker)."""
    from .tire.roll import ROAD_SPEED_M_S, roll

    plan = tire.study_tests
    return roll(tire, pressure_Pa, load_N, mu, mu_source, speed_m_s=ROAD_SPEED_M_S,
                slip_angles_deg=plan.rolling_slip_angles_deg, slip_ratios=plan.rolling_slip_ratios,
                definition=ROLLING_DEFINITION)


def rolling_stage(ctx: Context, done: dict) -> StageResult | None:
    """Steady-state rolling (chapter 6) of the FE tire built from the cards the rubber and coupon
    stages handed on, at the flat-track loads of tire.toml's inflation pressure ([reproduce]),
    IA = 0, with mu the flat-track tests' apparent peak |F|/Fz (the model file has none); then
    the study's validation against the flat-track stage's curves (table 6.4, figs. 6.8-6.11)
    and the Magic Formula fit of the FE sweeps as a ``.tir`` derived from specimens alone."""
    from .report.rolling import rolling_section
    from .validation.curves import SlipSweep
    from .validation.fe_validation import (apparent_mu, fe_magic_formula, fe_sweeps, validate,
                                           vertical_stiffness_N_per_m, write_fe_tir)
    from .validation.tir import read_dimensions

    model_dir = ctx.fe_models / ctx.study
    tests = [r for r in done["flat_track"].records if isinstance(r, SlipSweep)] if "flat_track" in done else []
    tires = stage_tire(ctx, done)
    if tires is None or not tests:
        return None
    published, tire = tires
    pressure = published.study_tests.inflation_pressure_Pa
    conditions = rolling_conditions(tests, pressure)
    if not conditions:
        raise InputError(f"no flat-track curve at {pressure / 1e3:.1f} kPa ({model_dir}/tire.toml "
                         "[reproduce] inflation_pressure), IA 0: nothing to roll against")
    mu, mu_source = apparent_mu(tests, pressure)
    results = roll_cases(tire, conditions, mu, mu_source, ctx.sweep)
    fe = [s for r in results for s in fe_sweeps(r)]
    validation = validate(fe, tests)
    dims = read_dimensions(model_dir)
    kz = vertical_stiffness_N_per_m([r.load_N for r in results], [r.free.loaded_radius_m for r in results])
    try:      # after minutes of FE, a fit the sweeps cannot carry leaves the validation standing
        fit, no_fit = fe_magic_formula(fe, dims), None
        tir = write_fe_tir(fit, fe, ctx.outdir / "rolling" / f"{ctx.study}_fe.tir", ctx.study, dims, kz)
    except InputError as exc:
        fit, tir, no_fit = None, None, exc.message
    tir_rel = None if tir is None else str(tir.relative_to(ctx.outdir))
    figdir = ctx.outdir / "figures"
    rolling = [r.summary() for r in results]
    plan = tire.study_tests
    steps = (f"Sweeps: slip angle {', '.join(f'{v:g}' for v in plan.rolling_slip_angles_deg)} deg; SAE "
             f"slip ratio S_X {', '.join(f'{v:g}' for v in plan.rolling_slip_ratios)} (eq. 6.3; the flat-track SR of "
             f"eq. 6.4 of every point is reported too); road speed {results[0].speed_m_per_s:.4g} m/s; "
             f"cards: {TIRE_CARD_RULE}." + (f" No FE-derived .tir: {no_fit}." if no_fit else "")
             + "".join(f" NOT SOLVED at {r.load_N:.0f} N: {f.message}." for r in results for f in r.failed))
    section = rolling_section(validation, fe, tests, figdir, rolling=rolling, fit=fit, tir=tir_rel,
                              notes=steps, figure_prefix=f"{figdir.name}/")
    rows = [{"stage": "rolling", "quantity": f"{x['test']} ({x['slip_quantity']}) at {x['load_N']:.0f} N: "
                                             f"{what}", "unit": unit, "model": x[m], "test": x[t],
             "difference_percent": None if x[t] in (None, 0) else 100.0 * (x[m] / x[t] - 1.0),
             "basis": "FE tire from the specimen cards; mu from the flat-track peaks"}
            for x in validation.summary()["table_6_4"]
            for what, unit, m, t in (("slip stiffness", x["stiffness_unit"], "stiffness_other", "stiffness_reference"),
                                     ("peak force", "N", "peak_force_other_N", "peak_force_reference_N"))]
    summary = {"conditions": [{"pressure_Pa": p, "load_N": w} for p, w in conditions],
               "slip_angles_deg": list(plan.rolling_slip_angles_deg), "slip_ratios": list(plan.rolling_slip_ratios),
               "slip_ratio_definition": ROLLING_DEFINITION, "mu": {"value": mu, "source": mu_source},
               "cards": tire.card_summary(), "card_rule": TIRE_CARD_RULE, "rolling": rolling,
               "validation": validation.summary(), "tir": tir_rel, "tir_refused": no_fit,
               "failed_points": [dict(f.to_dict(), load_N=r.load_N) for r in results for f in r.failed],
               "vertical_stiffness_N_per_m": kz,
               "mf_admissible": None if fit is None else fit.admissible,
               "mf_curve_errors": [] if fit is None else [to_plain(e) for e in fit.curve_errors],
               "synthetic_tests": validation.reference_synthetic, "predictions_vs_tests": rows}
    return StageResult("rolling", section, to_plain(summary), (*results, validation) + ((fit,) if fit else ()))


#: the uncertainty stage's designs: Morris trajectories and Latin-hypercube band runs (issue 15
#: asks for at least 32 band runs)
UNCERTAINTY_TRAJECTORIES = 4
UNCERTAINTY_BAND_RUNS = 32


def uncertainty_stage(ctx: Context, done: dict) -> StageResult | None:
    """Only with ``reproduce --uncertainty`` (it multiplies the FE cost: about an hour on 2
    cores): the spring rate at tire.toml's inflation pressure over every input
    ``uncertainty.toml`` declares (Morris screen and a 90 % Latin-hypercube band, the cord
    modulus from the coupon fit's interval with specimen scatter) on the tire the tire-model
    stage built (the specimen stages' cards), and the crown study (generated against slick
    crown); the band beside the static test's spring rate at that pressure."""
    from .report.uncertainty import crown_figure, tornado_figure, uncertainty_section
    from .tire.deflect import SWEEP_MESH
    from .uncertainty.crown import crown_study
    from .uncertainty.tire import (SectionBuilds, SpringRate, measured_inputs, read_estimates,
                                   tire_sensitivity)

    model_dir = ctx.fe_models / ctx.study
    tires = stage_tire(ctx, done)
    if tires is None or not (model_dir / "uncertainty.toml").is_file():
        return None
    published, tire = tires
    plan = published.study_tests
    mesh = SWEEP_MESH if plan.ring == "sweep" else None
    pressure, max_load = plan.inflation_pressure_Pa, plan.max_load_N
    from .coupon.inverse import InverseResult
    from .materials.fit import MaterialFit

    # the specimen stages' own fits: the band's spreads are those of the cards the tire took
    given = {"cord_modulus": next((r for r in done["coupon"].records
                                   if isinstance(r, InverseResult)), None) if "coupon" in done else None,
             "rubber": next((r for r in done["rubber"].records if isinstance(r, MaterialFit)
                             and r.model == "yeoh"), None) if "rubber" in done else None}
    measured, factor, _ = measured_inputs(model_dir, given=given)
    inputs = read_estimates(model_dir) + measured
    fn = SpringRate(tire, pressure, max_load, mesh_overrides=mesh, rubber_factor=factor)
    with ctx.sweep.executor(n_cases=UNCERTAINTY_BAND_RUNS) as ex:
        result = tire_sensitivity(fn, inputs, "spring_rate", "N/m",
                                  trajectories=UNCERTAINTY_TRAJECTORIES,
                                  band_runs=UNCERTAINTY_BAND_RUNS, executor=ex,
                                  feasible=SectionBuilds(tire, mesh, factor))
        crown = crown_study(tire, pressure, max_load, mesh, executor=ex)
    sens, crown_summary = result.summary(), crown.summary()
    tests = [r for r in done["static_tire"].summary.get("model_vs_static_test", ())
             if abs(r["pressure_Pa"] - pressure) < 1.0] if "static_tire" in done else []
    # like for like: the band's runs are regressed over table 5.2's fixed range, so is this rate
    test_rate = tests[0]["fixed_range"]["test_N_per_m"] if tests else None
    what = f"spring rate at {pressure / 6894.757:.3g} psi, 50 lbf to {max_load / 4.4482216:.0f} lbf"
    synthetic = any(done[u].section.synthetic for u in ("rubber", "coupon", "static_tire")
                    if u in done)
    figdir = ctx.outdir / "figures"
    figdir.mkdir(parents=True, exist_ok=True)
    figures = [tornado_figure(sens, figdir, "uncertainty_tornado.png", synthetic),
               crown_figure(crown_summary, figdir, "uncertainty_crown.png", synthetic)]
    figures = [dataclasses.replace(f, path=f"{figdir.name}/{f.path}") for f in figures]
    section = uncertainty_section(sens, crown_summary, test_rate, what, figures, synthetic)
    b = sens["band"]
    row = {"quantity": f"{what}: FE 90 % band median", "unit": "N/m", "model": b["p50"],
           "test": test_rate, "difference_percent": None if not test_rate else
           100.0 * (b["p50"] / test_rate - 1.0),
           "basis": f"blind prediction with its 90 % band {b['p05']:.4g}-{b['p95']:.4g} N/m "
                    f"({b['runs']} FE runs over the declared inputs)"}
    return StageResult("uncertainty", section,
                       to_plain({"spring_rate": sens, "crown_study": crown_summary,
                                 "test_N_per_m": test_rate, "predictions_vs_tests": [row]}),
                       (result, crown))


#: the stages, in the order of the workflow; later issues add theirs here
STAGES: list[Callable[[Context, dict], StageResult | None]] = [rubber_stage, coupon_stage, dic_stage,
                                                              tire_model_stage, static_tire_stage,
                                                              flat_track_stage, rolling_stage,
                                                              uncertainty_stage]
#: stages that run only when asked for (``reproduce(..., uncertainty=True)`` or by name in
#: ``stages``): their FE cost is a multiple of the rest
ON_REQUEST = ("uncertainty",)


def stage_names() -> list[str]:
    return [s.__name__.removesuffix("_stage") for s in STAGES]


@dataclasses.dataclass(frozen=True)
class StageInputs:
    """What a stage's result depends on besides the code: the parts of its cache key."""

    datasets: tuple[str, ...] = ()     # folders under lab_data/<study>/
    models: tuple[str, ...] = ()       # folders under fe_models/; "{study}" is the study's own
    upstream: tuple[str, ...] = ()     # stages whose results it takes from ``done``


#: each stage's inputs (:mod:`workbench.cache`); a stage not declared here always runs, and so
#: do the stages downstream of it
STAGE_INPUTS: dict[str, StageInputs] = {
    "rubber": StageInputs(datasets=("tensile",)),
    "coupon": StageInputs(datasets=("coupons",), models=("coupons",), upstream=("rubber",)),
    "dic": StageInputs(datasets=("dic",), models=("coupons",), upstream=("rubber", "coupon")),
    "tire_model": StageInputs(models=("{study}",), upstream=("rubber", "coupon")),
    "static_tire": StageInputs(datasets=("load_deflection",), upstream=("tire_model",)),
    "flat_track": StageInputs(datasets=("flat_track",), models=("{study}",)),
    "rolling": StageInputs(models=("{study}",), upstream=("rubber", "coupon", "flat_track")),
    "uncertainty": StageInputs(datasets=("tensile", "coupons"), models=("{study}", "coupons"),
                               upstream=("rubber", "coupon", "static_tire")),
}


def stage_inputs(ctx: Context, name: str, keys: dict[str, str | None]) -> dict | None:
    """The plain document of everything stage ``name`` reads (its key is this document's
    digest): datasets with their digests and file hashes, model folders, upstream keys (None:
    the upstream stage gave no result), the code version and the roots. None when the stage is
    undeclared or an upstream result it takes could not be cached (``keys[u]`` None)."""
    from .cache import code_version, tree_digest
    from .catalogue import dataset_digest

    decl = STAGE_INPUTS.get(name)
    if decl is None or any(u in keys and keys[u] is None for u in decl.upstream):
        return None
    datasets = {}
    for d in decl.datasets:
        ds = ctx.dataset(d)
        datasets[d] = None if ds is None else {
            "id": ds.id, "digest": dataset_digest(ds), "synthetic": ds.synthetic,
            "files": {f.path: f.sha256 for f in ds.files}}
    models = {m.format(study=ctx.study): tree_digest(ctx.fe_models / m.format(study=ctx.study))
              for m in decl.models}
    return {"stage": name, "workbench": code_version(), "datasets": datasets, "models": models,
            "upstream": {u: keys.get(u) for u in decl.upstream},
            "roots": {"lab_data": str(ctx.lab_data), "fe_models": str(ctx.fe_models), "report": str(ctx.outdir)}}


def prediction_rows(summaries: dict[str, dict]) -> list[dict]:
    """The report's top table: each model number beside the test number it is judged by (SI),
    from the stage summaries. ``basis`` says whether the model number was predicted blind or
    fitted to that test. A stage may add rows of its own as ``summary["predictions_vs_tests"]``
    (same keys)."""
    rows = []

    def row(stage, quantity, unit, model, test, basis, difference=None):
        if difference is None and model is not None and test:
            difference = 100.0 * (model / test - 1.0)
        rows.append({"stage": stage, "quantity": quantity, "unit": unit, "model": model, "test": test,
                     "difference_percent": difference, "basis": basis})

    for model, fit in summaries.get("rubber", {}).get("fits", {}).items():
        for mode, e in fit.get("modes", {}).items():
            rows.append({"stage": "rubber", "quantity": f"{model} {mode} stress: mean relative error "
                                                         f"(eq. 4.28)", "unit": "1", "model": None, "test": None,
                         "difference_percent": 100.0 * e["mean_rel_error"], "basis": "fit"})
    for r in summaries.get("static_tire", {}).get("model_vs_static_test", ()):
        row("static_tire", f"spring rate at {r['pressure_Pa'] / 6894.757:.3g} psi", "N/m",
            r["model_N_per_m"], r["test_N_per_m"], "blind prediction (FE tire)", r["error_percent"])
    for f in summaries.get("coupon", {}).get("prediction_fits", ()):
        rows.append({"stage": "coupon", "quantity": f"{f['specimen']} force, mean residual (model - test)",
                     "unit": "N", "model": f["residual_mean_N"], "test": None,
                     "difference_percent": None, "basis": f"blind prediction, residual SD {f['residual_sd_N']:.3g} N"})
    for c in summaries.get("flat_track", {}).get("comparisons", ()):
        at = f"{c['test']} at {c['load_N']:.0f} N"
        row("flat_track", f"{at}: slip stiffness", c["stiffness_unit"], c["stiffness_other"],
            c["stiffness_reference"], "Magic Formula fit")
        row("flat_track", f"{at}: peak friction coefficient", "1", c["peak_mu_other"],
            c["peak_mu_reference"], "Magic Formula fit")
    for name, s in summaries.items():
        rows.extend(dict(r, stage=name) for r in s.get("predictions_vs_tests", ()))
    return rows


def reproduce(study: str, outdir: str | Path | None = None, lab_data: str | Path | None = None,
              fe_models: str | Path | None = None, progress: bool = True,
              stages: list[str] | None = None, force: list[str] | None = None,
              cache: bool = True, sweep: SweepOptions = SweepOptions(),
              uncertainty: bool = False) -> dict:
    """Run the stages of ``study`` (all, or those named); write the report and ``results.json``.

    Each declared stage (:data:`STAGE_INPUTS`) whose inputs are unchanged is taken from the cache
    of the report folder (:mod:`workbench.cache`) instead of running; ``force`` names stages that
    run anyway; ``cache=False`` runs everything and stores nothing; the stages of
    :data:`ON_REQUEST` run with ``uncertainty`` or when named in ``stages``. Returns what results.json
    holds; which stages ran and which came from the cache goes to stderr.
    """
    import sys
    import time

    from tqdm import tqdm

    from .cache import StageCache, digest_json, snapshot
    from .report.html import write_report

    root = lab_data_root(lab_data)
    if not (root / study).is_dir():
        raise InputError(f"no study '{study}' in {root}")
    ctx = Context(study, root, Path(outdir or Path("reports") / study).resolve(),
                  Path(fe_models or root.parent / "fe_models").resolve(), sweep)
    ctx.outdir.mkdir(parents=True, exist_ok=True)
    for what, names in (("stage", stages), ("--force stage", force)):
        unknown = sorted(set(names or ()) - set(stage_names()))
        if unknown:
            raise InputError(f"unknown {what}(s) {', '.join(unknown)} (known: {', '.join(stage_names())})")
    chosen = [s for s in STAGES if (stages is None and (uncertainty or s.__name__.removesuffix(
        "_stage") not in ON_REQUEST)) or s.__name__.removesuffix("_stage") in (stages or ())]
    store = StageCache(ctx.outdir) if cache else None
    done: dict[str, StageResult] = {}
    keys: dict[str, str | None] = {}
    inputs: dict[str, dict] = {}
    bar = tqdm(chosen, desc=f"{study}", unit="stage", disable=not progress, file=sys.stderr)
    for stage in bar:
        name = stage.__name__.removesuffix("_stage")
        bar.set_postfix_str(name)
        doc = stage_inputs(ctx, name, keys)
        key = None if doc is None else digest_json(doc)
        t0 = time.perf_counter()
        r = store.load(name, key) if store and key and name not in (force or ()) else None
        note = "from the cache"
        if r is None:
            before = snapshot(ctx.outdir) if store and key else None
            r = stage(ctx, done)
            note = f"ran in {time.perf_counter() - t0:.1f} s"
            if r is not None and before is not None:
                why = store.store(name, key, r, before)
                if why:
                    key, note = None, f"{note}, not cached: {why}"
            elif r is not None and store:
                note += ", not cached: its inputs are not declared in STAGE_INPUTS" if doc is None \
                    else ""
        if r is None:
            continue
        done[r.name], keys[r.name] = r, key
        inputs[r.name] = {"key": key, **{k: v for k, v in (doc or {}).items() if k != "stage"}}
        if progress:
            tqdm.write(f"workbench: {name}: {note}", file=sys.stderr)
    sections = []
    for r in done.values():   # synthetic where any of its data, or of a result it took, is
        own = any(d and d["synthetic"] for d in inputs[r.name].get("datasets", {}).values())
        took = any(done[u].section.synthetic for u in inputs[r.name].get("upstream", {}) if u in done)
        sections.append(dataclasses.replace(r.section, synthetic=r.section.synthetic or own or took))
    stage_summaries = {r.name: r.summary for r in done.values()}
    rows = prediction_rows(to_plain(stage_summaries))
    index = write_report(sections, ctx.outdir, f"{study}: tire characterisation report", summary=rows,
                         inputs=[inputs[r.name] for r in done.values()])
    summary = {"study": study, "report": str(index), "predictions_vs_tests": rows,
               "stages": stage_summaries, "inputs": inputs}
    write_atomic(ctx.outdir / "results.json", json.dumps(to_plain(summary), indent=1, allow_nan=False))
    return to_plain(summary)
