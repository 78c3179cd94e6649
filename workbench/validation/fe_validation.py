"""The FE tire's steady rolling against the flat-track tests: the study's validation (sections
6.4-6.5, table 6.4, figures 6.8-6.11) and a ``.tir`` derived from specimen tests alone.

Flow::

    rolling result --fe_sweeps--> SlipSweep(direction="steady", source="simulated")
                   --validate(fe, tests)--> FEValidation (table 6.4 per condition)
                   --fe_magic_formula / write_fe_tir--> MF fit and .tir of the FE sweeps

A rolling result is a :class:`~workbench.tire.roll.RollingResult`, the JSON that
``workbench tire roll ... --json`` prints (its :meth:`~workbench.tire.roll.RollingResult.summary`:
keys ``free_rolling``, ``sweep``, ``mu``) or the record's own JSON (``roll.json`` of ``--out``:
keys ``free``, ``cornering``, ``drive_brake``). Its sweeps become, at IA = 0 (the FE tire has no
camber): the cornering curve Fy and Mz against ``slip_angle_deg``, and the drive/brake curve Fx
against both slip ratios of every point, ``sr_loaded`` (flat-track SR = omega R_L / V - 1,
eq. 6.4) and ``sx_sae`` (S_X = omega R_e / V - 1, eq. 6.3). A summary's ``sweep`` list holds the
cornering and the drive/brake points together; they are told apart by what the procedure fixes:
a cornering point rolls at the free-rolling spin omega_0, a drive/brake point at SA = 0 with
another spin; the free-rolling point itself (SA = 0, omega_0) belongs to both.

Each FE sweep is compared with the test curve of its condition (same test and slip, pressure and
load within 5 %, IA and SA within 0.5 deg: :meth:`SlipSweep.same_condition`), the FE playing the
study's "simulation" and the test its "test" (:func:`~workbench.validation.compare.compare`:
eq. (6.1) area error, residual mean and SD, stiffness at zero slip, peak mu, pull forces), plus
the peak forces and, for cornering, the same statistics of the aligning moment Mz. An FE sweep
without a test curve of its condition, or too coarse near zero slip for the stiffness (no
point on one side of zero within |SA| <= 2 deg or |slip ratio| <= 0.03:
:func:`~workbench.metrics.slip.slope_at_zero`), is listed in one line in ``missing``: never
paired with the nearest condition.
"""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from ..errors import InputError
from ..metrics.curves import SlipSweep
from ..metrics.slip import (aligning_stiffness_Nm_per_deg, area_error_percent, peak_magnitude, peak_mu,
                            residual_stats, residuals)
from ..records import Provenance, Record
from ..textfile import read_bytes
from ..tire.roll import RollingResult
from .compare import Comparison, compare, condition_text, pair_curves, summary_row
from .mf_admissibility import violations
from .mf_fit import fit_magic_formula
from .segment import all_curves
from .tir_writer import validity_ranges, write_tir

#: keys by which a rolling summary (``workbench tire roll --json``) is recognised
SUMMARY_KEYS = frozenset({"free_rolling", "sweep", "mu", "pressure_Pa", "load_N"})
#: keys by which the rolling record's own JSON (``roll.json``) is recognised
RECORD_KEYS = frozenset({"free", "cornering", "drive_brake", "mu", "mu_source", "pressure_Pa", "load_N"})
FE_TIR_LABEL = "DERIVED FROM THE FE TIRE MODEL (specimen tests only), NOT FITTED TO TIRE TESTS"


def is_rolling_json(doc: Any) -> bool:
    """Whether a parsed JSON document is a rolling result (a summary, the record, or a list of
    them, one per load)."""
    docs = doc if isinstance(doc, list) else [doc]
    return bool(docs) and all(isinstance(d, dict) and (SUMMARY_KEYS <= d.keys() or RECORD_KEYS <= d.keys())
                              for d in docs)


def rolling_summary(result: Any, path: str | Path | None = None) -> dict:
    """The summary dict of a rolling result: a RollingResult, its summary, or its record JSON."""
    if hasattr(result, "summary") and hasattr(result, "free"):
        return result.summary()
    if isinstance(result, dict) and SUMMARY_KEYS <= result.keys():
        return result
    if isinstance(result, dict) and RECORD_KEYS <= result.keys():
        return RollingResult.from_dict(result).summary()
    raise InputError("not a rolling result: expected the JSON of `workbench tire roll --json` "
                     f"(keys {', '.join(sorted(SUMMARY_KEYS))}) or its roll.json", path=path)


