"""The tire in the report: the static section (spring rates in the table 5.3 layout,
load-deflection curves, figs. 5.4, 5.5, 5.7 style) from LoadDeflectionTest / SpringRate records
with the FE model's predictions beside them when the model was run, and the figures of the FE
tire's virtual tests (fig. 5.2(b) inflation, fig. 5.7 model side, fig. 5.10(a) contact pressure)
from InflationResult / LoadDeflectionResult records."""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from ..metrics.difference import difference_percent
from ..tire.deflect import deflect_stem
from ..tire.inflate import inflation_stem
from ..tire.model import CardOrigin
from ..units import from_si
from . import Figure, Section, escape, html_table
from .figures import pyplot

PSI = "psi"
MASS_NOTE = ("not calibrated to any tire load-deflection test. The section thicknesses are estimates "
             "tuned with the mass check (tire.toml), so the mass is a calibration input, not a validation.")


def _psi(p_Pa: float) -> str:
    return f"{from_si(p_Pa, PSI):.0f} psi"


def table_5_3(rates: Sequence, comparisons: Sequence = ()) -> str:
    """Rows: each session, the average of the static sessions, the model (RateComparison
    records: the FE path over the static tests' own linear regions) and its error (%), then
    test and model over one fixed range; columns: pressures (high to low, as table 5.3).
    Spring rates in lbf/in (N/mm)."""
    pressures = sorted({round(r.pressure_Pa, 1) for r in rates}, reverse=True)
    sessions = list(dict.fromkeys(r.session for r in rates))
    by = {(r.session, round(r.pressure_Pa, 1)): r for r in rates}

    def cell(k):
        return "-" if k is None else f"{from_si(k, 'lbf/in'):.0f} ({k / 1e3:.1f})"

    rows = []
    for s in sessions:
        cond = next(r.condition for r in rates if r.session == s)
        rows.append([f"session {s} ({cond})"] + [cell(by[(s, p)].rate_N_per_m) if (s, p) in by else "-"
                                                 for p in pressures])
    static = {p: [r.rate_N_per_m for r in rates if r.condition == "static" and round(r.pressure_Pa, 1) == p]
              for p in pressures}
    avg = {p: float(np.mean(v)) if v else None for p, v in static.items()}
    rows.append(["average of static sessions"] + [cell(avg[p]) for p in pressures])
    caption = ("Tire spring rates (table 5.3 layout): each session regressed over its own automatic linear "
               "region of the loading path (fig. 5.5)")
    if comparisons:
        near = {p: next((x for x in comparisons if abs(x.pressure_Pa - p) < 100.0), None) for p in pressures}

        def error(p, model, test):
            x = near[p]
            return "-" if x is None else f"{difference_percent(getattr(x, model), getattr(x, test)):+.1f}"

        fixed = {tuple(round(from_si(v, "lbf")) for v in x.fixed_range_N) for x in comparisons}
        rows.append(["model simulation, over the static tests' own linear regions"]
                    + [cell(near[p].model_N_per_m if near[p] else None) for p in pressures])
        rows.append(["error %"] + [error(p, "model_N_per_m", "test_N_per_m") for p in pressures])
        rows.append(["static sessions, fixed range"]
                    + [cell(near[p].test_fixed_N_per_m if near[p] else None) for p in pressures])
        rows.append(["model simulation, fixed range"]
                    + [cell(near[p].model_fixed_N_per_m if near[p] else None) for p in pressures])
        rows.append(["error % (fixed range)"] + [error(p, "model_fixed_N_per_m", "test_fixed_N_per_m")
                                                 for p in pressures])
        caption += ("; the model's FE loading path regressed over the same load range as the static tests "
                    "at that pressure (like for like), and below both over one fixed range, "
                    + ", ".join(f"{a}-{b} lbf" for a, b in sorted(fixed))
                    + " (table 5.2's load-control range; the FE path has points every 50 lbf)")
    return html_table(rows, ["spring rate, lbf/in (N/mm)"] + [_psi(p) for p in pressures], caption=caption)


