"""Hyperelastic fits with lmfit: one mode or several jointly, relative or absolute error.

Error measures (section 4.4.1.3):

    relative  (eq. 4.28)   E = sum_i (1 - T_i^model / T_i^test)^2
    absolute               E = sum_i (T_i^model - T_i^test)^2          [Pa^2]

The result, :class:`MaterialFit`, keeps values, standard errors and correlations from lmfit,
the residual mean and SD of T^test - T^model as in table 4.1 (Pa), per-mode errors, the Drucker
verdict over the range the card will be used in, and the Mooney-Rivlin plot data (eq. 4.25).
A fit that is unstable inside its check range says so (``stable = False``); it is never
reported as good.
"""

from __future__ import annotations

import dataclasses
from typing import Sequence

import lmfit
import numpy as np

from ..errors import InputError
from ..io.tensile import StressStretch
from ..records import Provenance, Record
from .hyperelastic import Model, get_model
from .stability import StabilityCheck, drucker_check

ERRORS = ("relative", "absolute")


@dataclasses.dataclass(frozen=True)
class ParameterEstimate(Record):
    value: float
    stderr: float | None = None


@dataclasses.dataclass(frozen=True)
class ModeError(Record):
    n_points: int
    mean_rel_error: float      # mean |1 - T_model / T_test|
    rms_error_Pa: float        # sqrt(mean (T_model - T_test)^2)


@dataclasses.dataclass(frozen=True)
class MooneyRivlinPlot(Record):
    """Eq. 4.25: y = T / (2 (lambda - lambda^-2)) against x = 1/lambda, uniaxial data and model."""

    inverse_stretch: np.ndarray
    reduced_stress_Pa: np.ndarray
    model_reduced_stress_Pa: np.ndarray


@dataclasses.dataclass(frozen=True)
class MaterialFit(Record):
    model: str
    parameters: dict[str, ParameterEstimate]
    correlations: dict[str, float]             # "C10:C20" -> correlation coefficient
    error_measure: str
    stretch_range: tuple[float, float]         # data used in the fit
    modes: dict[str, ModeError]
    residual_mean_Pa: float                    # mean of T_test - T_model, all points (table 4.1)
    residual_sd_Pa: float
    stability: StabilityCheck
    objective: float                           # the minimised error measure
    n_starts: int
    curves: tuple[StressStretch, ...]          # the data, as fitted (within stretch_range)
    mooney_rivlin: MooneyRivlinPlot | None = None
    provenance: Provenance = dataclasses.field(default_factory=Provenance)

    @property
    def values(self) -> dict[str, float]:
        return {k: v.value for k, v in self.parameters.items()}

    @property
    def stable(self) -> bool:
        return self.stability.stable

    def get_model(self) -> Model:
        return get_model(self.model)

    def warnings(self) -> list[str]:
        """One line per mode and direction where the model is unstable inside its check range."""
        out = []
        lo, hi = self.stability.check_range
        fitted = {c.mode: (float(np.min(c.stretch)), float(np.max(c.stretch))) for c in self.curves}
        for where, lam in sorted(self.stability.first_unstable.items(), key=lambda kv: abs(np.log(kv[1]))):
            if not lo <= lam <= hi:
                continue
            mode = where.split("_")[0]
            rng = fitted.get(mode)
            inside = rng is not None and rng[0] <= lam <= rng[1]
            out.append(f"Drucker-unstable (or undefined) in {where.replace('_', ' ')} at stretch {lam:.3g}: "
                       + ("inside the fitted data" if inside else "non-physical beyond the fitted data"))
        return out

    def summary(self) -> dict:
        """Plain values: the ``materials fit --json`` shape (moduli in Pa)."""
        return {
            "model": self.model,
            "parameters": {k: {"value": v.value, "stderr": v.stderr} for k, v in self.parameters.items()},
            "correlations": self.correlations,
            "modes": {m: {"mean_rel_error": e.mean_rel_error, "rms_error_Pa": e.rms_error_Pa,
                          "n_points": e.n_points} for m, e in self.modes.items()},
            "residual_mean": self.residual_mean_Pa,
            "residual_sd": self.residual_sd_Pa,
            "stable": self.stable,
            "stability_range": list(self.stability.stability_range),
            "check_range": list(self.stability.check_range),
            "warnings": self.warnings(),
            "error_measure": self.error_measure,
            "stretch_range": list(self.stretch_range),
            "shear_modulus_Pa": float(self.get_model().shear_modulus(**self.values)),
            "objective": self.objective,
            "synthetic_data": self.provenance.synthetic,
        }


