"""Report section of the DIC stage: the planar coupon's DIC field against its FE surface field
(section 4.4.3.2, figures 4.22-4.23: the strain along the pull, the sensor points)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..dic.plot import plot_comparison, save_figure
from . import Figure, Section, escape, html_table
from .figures import pyplot


def plot_strain_along_pull(comparison, path: str | Path, band_m: float) -> Path:
    """Figure 4.23(a) as a line: E_xx of DIC and FE at the DIC points within ``band_m`` of the
    specimen axis y = 0, against x."""
    plt = pyplot()
    on = np.abs(comparison.y_m) <= band_m
    order = np.argsort(comparison.x_m[on])
    x = comparison.x_m[on][order] * 1e3
    fig, ax = plt.subplots(figsize=(6, 3.6), dpi=110)
    ax.plot(x, comparison.dic["exx"][on][order], "o", ms=3, label="DIC")
    ax.plot(x, comparison.fe["exx"][on][order], "-", label="FE (interpolated at the DIC points)")
    ax.set_xlabel("x along the pull (mm)")
    ax.set_ylabel("Green-Lagrange E_xx")
    ax.set_title(f"strain along the pull, |y| <= {band_m * 1e3:.2g} mm")
    ax.legend(fontsize=8)
    return save_figure(fig, path)


def dic_section(comparison, readings, fe_source: str, dic_summary: dict, figdir: Path,
                outdir: Path, synthetic: bool, band_m: float, notes: str = "") -> Section:
    """DIC vs FE: summary table per strain component, sensor points, maps and the line."""
    figdir.mkdir(parents=True, exist_ok=True)
    maps = plot_comparison(comparison, "exx", figdir / "dic_planar_exx.png")
    line = plot_strain_along_pull(comparison, figdir / "dic_planar_along_pull.png", band_m)
    rows = [[q, s["mean_difference"], s["rms_difference"], s["points"]]
            for q, s in comparison.summary.items()]
    sensor_rows = [[f"{1e3 * r.x_m:g}", f"{1e3 * r.y_m:g}", r.dic, r.fe, r.difference, r.dic_points]
                   for r in readings]
    body = (f"<p>{escape(notes)} FE field: {escape(fe_source)}. DIC: {dic_summary['points']} "
            f"points, {dic_summary['failed']} failed, median ZNCC {dic_summary['corr_median']:.4f}."
            "</p>"
            + html_table(rows, ["component", "mean DIC - FE", "rms DIC - FE", "points"],
                         caption="Strain error of DIC against the FE surface field (Green-Lagrange)")
            + html_table(sensor_rows, ["x (mm)", "y (mm)", "DIC E_xx", "FE E_xx", "DIC - FE",
                                       "DIC points"], caption="Sensor points (table 4.3 form)"))
    if synthetic:
        body += ("<p>" + escape("The images are synthetic: a speckle pattern carried by this "
                                "workbench's own FE displacement field. The comparison shows what "
                                "the correlation and its strain plane fits recover of a known, "
                                "heterogeneous field, not that the FE model is right.") + "</p>")
    figures = tuple(Figure(str(p.relative_to(outdir)), cap) for p, cap in (
        (maps, "DIC, FE and DIC - FE maps of E_xx on the planar coupon (fig. 4.23a)"),
        (line, "E_xx along the pull near the specimen axis, DIC and FE")))
    return Section("DIC of the planar coupon against the FE surface field (section 4.4.3.2)",
                   body, figures, synthetic=synthetic)
