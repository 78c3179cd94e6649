"""Inverse estimation of the cord modulus from coupon load-displacement curves (eqs. 4.30-4.31).

    min_x f(x) = sum_i (Error_i)_{L-delta},   (Error)_{L-delta} = sum_k (L_k^model - L_k^test)^2

over the calibration coupons i (TC0D and TC90D, every specimen's curve), x = (E_cord) or
(E_cord, t_ply), subject to bounds (g_j(x) >= 0). Each coupon type is modelled with the mean
thickness its specimens' files report. The model curve is the virtual test
(:func:`~workbench.coupon.virtual.simulate`) interpolated to the test's displacements by a
cubic spline (linear in the nodal values, so the Jacobian interpolates the same way); test
points beyond the model's maximum displacement are not used. For E alone the Jacobian is
analytic (the virtual test's dL/dE); with the ply thickness lmfit differences it. lmfit
reports the standard errors (from the Jacobian and the residual variance) and correlations.

That residual standard error treats the specimens as repeated measurements of one coupon: it
ignores specimen-to-specimen scatter (thickness, cord angle), the larger error. The reported
95 % interval (:meth:`InverseResult.interval95_Pa`) is built from each specimen's own fit instead:

    E_i = E - sum(J_i r_i) / sum(J_i^2)      one Gauss-Newton step of specimen i alone, with its
                                             own measured thickness (J = dL/dE, r = L^mod - L^test)
    E~_i = E_i - b_c,   b_c = mean over d ~ U(-a, a) of dE(d) = dE(a) / 3,
                        SD over specimens sigma_c = dE(a) sqrt(1/5 - 1/9) = dE(a) sqrt(4/45)

b_c is the bias of coupon type c from cord angles cut within +/- a (the dataset's declared
tolerance): rotating both plies of the +/-theta laminate by d changes its stiffness evenly in d
(the laminate rotated by -d is its mirror image), so to second order dE(d) = dE(a) (d/a)^2,
one-signed. Measured on TC0D (default mesh, 4.7 mm, last step): d = 1 / 2 deg stiffen it like
+19 / +74 MPa of cord modulus, TC90D like +64 / +237 MPa, so a fit with nominal angles is biased
up by about +25 MPa on TC0D for a = 2 deg (over the whole curve at the fitted E: +31 MPa). The specimens are combined with the information weights of the
joint fit, w_i = sum J_i^2, and the variance of the weighted mean comes from the scatter within
each coupon type (types differ in how specimen scatter maps to E):

    E_w = sum w_i E~_i / W,   var(E_w) = sum_c A_c v_c / W^2,   A_c = sum_{i in c} w_i^2,
    v_c = max(s_c^2, sigma_c^2)

with s_c^2 the sample variance of E~_i in type c (never below what the declared angle tolerance
alone gives: three specimens can agree by chance), and the interval E_w +/- t_{0.975, nu} se with
the Welch-Satterthwaite degrees of freedom nu = (sum_c A_c v_c)^2 / sum_c (A_c v_c)^2 / (n_c - 1):
with three specimens per type nu is about 2 and t about 4.3, as it must be for an interval from
three specimens. Chosen over a parametric bootstrap because it needs only the data (plus the
declared angle tolerance for b_c and sigma_c), costs one virtual test per specimen and one per
coupon type, and applies unchanged to measured coupons. It errs wide: in a Monte Carlo of three
TC0D specimens with the synthetic data's scatter (tests/test_coupon_interval.py) the plain t
interval (no floor) covers 89 % (the skewed d^2 scatter of three specimens), this one >= 99 %.
On the bundled synthetic coupons the joint fit's 3476 MPa against the truth 3415 is this angle
bias: their three TC0D specimens were cut 1.97, 1.42 and 1.79 deg off (mean d^2 = 3.0 deg^2
against 4/3 expected), about +30 MPa beyond the expected +31 MPa the correction removes.
"""

from __future__ import annotations

import contextlib
import dataclasses
import time
from pathlib import Path

import lmfit
import numpy as np
from scipy.interpolate import CubicSpline
from scipy.stats import t

from ..catalogue.datasets import load_dataset
from ..errors import InputError
from ..io.tensile import read_tensile
from ..records import Provenance, Record
from .model import CouponModel, read_coupon
from .virtual import CouponResult, simulate