def plot_load_deflection(tests: Sequence, rates: Sequence, path: Path, model_curves=()) -> Path:
    """Load vs deflection per pressure: loading and unloading paths, the regression line of the
    linear region, and the model's curve (fig. 5.7 style)."""
    plt = pyplot()
    pressures = sorted({round(t.pressure_Pa, 1) for t in tests} or {round(p, 1) for p, *_ in model_curves},
                       reverse=True)
    fig, axes = plt.subplots(1, len(pressures), figsize=(3.2 * len(pressures), 3.6), sharey=True,
                             squeeze=False)
    for ax, p in zip(axes[0], pressures):
        for t, r in zip(tests, rates):
            if round(t.pressure_Pa, 1) != p:
                continue
            style = "s" if t.condition == "static" else "."
            d, f = t.loading()
            (line,) = ax.plot(from_si(d, "in"), from_si(f, "lbf"), style, ms=3, label=f"session {t.session}")
            d, f = t.unloading()
            ax.plot(from_si(d, "in"), from_si(f, "lbf"), style, ms=3, mfc="none", alpha=0.5,
                    color=line.get_color())
            dd = np.array(r.deflection_range_m)
            ax.plot(from_si(dd, "in"), from_si(r.intercept_N + r.rate_N_per_m * dd, "lbf"), "k-", lw=0.8)
        for pm, d, f in model_curves:
            if abs(pm - p) < 100.0:
                ax.plot(from_si(np.asarray(d), "in"), from_si(np.asarray(f), "lbf"), "b-", lw=1.5, label="FE model")
        ax.set_title(_psi(p))
        ax.set_xlabel("deflection (in)")
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("load (lbf)")
    axes[0][0].legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def static_section(tests: Sequence, rates: Sequence, figdir: Path, relative_to: Path,
                   comparisons: Sequence = (), model_curves=(), notes: str = "",
                   synthetic: bool = False) -> Section:
    figdir.mkdir(parents=True, exist_ok=True)
    p = plot_load_deflection(tests, rates, figdir / "load_deflection_model_vs_test.png", model_curves)
    body = [table_5_3(rates, comparisons),
            html_table([[r.session, _psi(r.pressure_Pa), r.condition, r.rate_N_per_m / 1e3, r.r2,
                         f"{from_si(r.load_range_N[0], 'lbf'):.0f}..{from_si(r.load_range_N[1], 'lbf'):.0f}", r.n_points]
                        for r in rates],
                       ["session", "pressure", "condition", "rate (N/mm)", "R^2", "linear region (lbf)", "points"],
                       caption="Linear-region regressions (fig. 5.5)")]
    if notes:
        body.append(f"<p>{escape(notes)}</p>")
    return Section("Static load-deflection and spring rate (section 5.2)", "\n".join(body),
                   (Figure(str(p.relative_to(relative_to)),
                           "Load-deflection: loading (filled) and unloading (open) paths, regression over "
                           "the linear region (black), FE model (blue) where run (fig. 5.7 style)"),),
                   synthetic=synthetic)


def plot_inflation(result, path: str | Path) -> Path:
    """Figure 5.2(b): the inflated mid-surface against the PHB contour."""
    fig, plt = _figure()
    ax = fig.add_subplot(111)
    ax.plot(result.z0_m * 1e3, result.r0_m * 1e3, ":", color="grey", label="mid-surface, uninflated")
    ax.plot(result.z_m * 1e3, result.r_m * 1e3, "o-", ms=3, label=f"FE {result.mesh_kind}, inflated")
    ax.plot(result.phb_z_m * 1e3, result.phb_r_m * 1e3, "--", label="PHB (eq. 5.2)")
    ax.set_xlabel("z from the centre plane (mm)")
    ax.set_ylabel("r from the axle (mm)")
    ax.set_aspect("equal")
    ax.set_title(f"{from_si(result.pressure_Pa, 'psi'):.3g} psi: max difference on tread and sidewall "
                 f"{result.phb_max_rel_diff:.2%}")
    ax.legend(fontsize=8)
    return _save(fig, plt, path)


