"""Rubber section of the report: table 4.1 and figures 4.10-4.12 from MaterialFit records."""

from __future__ import annotations

import contextlib
from pathlib import Path
from typing import Sequence

import numpy as np

from ..materials.fit import MaterialFit
from . import Figure, Section, escape, html_table
from .figures import pyplot

MODE_STYLE = {"uniaxial": "C0", "planar": "C1", "equibiaxial": "C2"}


@contextlib.contextmanager
def _axes(path: Path, xlabel: str, ylabel: str, height: float = 4.4, legend_size: int = 8):
    """A figure with one axes; labelled, gridded and saved to ``path`` on exit."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.4, height))
    try:
        yield ax
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=legend_size)
        fig.tight_layout()
        fig.savefig(path, dpi=120)
    finally:
        plt.close(fig)


def _label(fit: MaterialFit) -> str:
    return f"{fit.model}" + ("" if fit.stable else " (UNSTABLE)")


def plot_stress_stretch(fits: Sequence[MaterialFit], path: Path, extend_to: float | None = None) -> Path:
    """Nominal stress vs stretch: data of every mode and each model's curve (fig. 4.12)."""
    with _axes(path, "stretch λ", "nominal stress (MPa)", legend_size=7) as ax:
        _stress_stretch(ax, fits, extend_to)
    return path


def _stress_stretch(ax, fits, extend_to):
    shown = set()
    for c in fits[0].curves:
        key = (c.mode, c.label)
        if key in shown:
            continue
        shown.add(key)
        ax.plot(c.stretch, np.asarray(c.nominal_stress_Pa) / 1e6, ".", ms=3,
                color=MODE_STYLE[c.mode], alpha=0.5)
    modes = sorted({c.mode for c in fits[0].curves})
    for fit in fits:
        model = fit.get_model()
        hi = extend_to or fit.stretch_range[1]
        lam = np.linspace(1.0, hi, 200)
        for mode in modes:
            ax.plot(lam, model.nominal_stress(mode, lam, **fit.values) / 1e6, "-", lw=1.2,
                    label=f"{_label(fit)}, {mode}")


def plot_mooney_rivlin(fits: Sequence[MaterialFit], path: Path) -> Path:
    """Mooney-Rivlin plot (eq. 4.25): T / 2(λ - λ^-2) against 1/λ, data and models (fig. 4.10b)."""
    with _axes(path, "1/λ", "T / 2(λ - λ⁻²) (MPa)") as ax:
        mr = next((f.mooney_rivlin for f in fits if f.mooney_rivlin is not None), None)
        if mr is not None:
            ax.plot(mr.inverse_stretch, mr.reduced_stress_Pa / 1e6, ".", ms=3, color="C3", label="test data")
        for fit in fits:
            if fit.mooney_rivlin is not None:
                ax.plot(fit.mooney_rivlin.inverse_stretch, fit.mooney_rivlin.model_reduced_stress_Pa / 1e6,
                        "-", label=_label(fit))
    return path


def plot_residuals(fits: Sequence[MaterialFit], path: Path) -> Path:
    """Residual T_test - T_model against stretch, each model."""
    with _axes(path, "stretch λ", "residual (MPa)", height=3.6) as ax:
        for fit in fits:
            model = fit.get_model()
            for c in fit.curves:
                r = np.asarray(c.nominal_stress_Pa) - model.nominal_stress(c.mode, c.stretch, **fit.values)
                ax.plot(c.stretch, r / 1e6, ".", ms=2,
                        label=f"{fit.model}, {c.mode}" if c is fit.curves[0] else None)
        ax.axhline(0, color="k", lw=0.6)
    return path


def plot_fits(fits: Sequence[MaterialFit], outdir: Path, prefix: str = "materials") -> list[Path]:
    outdir.mkdir(parents=True, exist_ok=True)
    return [plot_stress_stretch(fits, outdir / f"{prefix}_stress_stretch.png"),
            plot_mooney_rivlin(fits, outdir / f"{prefix}_mooney_rivlin.png"),
            plot_residuals(fits, outdir / f"{prefix}_residuals.png")]


def table_4_1(fits: Sequence[MaterialFit]) -> str:
    """Table 4.1 layout: coefficients (MPa), residual mean and SD (MPa), stability."""
    names = []
    for f in fits:
        names += [n for n in f.parameters if n not in names]
    rows = []
    for f in fits:
        rows.append([f.model] + [f"{f.parameters[n].value / 1e6:.4g}" + (
            f" ± {f.parameters[n].stderr / 1e6:.2g}" if f.parameters[n].stderr else "")
            if n in f.parameters else "N/A" for n in names]
            + [f.residual_mean_Pa / 1e6, f.residual_sd_Pa / 1e6,
               "yes" if f.stable else "NO", f"{f.stability.stability_range[0]:.3g}..{f.stability.stability_range[1]:.3g}"])
    return html_table(rows, ["model"] + [f"{n} (MPa)" for n in names] +
                      ["mean of residual (MPa)", "SD of residual (MPa)", "Drucker stable", "stable stretch range"],
                      caption="Hyperelastic fits (table 4.1 layout); residual = test - model")


def materials_section(fits: Sequence[MaterialFit], figdir: Path, relative_to: Path,
                      lesson: MaterialFit | None = None, scatter_html: str = "",
                      notes: str = "") -> Section:
    """Build the rubber section: table 4.1, figures 4.10-4.12, and the fig. 4.11 lesson."""
    figs = [Figure(str(p.relative_to(relative_to)), cap) for p, cap in zip(
        plot_fits(fits, figdir), ("Stress-stretch data and fitted models (fig. 4.12 style)",
                                  "Mooney-Rivlin plot, eq. 4.25 (fig. 4.10 style)",
                                  "Residuals test - model"))]
    body = [table_4_1(fits)]
    for f in fits:
        for w in f.warnings():
            body.append(f"<p class='warn'>{escape(f.model)}: {escape(w)}</p>")
    if lesson is not None:
        p = plot_stress_stretch([lesson], figdir / "materials_small_range_lesson.png",
                                extend_to=max(f.stretch_range[1] for f in fits))
        figs.append(Figure(str(p.relative_to(relative_to)),
                           f"{lesson.model} fitted to stretch {lesson.stretch_range[0]:.3g}.."
                           f"{lesson.stretch_range[1]:.3g} only, extrapolated (fig. 4.11 lesson)"))
        verdict = ("flagged unstable: non-physical beyond its fitted range" if not lesson.stable
                   else "stable over its check range")
        body.append(f"<p>Fig. 4.11 lesson: {escape(lesson.model)} fitted to stretch below "
                    f"{lesson.stretch_range[1]:.3g} only is <b>{verdict}</b> (stable stretch range "
                    f"{lesson.stability.stability_range[0]:.3g}..{lesson.stability.stability_range[1]:.3g}).</p>")
    if scatter_html:
        body.append(scatter_html)
    if notes:
        body.append(f"<p>{escape(notes)}</p>")
    synthetic = any(f.provenance.synthetic for f in fits)
    return Section("Rubber: hyperelastic fits (section 4.4.1)", "\n".join(body), tuple(figs),
                   synthetic=synthetic, provenance=fits[0].provenance.to_dict())