CALIBRATION = ("TC0D", "TC90D")


@dataclasses.dataclass(frozen=True)
class CouponCurve(Record):
    """One measured (or synthetic) load-displacement curve of a coupon specimen."""

    coupon: str
    specimen: str
    displacement_m: np.ndarray
    force_N: np.ndarray
    synthetic: bool = False
    thickness_m: float = float("nan")
    angle_tolerance_deg: float = 0.0          # cord angles cut within +/- this (dataset.toml)


@dataclasses.dataclass(frozen=True)
class CurveFit(Record):
    """Residual statistics of one curve against the model (fig. 4.17's MR and STD)."""

    coupon: str
    specimen: str
    residual_mean_N: float
    residual_sd_N: float
    n_points: int
    modulus_estimate_Pa: float = float("nan")   # this curve alone (one Gauss-Newton step)
    specimen_modulus_Pa: float = float("nan")   # the same with its own measured thickness


@dataclasses.dataclass(frozen=True)
class InverseResult(Record):
    cord_modulus_Pa: float
    cord_modulus_stderr_Pa: float
    ply_thickness_m: float
    ply_thickness_stderr_m: float            # NaN when the thickness was held
    correlation: dict[str, float]
    objective_N2: float                      # f(x) of eq. 4.30 at the optimum
    curve_fits: tuple[CurveFit, ...]
    fitted: dict[str, CouponResult]          # TC0D / TC90D virtual tests at the optimum
    n_simulations: int
    wall_s: float
    synthetic: bool
    cord_area_m2: float = float("nan")
    cord_spacing_m: float = float("nan")
    between_curve_stderr_Pa: float = float("nan")
    specimen_modulus_Pa: float = float("nan")   # E_w: specimens combined, angle bias removed
    specimen_stderr_Pa: float = float("nan")    # se of E_w from the scatter between specimens
    specimen_dof: float = float("nan")          # its Welch-Satterthwaite degrees of freedom
    angle_bias_Pa: dict[str, float] = dataclasses.field(default_factory=dict)   # b_c per type
    angle_tolerance_deg: float = 0.0
    provenance: Provenance = dataclasses.field(default_factory=Provenance)

    def interval95_Pa(self) -> tuple[float, float]:
        """The 95 % interval of the cord modulus with specimen scatter (module docstring):
        E_w +/- t_{0.975, nu} se; NaN when a coupon type has fewer than two specimens."""
        half = t.ppf(0.975, self.specimen_dof) * self.specimen_stderr_Pa
        return (self.specimen_modulus_Pa - half, self.specimen_modulus_Pa + half)

    def modulus_summary(self) -> dict:
        """Plain values of the cord modulus for JSON: the joint fit's value, the honest
        ``stderr`` / ``interval95`` (specimen scatter) and the residual-based ones, named."""
        return {"value": self.cord_modulus_Pa, "specimens_combined": self.specimen_modulus_Pa,
                "stderr": self.specimen_stderr_Pa, "dof": self.specimen_dof,
                "interval95": list(self.interval95_Pa()),
                "angle_bias": dict(self.angle_bias_Pa),
                "angle_tolerance_deg": self.angle_tolerance_deg,
                "stderr_residual": self.cord_modulus_stderr_Pa,
                "interval95_residual": list(self.interval95_residual_Pa()),
                "between_curve_stderr": self.between_curve_stderr_Pa}

    def interval95_residual_Pa(self) -> tuple[float, float]:
        """E +/- 1.96 residual standard errors: measurement noise only, far too narrow for
        specimens that scatter (kept to show the difference)."""
        return (self.cord_modulus_Pa - 1.96 * self.cord_modulus_stderr_Pa,
                self.cord_modulus_Pa + 1.96 * self.cord_modulus_stderr_Pa)


def model_force(result: CouponResult, displacement_m: np.ndarray, sensitivity: bool = False):
    """L^model at the test displacements (cubic spline through the converged steps)."""
    y = result.dforce_dmodulus_N_per_Pa if sensitivity else result.force_N
    if len(y) != len(result.displacement_m):
        raise ValueError(f"{result.coupon}: virtual test run without sensitivity "
                         "(simulate(..., sensitivity=True))")
    return CubicSpline(result.displacement_m, y)(displacement_m)