def _figure():
    plt = pyplot()
    return plt.figure(figsize=(6, 5)), plt


def _save(fig, plt, path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.stem}.tmp.png")
    fig.savefig(tmp, dpi=110, bbox_inches="tight")
    plt.close(fig)
    tmp.replace(path)
    return path


def plot_model_load_deflection(result, path: str | Path) -> Path:
    """Figure 5.7 (model side): load against deflection per pressure, with the spring rate."""
    fig, plt = _figure()
    ax = fig.add_subplot(111)
    for c in result.cases:
        ax.plot(c.deflection_m * 1e3, c.load_N, "o-", ms=3,
                label=f"{from_si(c.pressure_Pa, 'psi'):.3g} psi: {c.spring_rate_N_per_m / 1e3:.1f} N/mm "
                      f"({from_si(c.spring_rate_N_per_m, 'lbf/in'):.0f} lbf/in), R^2 {c.r2:.4f}")
    ax.set_xlabel("deflection (mm)")
    ax.set_ylabel("load (N)")
    ax.legend(fontsize=7)
    return _save(fig, plt, path)


def plot_contact(case, path: str | Path) -> Path:
    """Figure 5.10(a): contact pressure at the tread nodes at the maximum load."""
    fig, plt = _figure()
    ax = fig.add_subplot(111)
    on = case.contact_pressure_Pa > 0
    sc = ax.scatter(case.contact_x_m[on] * 1e3, case.contact_y_m[on] * 1e3,
                    c=from_si(case.contact_pressure_Pa[on], "psi"), s=12, cmap="viridis")
    fig.colorbar(sc, ax=ax, label="contact pressure (psi)")
    ax.set_xlabel("X forward (mm)")
    ax.set_ylabel("Y along the axle (mm)")
    ax.set_aspect("equal")
    ax.set_title(f"{from_si(case.pressure_Pa, 'psi'):.3g} psi, {from_si(case.load_N[-1], 'lbf'):.0f} lbf: centre "
                 f"{from_si(case.centre_pressure_Pa[-1], 'psi'):.2f} psi")
    return _save(fig, plt, path)


def inflation_figure(result, out_dir: str | Path) -> Path:
    """:func:`plot_inflation` of an InflationResult, beside its VTU in ``out_dir``."""
    return plot_inflation(result, Path(out_dir) / f"{inflation_stem(result)}.png")


def deflection_figures(result, out_dir: str | Path) -> list[Path]:
    """The contact pressure map of each pressure and the load-deflection curves of a
    LoadDeflectionResult, beside its VTU files in ``out_dir``."""
    out = Path(out_dir)
    files = [plot_contact(c, out / f"{deflect_stem(c)}_contact.png") for c in result.cases]
    return files + [plot_model_load_deflection(result, out / "load_deflection.png")]


def cards_table(cards: dict, rule: str = "") -> str:
    """The material card of each region and its origin (``TireModel.card_summary()``)."""
    rows = [[region, c["card"], c["model"], ", ".join(f"{k} {v:.4g}" for k, v in c["parameters"].items()),
             CardOrigin.from_dict(c["origin"]).describe()] for region, c in cards.items()]
    return html_table(rows, ["region", "card", "model", "parameters (SI)", "origin"],
                      caption="Material cards of the FE tire and where they came from"
                              + (f" (rule: {rule})" if rule else ""))


