"""Report section "Uncertainty of the FE tire's predictions" (issue 15): the band of a
prediction beside its test value, the tornado chart of the Morris ranking, and the crown study
(generated against slick crown).

Renders the JSON summaries only: :meth:`workbench.uncertainty.tire.TireSensitivity.summary`
and :meth:`workbench.uncertainty.crown.CrownStudy.summary`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..units import from_si
from . import Figure, Section, html_table
from .figures import pyplot, save_figure, synthetic_tag

TITLE = "Uncertainty of the FE tire's predictions"
#: display units of the outputs (SI inside)
DISPLAY = {"N/m": ("N/mm", 1e-3)}


def _display(unit: str) -> tuple[str, float]:
    return DISPLAY.get(unit, (unit, 1.0))


def tornado_figure(sensitivity: dict, out_dir: str | Path, name: str, synthetic: bool,
                   top: int = 12) -> Figure:
    """The inputs ranked by Morris mu* (bars, output units per unit probability: the whole
    range of a uniform input spans 1) with sigma (whiskers: the spread of the elementary
    effects, interactions or non-linearity); the top ``top`` inputs, largest on top."""
    plt = pyplot()
    unit, k = _display(sensitivity["unit"])
    ranking = sensitivity["ranking"][:top][::-1]
    mu = np.array([r["mu_star"] or 0.0 for r in ranking]) * k
    sigma = np.array([r["sigma"] or 0.0 for r in ranking]) * k
    fig, ax = plt.subplots(figsize=(6.4, 0.32 * len(ranking) + 1.4))
    y = np.arange(len(ranking))
    ax.barh(y, mu, color="tab:blue", label="mu* (mean |elementary effect|)")
    ax.errorbar(mu, y, xerr=sigma, fmt="none", ecolor="k", capsize=2, lw=0.8, label="sigma")
    ax.set_yticks(y, [r["input"] for r in ranking], fontsize=7)
    ax.set_xlabel(f"{sensitivity['output']} effect [{unit}] per unit probability of the input")
    ax.legend(fontsize=7, loc="lower right")
    ax.grid(axis="x", alpha=0.3)
    fig.suptitle(f"{synthetic_tag(synthetic)}Morris ranking of the {sensitivity['output']} "
                 f"({sensitivity['runs']} FE runs)", fontsize=9)
    fig.tight_layout()
    out = save_figure(fig, Path(out_dir), name, f"Tornado chart: the inputs that drive the "
                                          f"{sensitivity['output']} (Morris mu* and sigma)")
    plt.close(fig)
    return out


def crown_figure(crown: dict, out_dir: str | Path, name: str, synthetic: bool) -> Figure:
    """The crown study: load against deflection, footprint half width against load, and the
    centre and shoulder contact pressures against load beside the inflation pressure, both
    crowns."""
    plt = pyplot()
    fig, (a, b, p) = plt.subplots(1, 3, figsize=(12, 3.6))
    for c, colour in zip(crown["cases"], ("tab:blue", "tab:orange")):
        W = from_si(np.asarray(c["load_N"], float), "lbf")
        label = f"{c['crown']} (tread drop {c['tread_drop_m'] * 1e3:.1f} mm)"
        a.plot(np.asarray(c["deflection_m"], float) * 1e3, W, "o-", ms=3, color=colour, label=label)
        b.plot(W, np.asarray(c["half_width_m"], float) * 1e3, "o-", ms=3, color=colour, label=label)
        for key, style, where in (("centre_pressure_Pa", "o-", "centre"),
                                  ("shoulder_pressure_Pa", "s--", "shoulder")):
            values = np.array([np.nan if v is None else v for v in c[key]], float)
            p.plot(W, values / 1e3, style, ms=3, color=colour, label=f"{c['crown']}, {where}")
    p.axhline(crown["pressure_Pa"] / 1e3, color="k", lw=0.8, ls=":", label="inflation pressure")
    a.set_xlabel("deflection [mm]")
    a.set_ylabel("load [lbf]")
    b.set_xlabel("load [lbf]")
    b.set_ylabel("footprint half width [mm]")
    p.set_xlabel("load [lbf]")
    p.set_ylabel("contact pressure [kPa]")
    for ax in (a, b, p):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(f"{synthetic_tag(synthetic)}Crown study at {from_si(crown['pressure_Pa'], 'psi'):.3g} psi",
                 fontsize=9)
    fig.tight_layout()
    out = save_figure(fig, Path(out_dir), name, "Generated against slick crown: load-deflection, "
                                          "footprint width, centre and shoulder pressure")
    plt.close(fig)
    return out


def band_table(sensitivity: dict, test_value: float | None, what: str) -> str:
    """The band beside the nominal FE value and the test value."""
    unit, k = _display(sensitivity["unit"])
    b = sensitivity["band"]

    def v(x):
        return "-" if x is None else f"{x * k:.4g}"

    inside = "-" if test_value is None else ("yes" if b["p05"] <= test_value <= b["p95"] else "no")
    rows = [[what, v(sensitivity["nominal"]), v(b["p05"]), v(b["p50"]), v(b["p95"]),
             v(test_value), inside, b["runs"]]]
    return html_table(rows, ["prediction", f"FE nominal [{unit}]", "p05", "p50", "p95",
                             f"test [{unit}]", "test inside the 90 % band", "band runs"],
                      caption="The 90 % band of the prediction over the declared inputs "
                              "(Latin hypercube under the joint constraint)")


def ranking_table(sensitivity: dict) -> str:
    unit, k = _display(sensitivity["unit"])

    def v(x, scale=1.0):
        return "-" if x is None else f"{x * scale:.3g}"

    rows = [[r["input"], v(r["mu_star"], k), v(r["sigma"], k), v(r.get("S1")), v(r.get("ST")),
             r.get("source", "")[:80]] for r in sensitivity["ranking"]]
    return html_table(rows, ["input", f"mu* [{unit}]", f"sigma [{unit}]", "S1", "ST", "spread from"],
                      caption="Morris screening over every declared input (Sobol S1 / ST where run)")


def crown_table(crown: dict) -> str:
    rows = []
    for c in crown["cases"]:
        linear = ("none found" if c["linear_region_N"] is None else
                  f"{from_si(c['linear_region_N'][0], 'lbf'):.0f}-"
                  f"{from_si(c['linear_region_N'][1], 'lbf'):.0f} lbf, "
                  f"{c['linear_rate_N_per_m'] / 1e3:.1f} N/mm")
        last = -1
        rows.append([c["crown"], f"{c['tread_drop_m'] * 1e3:.1f}", f"{c['mass_kg']:.2f}",
                     f"{c['spring_rate_N_per_m'] / 1e3:.1f}",
                     ", ".join(f"{s / 1e3:.0f}" for s in c["interval_slopes_N_per_m"]), linear,
                     ", ".join(f"{w * 1e3:.0f}" for w in c["half_width_m"]),
                     "-" if c["centre_pressure_Pa"][last] is None else
                     f"{c['centre_pressure_Pa'][last] / 1e3:.0f}",
                     "-" if c["shoulder_pressure_Pa"][last] is None else
                     f"{c['shoulder_pressure_Pa'][last] / 1e3:.0f}",
                     f"{c['air_share'][last]:.2f}"])
    lo, hi = (from_si(v, "lbf") for v in crown["spring_rate_range_N"])
    top = f"{from_si(crown['max_load_N'], 'lbf'):.0f} lbf"
    return html_table(rows, ["crown", "tread drop [mm]", "mass [kg]",
                             f"spring rate {lo:.0f}-{hi:.0f} lbf [N/mm]",
                             "50 lbf interval slopes [N/mm]", "linear region (fig. 5.5 test)",
                             "footprint half width at each load [mm]",
                             f"centre pressure at {top} [kPa]", f"shoulder pressure at {top} [kPa]",
                             f"air share p A / W at {top}"],
                      caption=f"Crown study: the spring rate changes by "
                              f"{crown['spring_rate_change'] * 100:+.1f} % from the generated to "
                              f"the slick crown")


def uncertainty_section(sensitivity: dict, crown: dict | None, test_value: float | None,
                        what: str, figures: list[Figure], synthetic: bool) -> Section:
    b = sensitivity["band"]
    body = (f"<p>Every uncertain input declared in <code>uncertainty.toml</code> (the estimates' "
            f"ranges; the cord modulus from the coupon fit's interval with specimen scatter; the "
            f"rubber from the Yeoh fit's covariance) enters a Morris screen and a Latin-hypercube "
            f"band: {sensitivity['runs']} FE runs in {sensitivity['wall_s'] / 60:.0f} min; "
            f"{b['rejected']} band points and {sensitivity['rejected_trajectories']} Morris "
            f"trajectories drawn outside the joint constraint (the section must build) were left "
            f"out.</p>" + band_table(sensitivity, test_value, what) + ranking_table(sensitivity))
    if crown is not None:
        body += ("<p>The crown study: the generated crown against a slick's nearly flat tread "
                 "(<code>[profile] crown = \"slick\"</code>), every other input the model's; the "
                 "mass is a check, not a calibration, for the slick. The footprint's length is "
                 "resolved to about one ring element (20 mm on the sweep mesh's 5 deg ring, where "
                 "the contact edge stays near a node), so its area and the air share p A / W are "
                 "coarse where the footprint is short (below about 150 lbf).</p>"
                 + crown_table(crown))
    return Section(("SYNTHETIC DATA: " if synthetic else "") + TITLE, body, tuple(figures),
                   synthetic=synthetic)