def _usable(curve: CouponCurve, model: CouponModel) -> np.ndarray:
    d = np.asarray(curve.displacement_m)
    return (d >= 0.0) & (d <= model.max_displacement_m * (1 + 1e-9))


def curve_fit_stats(result: CouponResult, curve: CouponCurve, model: CouponModel) -> CurveFit:
    """MR and STD of model minus test, and the modulus this curve alone would give:
    E_i = E - sum(J r) / sum(J^2), J = dL/dE (one Gauss-Newton step from the joint optimum)."""
    keep = _usable(curve, model)
    d = curve.displacement_m[keep]
    res = model_force(result, d) - curve.force_N[keep]
    J = model_force(result, d, sensitivity=True)
    return CurveFit(coupon=curve.coupon, specimen=curve.specimen,
                    residual_mean_N=float(res.mean()), residual_sd_N=float(res.std(ddof=1)),
                    n_points=int(keep.sum()),
                    modulus_estimate_Pa=float(result.cord_modulus_Pa - J @ res / (J @ J)))


def between_curve_stderr(fits, results: dict[str, CouponResult], curves, models) -> float:
    """Standard error of the joint modulus from the spread of the per-curve estimates,
    weighted by each curve's information w_i = sum J^2:
    se^2 = sum w_i (E_i - E_w)^2 / ((n - 1) sum w_i). Unlike the residual-based standard
    error it includes specimen-to-specimen scatter (cord angles, thickness)."""
    w = []
    for f, cv in zip(fits, curves):
        keep = _usable(cv, models[cv.coupon])
        J = model_force(results[cv.coupon], cv.displacement_m[keep], sensitivity=True)
        w.append(J @ J)
    w, E = np.asarray(w), np.asarray([f.modulus_estimate_Pa for f in fits])
    mean = np.sum(w * E) / np.sum(w)
    return float(np.sqrt(np.sum(w * (E - mean) ** 2) / ((len(E) - 1) * np.sum(w))))


def specimen_modulus(model: CouponModel, nominal: CouponResult, curve: CouponCurve,
                     progress: bool = False) -> tuple[float, float]:
    """(E_i, w_i) of one specimen: one Gauss-Newton step from the joint optimum
    ``nominal.cord_modulus_Pa`` on a model with the specimen's own measured thickness (the
    type's ``model``, whose virtual test is ``nominal``, when its file reports none)."""
    E = nominal.cord_modulus_Pa
    own = np.isfinite(curve.thickness_m) and curve.thickness_m != model.thickness_m
    res = simulate(model.with_changes(thickness_m=curve.thickness_m), E, progress=progress,
                   sensitivity=True) if own else nominal
    keep = _usable(curve, model)
    d = curve.displacement_m[keep]
    r = model_force(res, d) - curve.force_N[keep]
    J = model_force(res, d, sensitivity=True)
    return float(E - J @ r / (J @ J)), float(J @ J)


def angle_shift(model: CouponModel, nominal: CouponResult, tolerance_deg: float,
                progress: bool = False) -> float:
    """dE(a): the cord-modulus change that matches both ply angles turned by the tolerance a,
    sum J (L_a - L_0) / sum J^2 over the virtual test's steps (the angle bias b_c = dE(a) / 3
    and its specimen-to-specimen SD dE(a) sqrt(4 / 45): module docstring)."""
    if tolerance_deg <= 0:
        return 0.0
    a, b = model.ply_angles_deg
    turned = simulate(model.with_changes(ply_angles_deg=(a + tolerance_deg, b + tolerance_deg)),
                      nominal.cord_modulus_Pa, progress=progress)
    J = nominal.dforce_dmodulus_N_per_Pa
    dL = model_force(turned, nominal.displacement_m) - nominal.force_N
    return float(J @ dL / (J @ J))