def fe_tire_section(inflation, result, figures: Sequence[Figure], reference=None, card_rule: str = "",
                    ring: str = "", weighed_kg: float | None = None,
                    published: dict[str, float] | None = None) -> Section:
    """Inflation and the virtual load-deflection test (sections 5.1-5.2) of an InflationResult
    and a LoadDeflectionResult, with the cards' origins; ``reference``: the same test with the
    model file's (published) cards, beside it where it ran; ``weighed_kg`` and ``published``
    (the study's own results): the model file's ([tire] weighed, [published]), shown beside the
    model's where given."""
    published = published or {}
    p_max = max(float(c.load_N[-1]) for c in result.cases)
    rows = [[_psi(c.pressure_Pa), c.spring_rate_N_per_m / 1e3, from_si(c.spring_rate_N_per_m, "lbf/in"),
             c.r2, f"{c.regression} {from_si(c.linear_range_N[0], 'lbf'):.0f}..{from_si(c.linear_range_N[1], 'lbf'):.0f}",
             from_si(float(c.centre_pressure_Pa[-1]), "psi"), float(c.footprint_area_m2[-1]) * 1e4,
             c.sidewall_max_principal_strain, c.n_dofs, sum(c.iterations_per_step), c.time_s]
            for c in result.cases]
    fitted = any(c["origin"]["how"] == "fitted" for c in result.cards.values())
    label = "fitted cards" if fitted else "model file cards"
    body = [f"<p>Wedge inflation at {_psi(inflation.pressure_Pa)}: carcass mid-surface against the PHB "
            f"contour, max relative difference {inflation.phb_max_rel_diff:.2%} on tread and sidewall"
            + (f" (study: {100 * published['phb_max_difference']:.1f} %)" if "phb_max_difference" in published else "")
            + f". Model mass {result.mass_kg:.3f} kg"
            + (f" (weighed {weighed_kg:.2f} kg)" if weighed_kg is not None else " (no weighed tire given)")
            + f". FE engine: {escape(result.engine)}.</p>",
            cards_table(result.cards, card_rule),
            html_table(rows, ["P", "rate (N/mm)", "rate (lbf/in)", "R^2", "regression (lbf)",
                              f"centre pressure at {from_si(p_max, 'lbf'):.0f} lbf (psi)", "footprint (cm^2)",
                              "sidewall max principal strain", "DOFs", "Newton iterations", "time (s)"],
                       caption=f"Virtual load-deflection test (table 5.2 steps), {label}"
                               + (f"; ring: {escape(ring)}" if ring else ""))]
    if reference is not None:
        ref = {round(c.pressure_Pa, 1): c.spring_rate_N_per_m for c in reference.cases}
        body.append(html_table(
            [[_psi(c.pressure_Pa), c.spring_rate_N_per_m / 1e3,
              ref[round(c.pressure_Pa, 1)] / 1e3 if round(c.pressure_Pa, 1) in ref else "-",
              f"{difference_percent(c.spring_rate_N_per_m, ref[round(c.pressure_Pa, 1)]):+.1f}"
              if round(c.pressure_Pa, 1) in ref else "-"] for c in result.cases],
            ["P", "rate, fitted cards (N/mm)", "rate, published cards (N/mm)", "fitted vs published %"],
            caption="Spring rates from the cards the specimen stages fitted, beside those from the "
                    "study's published values (the model file's cards, tables 4.1-4.2); the "
                    f"published-card run only at {', '.join(_psi(p) for p in sorted(ref))} to save "
                    "its FE cost"))
    origin = ("Predicted from the specimen-level cards above (fitted regions: their dataset and hash); "
              if fitted else
              "Predicted from the model file's cards above (no specimen stage handed on a fitted card); ")
    body.append(f"<p>{escape(origin + MASS_NOTE)}</p>")
    return Section("FE tire: inflation and virtual load-deflection (sections 5.1-5.2)", "\n".join(body),
                   tuple(figures), synthetic=inflation.provenance.synthetic,
                   provenance=result.provenance.to_dict())