def _trim(curve: StressStretch, lo: float, hi: float) -> StressStretch:
    lam, T = np.asarray(curve.stretch), np.asarray(curve.nominal_stress_Pa)
    keep = (lam >= lo) & (lam <= hi) & (np.abs(lam - 1.0) > 1e-9)
    return dataclasses.replace(curve, stretch=lam[keep], nominal_stress_Pa=T[keep])


def _start_values(model: Model, curves: Sequence[StressStretch], rng: np.random.Generator, k: int) -> dict:
    """Starting values scaled by the data: G estimated from the neo-Hookean form of each mode."""
    g = []
    for c in curves:
        lam, T = np.asarray(c.stretch), np.asarray(c.nominal_stress_Pa)
        nh = get_model("neo_hookean").nominal_stress(c.mode, lam, C10=0.5)  # = G = 1 response
        g.append(np.median(T / nh))
    G = float(np.median(g))
    start = {}
    ogden_alphas = ((1.5, 5.0, -2.0), (2.0, -2.0, 4.0), (1.0, 3.0, -1.0))
    for name in model.parameters:
        kind = model.scales[name]
        if kind == "modulus":
            if model.name.startswith("ogden"):
                i = int(name[-1]) - 1
                n = len(model.parameters) // 2
                a = ogden_alphas[k % 3][i] if k < 3 else rng.uniform(-6, 8)
                start[name] = 2 * G / n / a if abs(a) > 0.1 else G
                start[f"alpha{i + 1}"] = a
            elif name in ("C10", "mu"):
                start[name] = 0.5 * G if name == "C10" else G
            else:
                start[name] = 0.02 * G * (rng.standard_normal() if k else 1.0)
        elif kind == "stretch":
            start[name] = 3.0 + 4.0 * rng.random() if k else 5.0
        elif kind == "invariant":
            start[name] = 20.0 + 80.0 * rng.random() if k else 50.0
    return start