def combine_specimens(moduli_Pa, weights, groups,
                      floor_sd_Pa: dict | None = None) -> tuple[float, float, float]:
    """(E_w, se, nu) of the information-weighted mean of per-specimen moduli, the variance
    from the scatter within each group (coupon type), at least ``floor_sd_Pa[group]`` squared,
    and the Welch-Satterthwaite degrees of freedom (module docstring). se and nu are NaN when
    a group has fewer than two members."""
    E, w, g = np.asarray(moduli_Pa, float), np.asarray(weights, float), np.asarray(groups)
    W = w.sum()
    mean = float(w @ E / W)
    terms, dofs = [], []
    for c in dict.fromkeys(g):
        sel = g == c
        if sel.sum() < 2:
            return mean, float("nan"), float("nan")
        var = max(np.var(E[sel], ddof=1), (floor_sd_Pa or {}).get(c, 0.0) ** 2)
        terms.append(np.sum(w[sel] ** 2) * var / W**2)
        dofs.append(sel.sum() - 1)
    terms = np.asarray(terms)
    var = terms.sum()
    nu = var**2 / np.sum(terms**2 / np.asarray(dofs)) if var > 0 else float("inf")
    return mean, float(np.sqrt(var)), float(nu)


def measured_thickness(model: CouponModel, curves: list[CouponCurve]) -> CouponModel:
    """The model with the mean thickness its specimens' files report (the tread takes the
    difference; plies as modelled); unchanged when no file gives one."""
    t = [cv.thickness_m for cv in curves if np.isfinite(cv.thickness_m)]
    return model.with_changes(thickness_m=float(np.mean(t))) if t else model


def _in_turn(fn, *iterables) -> list:
    return [fn(*args) for args in zip(*iterables)]


@contextlib.contextmanager
def _virtual_tests(sweep, n_cases: int):
    """The map that runs independent virtual tests: on the executor of ``sweep`` (a
    :class:`~workbench.parallel.SweepOptions`), or one after the other here (None)."""
    if sweep is None:
        yield _in_turn
    else:
        with sweep.executor(n_cases) as ex:
            yield ex.map


def _sensitivity_test(model: CouponModel, cord_modulus_Pa: float, progress: bool) -> CouponResult:
    """A virtual test with dL/dE (module level: pickled to a sweep's worker)."""
    return simulate(model, cord_modulus_Pa, progress=progress, sensitivity=True)


def fit_cord_modulus(models: dict[str, CouponModel], curves: list[CouponCurve],
                     initial_modulus_Pa: float = 2.0e9, fit_ply_thickness: bool = False,
                     progress: bool = False,
                     angle_tolerance_deg: float | None = None, sweep=None) -> InverseResult:
    """Minimise eq. 4.30 over the calibration coupons (``models`` keyed TC0D, TC90D), then
    the specimens' own fits and their interval (:func:`specimen_modulus`,
    :func:`angle_bias`, :func:`combine_specimens`; one more virtual test per specimen with a
    measured thickness and per coupon type with an angle tolerance). The tolerance defaults
    to the largest the curves declare. ``sweep``: a
    :class:`~workbench.parallel.SweepOptions` to run the independent virtual tests (the two
    coupon types of each objective evaluation, the specimens, the turned angles) on its
    executor (``progress`` then shows nothing per test); None: one after the other here."""
    with _virtual_tests(sweep, len(CALIBRATION)) as in_parallel:
        return _fit_cord_modulus(models, curves, initial_modulus_Pa, fit_ply_thickness, progress,
                                 angle_tolerance_deg, in_parallel)


