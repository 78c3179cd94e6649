"""Report section of the coupon stage: table 4.2, fig. 4.17-style calibration curves with the
mean and SD of the residuals, and the TC45D and planar predictions. Renders records only."""

from __future__ import annotations

from pathlib import Path

from ..materials.card import PublishedValues
from . import Figure, Section, escape, html_table

#: the [published] keys of the cord card that table 4.2 shows, and their dimensions
PUBLISHED_CORD = {"area": "area", "spacing": "length", "E": "pressure"}


def plot_curves(curves, simulations: dict, path: str | Path, fits=None) -> Path:
    """Load vs displacement per coupon type: test curves (points) and virtual tests (lines)."""
    import matplotlib  # heavy (about 1 s): only when a figure is drawn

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


def coupon_section(fit, predictions: dict, curves, outdir: str | Path, published: PublishedValues,
                   prediction_fits=()) -> Section:
    """The coupon section from an :class:`~workbench.coupon.inverse.InverseResult`, the
    prediction :class:`~workbench.coupon.virtual.CouponResult` s, the measured curves, the
    study's cord values (the cord card's [published] table, keys :data:`PUBLISHED_CORD`) and the
    predictions' residual statistics (:func:`workbench.coupon.inverse.prediction_fits`)."""
    outdir = Path(outdir)
    lo, hi = fit.interval95_Pa()
    study = published.values_si
    table42 = html_table(
        [["cross-section area (mm^2)", study["area"] * 1e6, fit.cord_area_m2 * 1e6],
         ["spacing (mm)", study["spacing"] * 1e3, fit.cord_spacing_m * 1e3],
         ["elastic modulus (MPa)", study["E"] / 1e6,
          f"{fit.cord_modulus_Pa / 1e6:.1f} (joint fit); specimens combined "
          f"{fit.specimen_modulus_Pa / 1e6:.1f} +/- {fit.specimen_stderr_Pa / 1e6:.1f}, 95 % "
          f"{lo / 1e6:.1f} - {hi / 1e6:.1f} with the specimens' scatter (residual-only SE "
          f"{fit.cord_modulus_stderr_Pa / 1e6:.1f}: measurement noise only, far too narrow; "
          f"between curves +/- {fit.between_curve_stderr_Pa / 1e6:.1f})"],
         ["ply thickness (mm)", "-", fit.ply_thickness_m * 1e3]],
        ["parameter", f"study ({published.source})", "this fit"],
        caption=f"Table 4.2: parameters of the reinforcement cords (study values: [published] of "
                f"{published.path})")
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
    synthetic_tests = any(c.synthetic for c in curves)
    pred_fits = html_table([[f.coupon, f.specimen, f.residual_mean_N, f.residual_sd_N,
                             f.n_points] for f in prediction_fits],
                           ["coupon", "specimen", "MR (N)", "STD (N)", "points"],
                           caption="Predictions against the tests: model minus test"
                           + (" (identifiability on synthetic coupons, not a validation)"
                              if synthetic_tests else ""))
    identifiability = (
        "<p><b>What the predictions show.</b> The test curves here are SYNTHETIC (the bundled "
        "coupons are generated by this same FE model, with specimen scatter and noise): the "
        "agreement shows that the inverse fit recovers the cord modulus the data were made with "
        "and predicts the other coupons of the same model (identifiability of the fit), not that "
        "the FE model describes real coupons. That needs measured curves.</p>"
        if synthetic_tests else "")
    loose = [(name, s) for name, res in {**fit.fitted, **predictions}.items()
             for s in (res.solver or {}).get("loose_steps", [])]
    newton = ("<p>Newton steps accepted above the tolerance (a fresh tangent no longer halved "
              "the residual; module workbench.fe.solver): "
              + ("; ".join(f"{escape(n)} step {s['step']} at load factor {s['load_factor']:.3g}, "
                           f"residual {s['residual_rel']:.3g} ({s['ratio']:.0f} x rtol)"
                           for n, s in loose) if loose else "none")
              + ".</p>")
    body = (f"<p>Cord modulus from TC0D and TC90D jointly (eqs. 4.30-4.31), "
            f"objective {fit.objective_N2:.4g} N^2 over {len(fit.curve_fits)} curves, "
            f"{fit.n_simulations} virtual tests. The standard error comes from the residuals "
            f"(load noise) only; specimen-to-specimen scatter (cord angles, thickness) is a "
            f"model error it does not cover: the spread of the per-curve estimates gives the "
            f"'between curves' standard error.</p>" + table42 + fits
            + html_table(rows, ["coupon", "test", "displacement (mm)", "load (N)",
                                "axial surface strain at sensors"],
                         caption="Predictions with the fitted modulus (section 4.4.3)")
            + (pred_fits if prediction_fits else "") + identifiability + newton
            + f"<p>{escape('Surface strain: tread face, on the axis (table 4.3 sensor points).')}</p>")
    return Section(title="Coupons: cord modulus by inverse FE (sections 4.4.2-4.4.3)",
                   body_html=body,
                   figures=(Figure(calib.name, "Calibration: TC0D and TC90D, test vs FE (fig. 4.17)"),
                            Figure(pred.name, "Predictions: TC45D uniaxial and planar tension")),
                   synthetic=fit.synthetic or any(c.synthetic for c in curves),
                   provenance={"inverse": fit.provenance.key()})
