"""Report section "FE model vs flat-track tests": the study's validation of the steady rolling
FE tire (sections 6.4-6.5): table 6.4 per condition, figures 6.8-6.11 (Fy and Mz against the
slip angle, Fx against the slip ratio, FE and test overlaid at each load; the residual plots),
the stick fraction of the contact at each point, the footprint's contact pressure maps (figure
6.12: static, free rolling, cornering, drive), free rolling, and the Magic Formula fit of the FE
sweeps (a ``.tir`` from specimen tests alone).

Renders records only: :class:`~workbench.validation.fe_validation.FEValidation`, the FE and test
:class:`~workbench.metrics.curves.SlipSweep` records and the rolling summaries
(:meth:`~workbench.tire.roll.RollingResult.summary`). The heading and every figure say SYNTHETIC
where the test data are synthetic; the section states mu and its source.
"""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from ..units import from_si
from . import Figure, Section, escape, html_table
from .comparison import comparison_figures, table_6_4
from .figures import SLIP_AXIS_LABEL, load_text, pyplot, save_figure, synthetic_tag
from .ttc import fit_table

TITLE = "FE model vs flat-track tests"


def free_rolling_table(rolling: Sequence[dict]) -> str:
    """Free rolling and the FE's own slip stiffnesses (table 6.4's slopes at zero slip) per condition."""
    rows = []
    for s in rolling:
        f = s["free_rolling"]
        static = [m for m in s.get("contact_maps", ()) if m["label"] == "static"]
        rows.append([from_si(s["pressure_Pa"], "psi"), load_text(s["load_N"]), f["omega_rad_s"],
                     f["effective_radius_m"] * 1e3, from_si(f["effective_radius_m"], "in"),
                     f["loaded_radius_m"] * 1e3, f["torque_Nm"],
                     static[0]["centre_pressure_Pa"] / 1e3 if static else "-",
                     "-" if s.get("cornering_stiffness_N_per_deg") is None else s["cornering_stiffness_N_per_deg"],
                     "-" if s.get("longitudinal_stiffness_N") is None else s["longitudinal_stiffness_N"],
                     s.get("n_dofs", "-"), s.get("time_s", "-")])
    return html_table(rows, ["P [psi]", "L", "omega_0 [rad/s]", "R_e [mm] (eq. 6.2)", "R_e [in]", "R_L [mm]",
                             "axle torque [N m]", "static centre pressure [kPa]",
                             "C_alpha FE, central [N/deg]", "C_x FE, central [N]",
                             "DOFs", "wall time [s]"],
                      caption="Free rolling (SAE J670: omega_0 < 0 rolls forward) and the FE's slip "
                              "stiffnesses from its smallest slips on both sides of zero")


def overlay_figures(fe: Sequence, tests: Sequence, out_dir: str | Path, synthetic: bool,
                    stem: str = "rolling") -> list[Figure]:
    """Per load: Fy and Mz against SA, Fx against SR (and S_X), FE points and line over the
    matching test curves (figs. 6.8(b), 6.9(a, b), 6.10, 6.11(a, b) style)."""
    plt = pyplot()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    figures = []
    for load in sorted({round(s.load_N, 1) for s in fe}):
        at = [s for s in fe if round(s.load_N, 1) == load]
        panels = [(s, what) for s in at for what in ("force", "mz")
                  if what == "force" or len(s.mz_Nm) == len(s.slip)]
        fig, axes = plt.subplots(1, len(panels), figsize=(4.6 * len(panels), 4), squeeze=False)
        for ax, (s, what) in zip(axes.flat, panels):
            match = next((t for t in tests if s.same_condition(t)), None)
            y = (lambda c: c.force_N) if what == "force" else (lambda c: c.mz_Nm)
            if match is not None and (what == "force" or len(match.mz_Nm) == len(match.slip)):
                ax.plot(match.slip, y(match), "k.-", ms=3, lw=1, label=f"test ({match.source}, {match.direction})")
            ax.plot(s.slip, y(s), "mo-", ms=4, lw=1.2, label="FE (steady state)")
            ax.set_xlabel(SLIP_AXIS_LABEL[s.slip_quantity])
            ax.set_ylabel("Mz [N m] (SAE J670)" if what == "mz" else f"{s.force_quantity[:2].upper()} [N] (SAE J670)")
            ax.set_title(f"{s.test}, L = {load_text(s.load_N)}" + ("" if match is not None else ": NO TEST CURVE"), fontsize=9)
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7)
        fig.suptitle(f"{synthetic_tag(synthetic)}FE model vs flat-track tests at P = "
                     f"{from_si(at[0].pressure_Pa, 'psi'):.1f} psi, L = {load_text(load)}, IA = 0", fontsize=10)
        fig.tight_layout()
        figures.append(save_figure(fig, out, f"{stem}_{from_si(load, 'lbf'):.0f}lbf.png",
                             f"{synthetic_tag(synthetic)}Fy and Mz against the slip angle, Fx against the slip ratio "
                             f"at L = {load_text(load)}: FE and test overlaid (figs. 6.8-6.11 style)."))
        plt.close(fig)
    return figures