def _fit_cord_modulus(models, curves, initial_modulus_Pa, fit_ply_thickness, progress,
                      angle_tolerance_deg, in_parallel) -> InverseResult:
    t0 = time.perf_counter()
    shown = progress and in_parallel is _in_turn       # workers show no progress of their own
    missing = [c for c in CALIBRATION if c not in models]
    if missing:
        raise InputError(f"inverse fit needs coupon models for {', '.join(missing)}")
    by_coupon = {c: [cv for cv in curves if cv.coupon == c] for c in CALIBRATION}
    lacking = [c for c, cv in by_coupon.items() if not cv]
    if lacking:
        raise InputError(f"no load-displacement curves for {', '.join(lacking)}")
    models = {c: measured_thickness(models[c], by_coupon[c]) for c in CALIBRATION}
    data = {c: [(cv, _usable(cv, models[c])) for cv in by_coupon[c]] for c in CALIBRATION}
    cache: dict[tuple, dict[str, CouponResult]] = {}
    t_ply0 = models[CALIBRATION[0]].ply_thickness_m

    def run(params) -> dict[str, CouponResult]:
        E = params["E_GPa"].value * 1e9
        t = params["t_ply_mm"].value * 1e-3 if fit_ply_thickness else t_ply0
        key = (round(E, 3), round(t, 12))
        if key not in cache:
            cache[key] = dict(zip(CALIBRATION, in_parallel(
                _sensitivity_test, [models[c].with_changes(ply_thickness_m=t) for c in CALIBRATION],
                [E] * len(CALIBRATION), [shown] * len(CALIBRATION))))
        return cache[key]

    def residual(params):
        sims = run(params)
        return np.concatenate([model_force(sims[c], cv.displacement_m[k]) - cv.force_N[k]
                               for c in CALIBRATION for cv, k in data[c]])

    def jacobian(params):
        sims = run(params)
        dE = np.concatenate([model_force(sims[c], cv.displacement_m[k], sensitivity=True) * 1e9
                             for c in CALIBRATION for cv, k in data[c]])
        return dE[:, None]

    params = lmfit.Parameters()
    params.add("E_GPa", value=initial_modulus_Pa / 1e9)
    if fit_ply_thickness:
        params.add("t_ply_mm", value=t_ply0 * 1e3, min=0.2 * t_ply0 * 1e3, max=3 * t_ply0 * 1e3)
    kws = {} if fit_ply_thickness else {"Dfun": jacobian}
    out = lmfit.minimize(residual, params, method="leastsq", nan_policy="raise", **kws)
    if not out.success or out.params["E_GPa"].stderr is None:
        raise InputError(f"inverse fit did not converge ({out.message})")
    best = run(out.params)
    used = [cv for c in CALIBRATION for cv, _ in data[c]]
    t_best = out.params["t_ply_mm"].value * 1e-3 if fit_ply_thickness else t_ply0
    fitted_models = {c: models[c].with_changes(ply_thickness_m=t_best) for c in CALIBRATION}
    own = in_parallel(specimen_modulus, [fitted_models[cv.coupon] for cv in used],
                      [best[cv.coupon] for cv in used], used, [shown] * len(used))
    tol = max(cv.angle_tolerance_deg for cv in used) if angle_tolerance_deg is None \
        else angle_tolerance_deg
    shift = dict(zip(CALIBRATION, in_parallel(angle_shift, [fitted_models[c] for c in CALIBRATION],
                                              [best[c] for c in CALIBRATION], [tol] * len(CALIBRATION),
                                              [shown] * len(CALIBRATION))))
    bias = {c: dE / 3.0 for c, dE in shift.items()}
    E_w, se_w, nu = combine_specimens([E_i - bias[cv.coupon] for (E_i, _), cv in zip(own, used)],
                                      [w for _, w in own], [cv.coupon for cv in used],
                                      {c: abs(dE) * np.sqrt(4.0 / 45.0) for c, dE in shift.items()})
    fits = tuple(dataclasses.replace(curve_fit_stats(best[cv.coupon], cv, models[cv.coupon]),
                                     specimen_modulus_Pa=E_i)
                 for (E_i, _), cv in zip(own, used))
    corr = {}
    if fit_ply_thickness and out.params["E_GPa"].correl:
        corr = {"E_cord/t_ply": float(out.params["E_GPa"].correl.get("t_ply_mm", np.nan))}
    t_fit = out.params["t_ply_mm"] if fit_ply_thickness else None
    return InverseResult(
        cord_modulus_Pa=float(out.params["E_GPa"].value * 1e9),
        cord_modulus_stderr_Pa=float(out.params["E_GPa"].stderr * 1e9),
        ply_thickness_m=float(t_fit.value * 1e-3) if t_fit is not None else float(t_ply0),
        ply_thickness_stderr_m=float(t_fit.stderr * 1e-3) if t_fit is not None and t_fit.stderr
        else float("nan"),
        correlation=corr, objective_N2=float(np.sum(out.residual**2)), curve_fits=fits,
        fitted=best, n_simulations=2 * len(cache) + sum(
            np.isfinite(cv.thickness_m) and cv.thickness_m != models[cv.coupon].thickness_m
            for cv in used) + (len(CALIBRATION) if tol > 0 else 0),
        wall_s=time.perf_counter() - t0,
        synthetic=any(cv.synthetic for cv in curves),
        cord_area_m2=models[CALIBRATION[0]].cord.parameters["area_m2"],
        cord_spacing_m=models[CALIBRATION[0]].cord.parameters["spacing_m"],
        between_curve_stderr_Pa=between_curve_stderr(fits, best, used, models),
        specimen_modulus_Pa=E_w, specimen_stderr_Pa=se_w, specimen_dof=nu, angle_bias_Pa=bias,
        angle_tolerance_deg=float(tol),
        provenance=Provenance(parameters={"fit_ply_thickness": fit_ply_thickness,
                                          "initial_modulus_Pa": initial_modulus_Pa},
                              synthetic=any(cv.synthetic for cv in curves)).merged(
            *(m.provenance for m in models.values())))