def fit_hyperelastic(model_name: str, curves: Sequence[StressStretch], error: str = "relative",
                     stretch_range: tuple[float, float] | None = None, bounds: dict | None = None,
                     starts: int | None = None, check_range: tuple[float, float] | None = None,
                     seed: int = 0) -> MaterialFit:
    """Fit ``model_name`` to one or several homogeneous-mode curves jointly.

    ``stretch_range`` limits the data used; ``bounds`` maps a parameter to (min, max) in SI;
    ``starts`` is the number of starting points (default 1, or 8 for Ogden, whose objective is
    multimodal); ``check_range`` is where Drucker stability must hold (default: the fitted range,
    widened to at least 0.5..2.0 in stretch, in every mode, tension and compression).
    """
    model = get_model(model_name)
    if error not in ERRORS:
        raise InputError(f"unknown error measure '{error}' (expected relative or absolute)")
    if not curves:
        raise InputError("no data to fit")
    lo, hi = stretch_range or (0.0, np.inf)
    used = [_trim(c, lo, hi) for c in curves]
    used = [c for c in used if len(c.stretch)]
    n_points = sum(len(c.stretch) for c in used)
    if n_points < len(model.parameters):
        raise InputError(f"{n_points} data points in stretch range {lo:g}..{hi:g}: model "
                         f"{model.name} has {len(model.parameters)} parameters")
    if error == "relative" and any(np.any(np.asarray(c.nominal_stress_Pa) == 0) for c in used):
        raise InputError("relative error (eq. 4.28) needs non-zero test stresses; use --error absolute")
    lam_all = np.concatenate([c.stretch for c in used])
    data_range = (float(lam_all.min()), float(lam_all.max()))
    if check_range is None:
        check_range = (min(0.5, 1.0 / data_range[1]), max(2.0, data_range[1]))

    T_scale = float(np.median(np.abs(np.concatenate([c.nominal_stress_Pa for c in used]))))

    def residual(params):
        p = params.valuesdict()
        out = []
        for c in used:
            Tm = model.nominal_stress(c.mode, c.stretch, **p)
            Tt = np.asarray(c.nominal_stress_Pa)
            out.append(1.0 - Tm / Tt if error == "relative" else (Tm - Tt) / T_scale)
        r = np.concatenate(out)
        return np.where(np.isfinite(r), r, 1e3)

    rng = np.random.default_rng(seed)
    n_starts = starts or (8 if model.name.startswith("ogden") else 1)
    best = None
    for k in range(n_starts):
        params = lmfit.Parameters()
        for name, value in _start_values(model, used, rng, k).items():
            b = (bounds or {}).get(name, (-np.inf, np.inf))
            if model.scales[name] in ("stretch", "invariant"):
                b = (max(b[0], 1.0 + 1e-6 if model.scales[name] == "stretch" else 1e-6), b[1])
            params.add(name, value=float(np.clip(value, *b)), min=b[0], max=b[1])
        try:
            result = lmfit.minimize(residual, params, method="least_squares", nan_policy="raise")
        except ValueError:
            continue
        if best is None or result.chisqr < best.chisqr:
            best = result
    if best is None:
        raise InputError(f"the {model.name} fit failed from every start")

    p = best.params.valuesdict()
    scale = T_scale if error == "absolute" else 1.0
    estimates = {n: ParameterEstimate(float(best.params[n].value),
                                      None if best.params[n].stderr is None else float(best.params[n].stderr))
                 for n in model.parameters}
    correlations = {}
    for a in model.parameters:
        for b, c in (best.params[a].correl or {}).items():
            if model.parameters.index(b) > model.parameters.index(a):
                correlations[f"{a}:{b}"] = float(c)
    modes, resid = {}, []
    for mode in sorted({c.mode for c in used}):
        Tt = np.concatenate([c.nominal_stress_Pa for c in used if c.mode == mode])
        lam = np.concatenate([c.stretch for c in used if c.mode == mode])
        Tm = model.nominal_stress(mode, lam, **p)
        resid.append(Tt - Tm)
        modes[mode] = ModeError(int(len(Tt)), float(np.mean(np.abs(1 - Tm / Tt))),
                                float(np.sqrt(np.mean((Tm - Tt) ** 2))))
    resid = np.concatenate(resid)
    mr = None
    uni = [c for c in used if c.mode == "uniaxial"]
    if uni:
        lam = np.concatenate([c.stretch for c in uni])
        T = np.concatenate([c.nominal_stress_Pa for c in uni])
        order = np.argsort(lam)
        lam, T = lam[order], T[order]
        denom = 2.0 * (lam - lam**-2)
        mr = MooneyRivlinPlot(1.0 / lam, T / denom, model.nominal_stress("uniaxial", lam, **p) / denom)
    prov = Provenance()
    for c in curves:
        prov = prov.merged(c.provenance)
    prov = prov.merged(model=model.name, error=error, stretch_range=[lo, min(hi, 1e300)],
                       starts=n_starts, seed=seed)
    return MaterialFit(
        model=model.name, parameters=estimates, correlations=correlations, error_measure=error,
        stretch_range=data_range, modes=modes, residual_mean_Pa=float(np.mean(resid)),
        residual_sd_Pa=float(np.std(resid, ddof=1)) if len(resid) > 1 else 0.0,
        stability=drucker_check(model, p, check_range), objective=float(best.chisqr * scale**2),
        n_starts=n_starts, curves=tuple(used), mooney_rivlin=mr, provenance=prov)