def stick_figure(rolling: Sequence[dict], out_dir: str | Path, stem: str = "rolling") -> Figure | None:
    """The fraction of contact nodes that stick against the slip (the stick/slip of fig. 6.12)."""
    if not any(s["sweep"] for s in rolling):
        return None
    plt = pyplot()
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(9, 3.6))
    for s in rolling:
        omega0 = s["free_rolling"]["omega_rad_s"]
        corner = sorted((p for p in s["sweep"] if p["omega_rad_s"] == omega0), key=lambda p: p["slip_angle_deg"])
        drive = sorted((p for p in s["sweep"] if p["slip_angle_deg"] == 0.0), key=lambda p: p["sx_sae"])
        a1.plot([p["slip_angle_deg"] for p in corner], [p["sticking_fraction"] for p in corner], "o-",
                label=f"L = {load_text(s['load_N'])}")
        a2.plot([p["sx_sae"] for p in drive], [p["sticking_fraction"] for p in drive], "o-",
                label=f"L = {load_text(s['load_N'])}")
    a1.set_xlabel(SLIP_AXIS_LABEL["slip_angle_deg"])
    a2.set_xlabel(SLIP_AXIS_LABEL["sx_sae"])
    for ax in (a1, a2):
        ax.set_ylabel("sticking fraction of the contact")
        ax.set_ylim(-0.02, 1.02)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    return _finish(fig, out_dir, f"{stem}_stick.png",
                   "FE contact: stick against slip (cornering at omega_0; drive/brake at SA = 0)",
                   "Fraction of the FE contact nodes in the stick region at each rolling point "
                   "(the footprints of fig. 6.12 are the contact-map figure; every point's field is in "
                   "the VTU files of `workbench tire roll --out`).")


def _finish(fig, out_dir, name: str, title: str, caption: str) -> Figure:
    """Title, save and close a figure of this section."""
    fig.suptitle(title, fontsize=9)
    figure = save_figure(fig, Path(out_dir), name, caption)
    pyplot().close(fig)
    return figure


def contact_map_figure(rolling: Sequence[dict], out_dir: str | Path, stem: str = "rolling") -> Figure | None:
    """Figure 6.12: the contact pressure in the footprint of each map of each load (static,
    free rolling, cornering, drive), one colour scale per load; sticking nodes ringed."""
    rows = [s for s in rolling if s.get("contact_maps")]
    if not rows:
        return None
    plt = pyplot()
    n = max(len(s["contact_maps"]) for s in rows)
    fig, axes = plt.subplots(len(rows), n, figsize=(2.6 * n + 1.0, 2.9 * len(rows)), squeeze=False)
    for row, s in zip(axes, rows):
        top = max(max(m["pressure_Pa"]) for m in s["contact_maps"]) / 1e3
        for ax, m in zip(row, s["contact_maps"]):
            x, y = np.asarray(m["x_m"]) * 1e3, np.asarray(m["y_m"]) * 1e3
            sc = ax.scatter(y, x, c=np.asarray(m["pressure_Pa"]) / 1e3, s=14, cmap="viridis", vmin=0, vmax=top)
            stick = np.asarray(m["sticking"], bool)
            ax.scatter(y[stick], x[stick], s=26, facecolors="none", edgecolors="k", linewidths=0.5)
            slip = f"SA {m['slip_angle_deg']:+g} deg" if m["label"] == "cornering" else \
                (f"S_X {m['sx_sae']:+.3g}" if m["label"] == "drive" else "")
            ax.set_title(f"{m['label']} {slip}\nL = {load_text(s['load_N'])}, centre "
                         f"{m['centre_pressure_Pa'] / 1e3:.0f} kPa", fontsize=7)
            ax.set_aspect("equal")
            ax.set_xlabel("Y (mm)", fontsize=7)
            ax.set_ylabel("X forward (mm)", fontsize=7)
            ax.tick_params(labelsize=6)
        for ax in row[len(s["contact_maps"]):]:
            ax.axis("off")
        fig.colorbar(sc, ax=list(row), shrink=0.8, label="contact pressure (kPa)")
    return _finish(fig, out_dir, f"{stem}_contact_maps.png",
                   "FE contact pressure in the footprint (fig. 6.12); ringed nodes stick",
                   "Contact pressure of the FE footprint: static (mu = 0), free rolling, the first "
                   "cornering and drive points of the sweeps (figure 6.12's conditions); nodes in the "
                   "stick region of the regularised friction are ringed.")


