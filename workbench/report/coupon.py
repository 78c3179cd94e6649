"""Report section of the coupon stage: table 4.2, fig. 4.17-style calibration curves with the
mean and SD of the residuals, and the TC45D and planar predictions. Renders records only."""

from __future__ import annotations

from pathlib import Path

from . import Figure, Section, escape, html_table

#: the study's table 4.2 (in^2, in, psi) in SI
STUDY_CORD = {"area_m2": 2.826e-7, "spacing_m": 8.382e-4, "E_Pa": 3.415e9}


def plot_curves(curves, simulations: dict, path: str | Path, fits=None) -> Path:
    """Load vs displacement per coupon type: test curves (points) and virtual tests (lines)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(dict.fromkeys([c.coupon for c in curves] + list(simulations)))
    fig, axes = plt.subplots(1, len(names), figsize=(4.2 * len(names), 3.6), squeeze=False)
    for ax, name in zip(axes[0], names):
        for cv in (c for c in curves if c.coupon == name):
            ax.plot(cv.displacement_m * 1e3, cv.force_N, ".", ms=1.5, label=cv.specimen)
        if name in simulations:
            sim = simulations[name]
            ax.plot(sim.displacement_m * 1e3, sim.force_N, "k-", lw=1.5,
                    label=f"FE, E = {sim.cord_modulus_Pa / 1e6:.0f} MPa")
        stats = [f for f in (fits or ()) if f.coupon == name]
        if stats:
            ax.text(0.04, 0.96, "\n".join(f"{f.specimen}: MR {f.residual_mean_N:.2f} N, "
                                          f"STD {f.residual_sd_N:.2f} N" for f in stats),
                    transform=ax.transAxes, va="top", fontsize=7)
        ax.set_title(name)
        ax.set_xlabel("displacement (mm)")
        ax.set_ylabel("load (N)")
        ax.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def coupon_section(fit, predictions: dict, curves, outdir: str | Path,
                   prediction_fits=()) -> Section:
    """The coupon section from an :class:`~workbench.coupon.inverse.InverseResult`, the
    prediction :class:`~workbench.coupon.virtual.CouponResult` s, the measured curves and the
    predictions' residual statistics (:func:`workbench.coupon.inverse.prediction_fits`)."""
    outdir = Path(outdir)
    lo, hi = fit.interval95_Pa()
    table42 = html_table(
        [["cross-section area (mm^2)", STUDY_CORD["area_m2"] * 1e6, fit.cord_area_m2 * 1e6],
         ["spacing (mm)", STUDY_CORD["spacing_m"] * 1e3, fit.cord_spacing_m * 1e3],
         ["elastic modulus (MPa)", STUDY_CORD["E_Pa"] / 1e6,
          f"{fit.cord_modulus_Pa / 1e6:.1f} +/- {fit.cord_modulus_stderr_Pa / 1e6:.1f} "
          f"(95 %: {lo / 1e6:.1f} - {hi / 1e6:.1f}; between curves +/- "
          f"{fit.between_curve_stderr_Pa / 1e6:.1f})"],
         ["ply thickness (mm)", "-", fit.ply_thickness_m * 1e3]],
        ["parameter", "study (table 4.2)", "this fit"],
        caption="Table 4.2: parameters of the reinforcement cords")
    fits = html_table([[f.coupon, f.specimen, f.residual_mean_N, f.residual_sd_N, f.n_points,
                        f.modulus_estimate_Pa / 1e6] for f in fit.curve_fits],
                      ["coupon", "specimen", "mean residual MR (N)", "SD of residual STD (N)",
                       "points", "modulus from this curve alone (MPa)"],
                      caption="Fig. 4.17 statistics: model minus test")
    calib = plot_curves([c for c in curves if c.coupon in fit.fitted], fit.fitted,
                        outdir / "coupon_calibration.png", fit.curve_fits)
    pred = plot_curves([c for c in curves if c.coupon in predictions], predictions,
                       outdir / "coupon_predictions.png", prediction_fits)
    rows = []
    for name, res in predictions.items():
        sensors = ", ".join(f"{k}: {v[-1]:.4f}" for k, v in res.sensor_strain.items())
        rows.append([name, res.test, res.displacement_m[-1] * 1e3, res.force_N[-1], sensors])
    pred_fits = html_table([[f.coupon, f.specimen, f.residual_mean_N, f.residual_sd_N,
                             f.n_points] for f in prediction_fits],
                           ["coupon", "specimen", "MR (N)", "STD (N)", "points"],
                           caption="Predictions against the tests: model minus test")
    body = (f"<p>Cord modulus from TC0D and TC90D jointly (eqs. 4.30-4.31), "
            f"objective {fit.objective_N2:.4g} N^2 over {len(fit.curve_fits)} curves, "
            f"{fit.n_simulations} virtual tests. The standard error comes from the residuals "
            f"(load noise) only; specimen-to-specimen scatter (cord angles, thickness) is a "
            f"model error it does not cover: the spread of the per-curve estimates gives the "
            f"'between curves' standard error.</p>" + table42 + fits
            + html_table(rows, ["coupon", "test", "displacement (mm)", "load (N)",
                                "axial surface strain at sensors"],
                         caption="Predictions with the fitted modulus (section 4.4.3)")
            + (pred_fits if prediction_fits else "")
            + f"<p>{escape('Surface strain: tread face, on the axis (table 4.3 sensor points).')}</p>")
    return Section(title="Coupons: cord modulus by inverse FE (sections 4.4.2-4.4.3)",
                   body_html=body,
                   figures=(Figure(calib.name, "Calibration: TC0D and TC90D, test vs FE (fig. 4.17)"),
                            Figure(pred.name, "Predictions: TC45D uniaxial and planar tension")),
                   synthetic=fit.synthetic or any(c.synthetic for c in curves),
                   provenance={"inverse": fit.provenance.key()})