def read_curves(folder: str | Path) -> list[CouponCurve]:
    """The coupon curves of a dataset folder (its dataset.toml lists each file's coupon)."""
    folder = Path(folder)
    toml_path = folder / "dataset.toml"
    if not toml_path.is_file():
        raise InputError("no dataset.toml in the coupon data folder", path=folder)
    ds = load_dataset(toml_path)
    # the cutting tolerance of the cord angles, as the lab declares it (never read from a
    # synthetic dataset's [truth]: the fit sees what a lab's dataset would give it)
    tolerance = ds.specimen.get("angle_tolerance_deg", 0.0)
    if not isinstance(tolerance, (int, float)) or tolerance < 0:
        raise InputError(f"[specimen] angle_tolerance_deg must be a number >= 0, found "
                         f"{tolerance!r}", path=toml_path)
    curves = []
    for f in ds.files:
        coupon = f.attributes.get("coupon")
        if coupon is None:
            raise InputError(f"[[files]] {f.path} lacks 'coupon' (TC0D, TC90D, TC45D, planar)",
                             path=toml_path)
        test = read_tensile(ds.path(f), dataset=ds)
        if test.extension_m is None or test.force_N is None:
            raise InputError("coupon file needs extension and load columns", path=ds.path(f))
        curves.append(CouponCurve(coupon=coupon, specimen=test.specimen,
                                  displacement_m=np.asarray(test.extension_m),
                                  force_N=np.asarray(test.force_N), synthetic=test.synthetic,
                                  thickness_m=float(test.thickness_m),
                                  angle_tolerance_deg=float(tolerance)))
    return curves


def predict(models: dict[str, CouponModel], fit: InverseResult, curves=(),
            coupons: tuple[str, ...] = ("TC45D", "planar"),
            progress: bool = False, sweep=None) -> dict[str, CouponResult]:
    """Virtual tests of the prediction coupons with the fitted cord modulus (section 4.4.3),
    each with its specimens' mean measured thickness when ``curves`` give one (with dL/dE:
    :func:`curve_fit_stats` gives each prediction curve's own modulus estimate); ``sweep`` as
    in :func:`fit_cord_modulus`."""
    names = [c for c in coupons if c in models]
    chosen = [measured_thickness(models[c], [cv for cv in curves if cv.coupon == c])
              .with_changes(ply_thickness_m=fit.ply_thickness_m) for c in names]
    n = len(names)
    with _virtual_tests(sweep, n) as in_parallel:
        return dict(zip(names, in_parallel(_sensitivity_test, chosen, [fit.cord_modulus_Pa] * n,
                                           [progress and in_parallel is _in_turn] * n)))


def prediction_fits(predictions: dict[str, CouponResult], curves,
                    models: dict[str, CouponModel]) -> tuple[CurveFit, ...]:
    """Residual statistics of the predictions against the curves of the same coupon type."""
    return tuple(curve_fit_stats(res, cv, models[name]) for name, res in predictions.items()
                 for cv in curves if cv.coupon == name)


def read_models(folder: str | Path) -> dict[str, CouponModel]:
    """Every coupon model (``*.toml`` with a [coupon] table) in a folder, keyed by name."""
    folder = Path(folder)
    paths = sorted(folder.glob("*.toml"))
    if not paths:
        raise InputError("no coupon models (*.toml) in folder", path=folder)
    models = [read_coupon(p) for p in paths]
    return {m.name: m for m in models}