def read_rolling_json(path: str | Path) -> list[SlipSweep]:
    """The FE sweeps of a rolling JSON file (one result or a list of them)."""
    try:
        doc = json.loads(read_bytes(path).decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise InputError(f"not JSON: {exc}", path=path) from None
    if not is_rolling_json(doc):
        raise InputError("not a rolling result: expected the JSON of `workbench tire roll --json` "
                         f"(keys {', '.join(sorted(SUMMARY_KEYS))}) or its roll.json", path=path)
    prov = Provenance.of_files([path])
    return [s for d in (doc if isinstance(doc, list) else [doc])
            for s in fe_sweeps(rolling_summary(d, path), prov, path=path)]


def fe_sweeps(result: Any, provenance: Provenance | None = None,
              path: str | Path | None = None) -> list[SlipSweep]:
    """The SlipSweeps of one rolling result (module docstring): the cornering curve (when the
    result has slip-angle points) and the drive/brake curves on ``sr_loaded`` and ``sx_sae``
    (when it has slip-ratio points). ``provenance``: of the result (a RollingResult's own is
    used when not given); mu and its source are added to it."""
    if provenance is None:
        provenance = getattr(result, "provenance", None) or Provenance()
    s = rolling_summary(result, path)
    try:
        mu, source = float(s["mu"]["value"]), str(s["mu"]["source"])
        omega0 = float(s["free_rolling"]["omega_rad_s"])
        points = [{k: float(p[k]) for k in ("slip_angle_deg", "sr_loaded", "sx_sae", "omega_rad_s",
                                           "fx_N", "fy_N", "mz_Nm")} for p in s["sweep"]]
        pressure, load, speed = float(s["pressure_Pa"]), float(s["load_N"]), float(s["speed_m_per_s"])
    except (KeyError, TypeError, ValueError) as exc:
        raise InputError(f"rolling result without {exc} (mu value/source, free_rolling omega, and per "
                         "point slip_angle_deg, sr_loaded, sx_sae, omega_rad_s, fx_N, fy_N, mz_Nm)",
                         path=path) from None
    free = lambda p: p["slip_angle_deg"] == 0.0 and math.isclose(p["omega_rad_s"], omega0, rel_tol=1e-12)  # noqa: E731
    free_points = [p for p in points if free(p)][:1]       # listed once per sweep that holds it
    corner = [p for p in points if p["slip_angle_deg"] != 0.0]
    drive = [p for p in points if p["slip_angle_deg"] == 0.0 and not free(p)]
    prov = provenance.merged(mu=mu, mu_source=source)
    common = dict(pressure_Pa=pressure, load_N=load, ia_deg=0.0, direction="steady", speed_m_per_s=speed,
                  source="simulated", label=f"FE model (mu {mu:g}: {source})", provenance=prov)

    def sweep(pts, test, key, with_mz):
        pts = sorted(pts + free_points, key=lambda p: p[key])
        return SlipSweep(test=test, slip_quantity=key, slip=np.array([p[key] for p in pts]),
                         force_N=np.array([p["fy_N" if test == "cornering" else "fx_N"] for p in pts]),
                         mz_Nm=np.array([p["mz_Nm"] for p in pts]) if with_mz else np.zeros(0), **common)

    out = [sweep(corner, "cornering", "slip_angle_deg", True)] if corner else []
    if drive:
        out += [sweep(drive, "drive-brake", key, False) for key in ("sr_loaded", "sx_sae")]
    return out


def apparent_mu(tests: Sequence[SlipSweep], pressure_Pa: float, rtol: float = 0.05) -> tuple[float, str]:
    """mu = the mean of the apparent peak |F| / Fz (section 4.6: peak Fy/Fz of the cornering and
    peak Fx/Fz of the drive/brake curves) of the test curves at ``pressure_Pa``, IA = 0 and
    SA = 0 for drive/brake, with a sentence saying so (its source). A drive/brake curve also
    given on S_X counts once (on SR: the same forces)."""
    chosen = [c for c in tests if abs(c.pressure_Pa - pressure_Pa) <= rtol * pressure_Pa
              and abs(c.ia_deg) < 0.5 and abs(c.slip_angle_deg) < 0.5 and c.slip_quantity != "sx_sae"]
    if not chosen:
        raise InputError(f"no flat-track curve at {pressure_Pa / 1e3:.1f} kPa, IA 0: the friction "
                         "coefficient is unknown (give it)")
    mus = [peak_mu(c) for c in chosen]
    kinds = sorted({c.test for c in chosen})
    loads = sorted({round(c.load_N) for c in chosen})
    return float(np.mean(mus)), (
        f"flat-track tests: mean apparent peak |F|/Fz of {len(chosen)} {' and '.join(kinds)} curves "
        f"at {pressure_Pa / 1e3:.1f} kPa, IA 0, Fz {', '.join(f'{v} N' for v in loads)} "
        f"(range {min(mus):.3f}-{max(mus):.3f})")


@dataclasses.dataclass(frozen=True)
class AligningComparison(Record):
    """The aligning moment Mz of a cornering comparison: eq. (6.1) on |Mz|, residuals (FE - test)
    at the test's slip angles, aligning stiffness dMz/dalpha at SA = 0 and the peak |Mz|."""

    area_error_percent: float
    residual_mean_Nm: float
    residual_sd_Nm: float
    residual_slip: np.ndarray
    residual_Nm: np.ndarray
    aligning_stiffness_model_Nm_per_deg: float
    aligning_stiffness_test_Nm_per_deg: float
    peak_model_Nm: float
    peak_test_Nm: float


@dataclasses.dataclass(frozen=True)
class SweepComparison(Record):
    """One condition of table 6.4: the FE sweep (``comparison.model``) against the test curve
    (``comparison.test``), and, for cornering, its aligning moment."""

    comparison: Comparison
    aligning: AligningComparison | None = None

    def summary(self) -> dict:
        c = self.comparison
        row = dict(summary_row(c), slip_quantity=c.test.slip_quantity,
                   stiffness_ratio=c.stiffness_model / c.stiffness_test,
                   peak_force_model_N=peak_magnitude(c.model.force_N),
                   peak_force_test_N=peak_magnitude(c.test.force_N),
                   test_source=c.test.source, test_direction=c.test.direction,
                   # the peaks are over each curve's own range: an FE sweep short of the test's
                   # range has not reached its peak
                   slip_range_model=[float(c.model.slip.min()), float(c.model.slip.max())],
                   slip_range_test=[float(c.test.slip.min()), float(c.test.slip.max())])
        if self.aligning is not None:
            a = self.aligning
            row["aligning"] = {k: getattr(a, k) for k in (
                "area_error_percent", "residual_mean_Nm", "residual_sd_Nm",
                "aligning_stiffness_model_Nm_per_deg", "aligning_stiffness_test_Nm_per_deg",
                "peak_model_Nm", "peak_test_Nm")}
        return row


@dataclasses.dataclass(frozen=True)
class FEValidation(Record):
    """Table 6.4: every FE sweep that has a test curve of its condition, compared with it; the
    others in ``missing`` (one line each); mu and its source as the FE used them."""

    comparisons: tuple[SweepComparison, ...]
    missing: tuple[str, ...]
    mu: float
    mu_source: str
    test_synthetic: bool
    provenance: Provenance = dataclasses.field(default_factory=Provenance)

    def summary(self) -> dict:
        return {"table_6_4": [c.summary() for c in self.comparisons], "missing": list(self.missing),
                "mu": {"value": self.mu, "source": self.mu_source},
                "test_synthetic": self.test_synthetic}


def aligning_comparison(fe: SlipSweep, test: SlipSweep) -> AligningComparison:
    """The metrics of :func:`compare` on the aligning moments of two cornering curves."""
    fe_m, test_m = (dataclasses.replace(c, force_N=c.mz_Nm) for c in (fe, test))
    mean, sd = residual_stats(fe_m, test_m)
    x, r = residuals(fe_m, test_m)
    return AligningComparison(
        area_error_percent=area_error_percent(fe_m, test_m), residual_mean_Nm=mean, residual_sd_Nm=sd,
        residual_slip=x, residual_Nm=r,
        aligning_stiffness_model_Nm_per_deg=aligning_stiffness_Nm_per_deg(fe),
        aligning_stiffness_test_Nm_per_deg=aligning_stiffness_Nm_per_deg(test),
        peak_model_Nm=peak_magnitude(fe.mz_Nm), peak_test_Nm=peak_magnitude(test.mz_Nm))


def validate(fe: Sequence[SlipSweep], tests: Sequence[SlipSweep], rtol: float = 0.05) -> FEValidation:
    """Each FE sweep against the first test curve of its condition (module docstring)."""
    fe = list(fe)
    if not fe:
        raise InputError("no FE sweep to validate: the rolling result has no slip-angle or slip-ratio points")
    mus = {(s.provenance.parameters.get("mu"), s.provenance.parameters.get("mu_source")) for s in fe}
    if len(mus) > 1:
        raise InputError("the FE sweeps were rolled with different friction coefficients "
                         f"({', '.join(f'{m} ({src})' for m, src in sorted(mus, key=str))}): validate them separately")
    mu, mu_source = next(iter(mus))
    found = sorted({condition_text(t) for t in tests})
    out, missing, used = [], [], []
    for s in fe:
        pair = pair_curves([s], tests, rtol=rtol)[:1]
        if not pair:
            missing.append(f"no test curve for the FE {condition_text(s)} (tests: {'; '.join(found) or 'none'})")
            continue
        test = pair[0][1]
        try:
            c = compare(s, test, rtol=rtol)
            aligning = aligning_comparison(s, test) if (
                s.test == "cornering" and len(s.mz_Nm) == len(s.slip) and len(test.mz_Nm) == len(test.slip)) else None
        except ValueError as exc:     # too few points near zero slip (the stiffness) or no overlap
            missing.append(f"FE {condition_text(s)} not comparable with its test curve: {exc}")
            continue
        out.append(SweepComparison(comparison=c, aligning=aligning))
        used.append(test)
    return FEValidation(comparisons=tuple(out), missing=tuple(missing),
                        mu=float("nan") if mu is None else float(mu), mu_source=str(mu_source),
                        test_synthetic=any(t.source == "synthetic" or t.provenance.synthetic for t in used),
                        provenance=Provenance().merged(*(s.provenance for s in fe), *(t.provenance for t in used)))


def fe_fit_curves(fe: Sequence[SlipSweep]) -> list[SlipSweep]:
    """The FE sweeps a Magic Formula fit takes: cornering, and drive/brake on S_X (its kappa)."""
    return [s for s in fe if s.test == "cornering" or s.slip_quantity == "sx_sae"]


def fe_magic_formula(fe: Sequence[SlipSweep], dimensions=None, fittyp: int = 61, progress: bool = False):
    """MF fit (:func:`~workbench.validation.mf_fit.fit_magic_formula`) of the FE sweeps, with
    UNLOADED_RADIUS R0 = RIM_RADIUS + ASPECT_RATIO x WIDTH of the tire's ``dimensions``
    (:class:`~workbench.tire.dimensions.TireDimensions`; the generator's 9 in when None)."""
    curves = fe_fit_curves(fe)
    if not curves:
        raise InputError("no FE sweep to fit")
    kw = {} if dimensions is None else {
        "unloaded_radius_m": dimensions.rim_radius_m + dimensions.aspect_ratio * dimensions.width_m}
    try:
        return fit_magic_formula(curves, fittyp=fittyp, progress=progress, **kw)
    except ValueError as exc:     # the start values' slopes at zero slip
        raise InputError(f"the FE sweeps are too coarse for a Magic Formula fit: {exc}") from None


def write_fe_tir(fit, fe: Sequence[SlipSweep], path: str | Path, model: str, dimensions=None,
                 vertical_stiffness: float = float("nan")) -> Path:
    """The ``.tir`` of an MF fit of FE sweeps, labelled in its comments as derived from the FE
    model (not test-fitted), with mu and its source, the FE sweeps' ranges and, when finite,
    the FE's ``vertical_stiffness`` [N/m] as [VERTICAL] VERTICAL_STIFFNESS."""
    params = fit.parameters
    if np.isfinite(vertical_stiffness):
        params = dataclasses.replace(params, sections={**params.sections, "VERTICAL": {
            **params.sections.get("VERTICAL", {}), "VERTICAL_STIFFNESS": float(vertical_stiffness)}})
    curves = fe_fit_curves(fe)
    mus = {(c.provenance.parameters.get("mu"), c.provenance.parameters.get("mu_source")) for c in curves}
    comments = (FE_TIR_LABEL, f"Magic Formula fitted by workbench to the steady rolling sweeps of the FE tire {model}",
                *(f"tire-road friction mu = {m} ({src})" for m, src in sorted(mus, key=str)))
    bad = violations(fit.constraints)
    if bad:
        comments += ("NOT PHYSICALLY ADMISSIBLE: " + ", ".join(f"{k} = {v:.3g}" for k, v in bad.items()),)
    if dimensions is None:
        comments += ("WIDTH, ASPECT_RATIO, RIM_RADIUS, RIM_WIDTH unknown: no tire dimensions given",)
    if not np.isfinite(vertical_stiffness):
        comments += ("VERTICAL_STIFFNESS not derived (one load)",)
    return write_tir(params, path, comments, dimensions=dimensions, ranges=validity_ranges(curves))


def flat_track_curves(runs, direction: str = "study") -> tuple[SlipSweep, ...]:
    """The test curves an FE validation takes from flat-track runs
    (:class:`~workbench.validation.flat_track.RunCurves`, e.g. ``FlatTrack.runs``): each
    condition's ``direction`` curve on the machine's slip, and for drive/brake runs with an SL
    channel also on S_X (sx_sae)."""
    out = []
    for r in runs:
        out += [d[direction] for _, d in r.curves if direction in d]
        if r.segmentation.test == "drive-brake" and "sx_sae" in r.run.channels:
            out += [d[direction] for _, d in all_curves(r.run, r.segmentation, slip="sx_sae") if direction in d]
    return tuple(out)