def rolling_section(validation, fe: Sequence, tests: Sequence, out_dir: str | Path,
                    rolling: Sequence[dict] = (), fit=None, tir: str | None = None, notes: str = "",
                    figure_prefix: str = "") -> Section:
    """The section (module docstring). ``rolling``: the rolling summaries; ``fit`` / ``tir``: the
    MF fit of the FE sweeps and its file; ``figure_prefix``: prepended to the figures' paths
    (the figures folder relative to the report)."""
    synthetic = validation.test_synthetic or any(s.provenance.synthetic for s in fe)
    tests_synthetic = validation.test_synthetic or any(t.source == "synthetic" or t.provenance.synthetic
                                                            for t in tests)
    parts = [f"<p>The FE tire rolled at steady state (section 6.5: inflation, static footprint at the "
             f"load with mu = 0, friction ramped to mu, free rolling, then continuation in slip angle "
             f"and in slip ratio) against the flat-track curves of the same pressure, load and camber. "
             f"Tire-road friction mu = {validation.mu:.4g}, from {escape(validation.mu_source)}.</p>"]
    if tests_synthetic:
        parts.append("<p class=\"synthetic\">The flat-track test data are SYNTHETIC (generated from a "
                     "made-up Magic Formula tire, not measured): the statistics below compare the FE "
                     "model with generated curves, not with the Hoosier LC0's tests.</p>")
    if notes:
        parts.append(f"<p>{escape(notes)}</p>")
    if rolling:
        parts.append(free_rolling_table(rolling))
    if validation.comparisons:
        parts.append(table_6_4([c.summary() for c in validation.comparisons], model="FE", test="test",
                               caption="Table 6.4: the FE tire's steady-state response against the flat-track "
                                       "tests (FE is the study's simulation, the test curve its test)"))
    if validation.missing:
        parts.append("<p class=\"warn\">Not compared:</p><ul>"
                     + "".join(f"<li>{escape(m)}</li>" for m in validation.missing) + "</ul>")
    out = Path(out_dir)
    figures = overlay_figures(fe, tests, out, tests_synthetic)
    figures += comparison_figures([c.comparison for c in validation.comparisons], out, "rolling_residuals",
                                  tests_synthetic)
    for extra in (stick_figure(rolling, out), contact_map_figure(rolling, out)) if rolling else ():
        if extra is not None:
            figures.append(extra)
    if fit is not None:
        parts.append("<p>Magic Formula fitted to the FE sweeps (not to tire tests): a property file "
                     "derived from the specimen tests alone" + (f", written to {escape(tir)}" if tir else "")
                     + ".</p>")
        parts.append(fit_table(fit))
    figures = [Figure(f"{figure_prefix}{f.path}", f.caption) for f in figures]
    prov = {"mu": validation.mu, "mu_source": validation.mu_source,
            "inputs": sorted(set(validation.provenance.inputs))}
    return Section(title=("SYNTHETIC DATA: " if synthetic or tests_synthetic else "") + TITLE,
                   body_html="\n".join(parts), figures=tuple(figures), synthetic=synthetic or tests_synthetic,
                   provenance=prov)
