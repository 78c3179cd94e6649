"""Table 6.4 and the residual figures of figs. 6.9 / 6.11: a model's slip curves against the
tests, rendered once for every section that compares (the flat-track section's Magic Formula,
the rolling section's FE tire).

Renders the records of :mod:`workbench.validation.compare` and their summary rows
(:func:`~workbench.validation.compare.summary_row`, or
:meth:`~workbench.validation.fe_validation.SweepComparison.summary` with its peak forces, slip
ranges and aligning moment); computes nothing they do not hold.
"""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from . import Figure, html_table
from .figures import SLIP_AXIS_LABEL, condition_title, load_text, pyplot, save_figure, synthetic_tag


def table_6_4(rows: Sequence[dict], caption: str, model: str = "model", test: str = "test") -> str:
    """Table 6.4 layout: one column per summary row (test, slip when the row names it, load);
    rows the eq. (6.1) error, the residual mean and SD, the stiffness at zero slip of both,
    the apparent mu and the pull force, and, where the summary rows hold them, the stiffness
    ratio, the peak forces over each curve's slip range and the aligning moment's statistics.
    ``model`` and ``test`` name the two curves in the row labels."""
    def has(key):
        return any(key in r for r in rows)

    def pair(key_model, key_test, fmt):
        return [fmt.format(r[key_model], r[key_test]) for r in rows]

    header = ["statistic"] + [f"{r['test']}" + (f" ({r['slip_quantity']})" if "slip_quantity" in r else "")
                              + f" L = {load_text(r['load_N'])}" for r in rows]
    table = [["error % (eq. 6.1)"] + [r["area_error_percent"] for r in rows],
             [f"mean of residual ({model} - {test}) [N]"] + [r["residual_mean_N"] for r in rows],
             ["standard deviation of residual [N]"] + [r["residual_sd_N"] for r in rows],
             [f"stiffness at zero slip, {model}"] + [f"{r['stiffness_model']:.4g} {r['stiffness_unit']}" for r in rows],
             [f"stiffness at zero slip, {test}"] + [f"{r['stiffness_test']:.4g} {r['stiffness_unit']}" for r in rows]]
    if has("stiffness_ratio"):
        table.append([f"stiffness {model} / {test}"] + [r["stiffness_ratio"] for r in rows])
    if has("peak_force_model_N"):
        table.append([f"peak |F| {model} / {test} [N]"]
                     + pair("peak_force_model_N", "peak_force_test_N", "{:.4g} / {:.4g}"))
    table.append([f"apparent mu {model} / {test}"] + pair("peak_mu_model", "peak_mu_test", "{:.3f} / {:.3f}"))
    if has("slip_range_model"):
        table.append([f"slip range {model} / {test} (peaks over these)"] + [
            "{:.3g}..{:.3g} / {:.3g}..{:.3g}".format(*r["slip_range_model"], *r["slip_range_test"]) for r in rows])
    table.append([f"pull force at zero slip, {test} [N]"] + [r["pull_force_test_N"] for r in rows])
    if has("aligning"):
        def mz(fmt, *keys):
            return [fmt.format(*(r["aligning"][k] for k in keys)) if "aligning" in r else "-" for r in rows]
        table += [["Mz error % (eq. 6.1)"] + mz("{:.4g}", "area_error_percent"),
                  ["Mz residual mean / SD [N m]"] + mz("{:.3g} / {:.3g}", "residual_mean_Nm", "residual_sd_Nm"),
                  [f"aligning stiffness {model} / {test} [N m/deg]"]
                  + mz("{:.3g} / {:.3g}", "aligning_stiffness_model_Nm_per_deg", "aligning_stiffness_test_Nm_per_deg")]
    return html_table(table, header, caption=caption)


def comparison_figures(comparisons: Sequence, out_dir: str | Path, stem: str,
                       synthetic: bool = False) -> list[Figure]:
    """Per :class:`~workbench.validation.compare.Comparison`: (a) both curves with the test's
    stiffness line at zero slip, (c) the residuals (figs. 6.9 / 6.11 style)."""
    plt = pyplot()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    figures = []
    for i, c in enumerate(comparisons):
        test, model = c.test, c.model
        fig, (ax, axr) = plt.subplots(2, 1, figsize=(6, 6), sharex=True,
                                      gridspec_kw={"height_ratios": [2, 1]})
        ax.plot(test.slip, test.force_N, "k.-", ms=3, lw=1, label=f"{test.source} ({test.direction})")
        ax.plot(model.slip, model.force_N, "m-", lw=1.2, label=f"{model.source} ({model.direction})")
        # SAE J670: Fy = F0 - C_alpha alpha near zero; Fx = F0 + C_x kappa
        slope = -c.stiffness_test if test.test == "cornering" else c.stiffness_test
        f0 = c.pull_test["force_at_zero_slip_N"]
        half = 5.0 if test.test == "cornering" else 0.075
        xs = np.array([-half, half])
        ax.plot(xs, f0 + slope * xs, "r-", lw=1, label=f"stiffness at 0: {abs(c.stiffness_test):.4g} {c.stiffness_unit}")
        ax.set_ylabel(f"{test.force_quantity[:2].upper()} [N] (SAE J670)")
        ax.set_title(f"{synthetic_tag(synthetic or test.provenance.synthetic)}{condition_title(test)}: "
                     f"error {c.area_error_percent:.2f} % (eq. 6.1)", fontsize=9)
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
        axr.plot(c.residual_slip, c.residual_N, "b.", ms=3)
        axr.axhline(c.residual_mean_N, color="r", lw=1, label=f"mean {c.residual_mean_N:.3g} N, SD {c.residual_sd_N:.3g} N")
        axr.set_xlabel(SLIP_AXIS_LABEL[test.slip_quantity])
        axr.set_ylabel("residual [N]")
        axr.legend(fontsize=7)
        axr.grid(alpha=0.3)
        fig.tight_layout()
        figures.append(save_figure(fig, out, f"{stem}_comparison_{i}.png",
                                   f"{synthetic_tag(synthetic)}{test.test.capitalize()} {condition_title(test)}: "
                                   f"{model.source} against {test.source} with the stiffness at zero slip and "
                                   "the residuals (figs. 6.9 / 6.11 style)."))
        plt.close(fig)
    return figures
