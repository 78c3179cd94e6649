"""Static tire section of the report: spring rates (table 5.3 layout) and load-deflection curves
(figs. 5.4, 5.5, 5.7 style) from LoadDeflectionTest / SpringRate records, with the FE model's
predictions beside them when the model was run."""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from ..units import from_si
from . import Figure, Section, escape, html_table

PSI = "psi"


def _psi(p_Pa: float) -> str:
    return f"{from_si(p_Pa, PSI):.0f} psi"


def table_5_3(rates: Sequence, model: dict[float, float] | None = None) -> str:
    """Rows: each session, the average of the static sessions, the model and its error (%);
    columns: pressures (high to low, as table 5.3). Spring rates in lbf/in (N/mm)."""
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
    if model:
        near = {p: next((k for q, k in model.items() if abs(q - p) < 100.0), None) for p in pressures}
        rows.append(["model simulation"] + [cell(near[p]) for p in pressures])
        rows.append(["error %"] + ["-" if near[p] is None or avg[p] is None else
                                   f"{100 * (near[p] / avg[p] - 1):+.1f}" for p in pressures])
    return html_table(rows, ["spring rate, lbf/in (N/mm)"] + [_psi(p) for p in pressures],
                      caption="Tire spring rates (table 5.3 layout): regression slope over the linear "
                              "region of the loading path")


def plot_load_deflection(tests: Sequence, rates: Sequence, path: Path, model_curves=()) -> Path:
    """Load vs deflection per pressure: loading and unloading paths, the regression line of the
    linear region, and the model's curve (fig. 5.7 style)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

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
                   model_rates: dict[float, float] | None = None, model_curves=(), notes: str = "",
                   synthetic: bool = False) -> Section:
    figdir.mkdir(parents=True, exist_ok=True)
    p = plot_load_deflection(tests, rates, figdir / "load_deflection_model_vs_test.png", model_curves)
    body = [table_5_3(rates, model_rates),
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
