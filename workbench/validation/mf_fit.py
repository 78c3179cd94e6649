"""Fitting the Magic Formula (pure slip) to slip curves with lmfit, in the usual order.

Order (as in Pacejka 2012, section 4.3.3, and MF-Tool practice): lateral force first, then the
aligning moment (whose trail and residual torque use the fitted Fy), and the longitudinal force
independently. For each force the coefficients are freed stage by stage, each stage starting
from the last: (1) shape at the nominal condition, (2) load dependence, (3) camber, (4) pressure,
then (5) all freed coefficients together on all curves. Stages (1)-(2) use the curves at zero
inclination and nominal pressure. A dependence is fitted only if the data spans it (two or more
levels; quadratic terms three or more); otherwise its coefficients keep their start values (0).

The curves are :class:`~workbench.metrics.curves.SlipSweep` records (SAE J670), measured or
simulated; drive/brake curves must use the SAE slip ratio ``sx_sae`` (the MF's kappa). Residuals
are normalised by the load (by load x R0 for Mz). The physical-admissibility constraints of
:func:`~workbench.validation.mf_admissibility.admissibility` (c <= 0) enter as penalties
``PENALTY_WEIGHT * max(c, 0)`` and are reported with the fit.
"""

from __future__ import annotations

import dataclasses
import math
import sys
import types
from typing import Callable, Sequence

import lmfit
import numpy as np
from threadpoolctl import threadpool_limits
from tqdm import tqdm

from ..errors import InputError
from ..metrics.curves import SlipSweep
from ..metrics.slip import (cornering_stiffness_N_per_deg, longitudinal_stiffness_N, peak_magnitude, peak_mu,
                            rms)
from ..records import Provenance, Record
from .magic_formula import MFParameters, coefficient_keys, family, sae_fx, sae_fy, sae_mz
from .mf_admissibility import OperatingRange, admissibility, violations

PENALTY_WEIGHT = 100.0

#: (stage name, coefficients, dependence it needs: None | "load" | "ia" | "pressure", levels needed)
STAGES: dict[str, dict[int, list[tuple[str, tuple[str, ...], str | None, int]]]] = {
    "fy": {
        61: [("shape", ("PCY1", "PDY1", "PEY1", "PEY3", "PKY1", "PHY1", "PVY1"), None, 1),
             ("load", ("PDY2", "PEY2", "PKY2", "PHY2", "PVY2"), "load", 2),
             ("camber", ("PDY3", "PEY4", "PKY3", "PKY6", "PVY3"), "ia", 2),
             ("camber x load", ("PKY7", "PVY4"), "ia+load", 2),
             ("pressure", ("PPY1", "PPY2", "PPY3"), "pressure", 2),
             ("pressure squared", ("PPY4",), "pressure", 3)],
        52: [("shape", ("PCY1", "PDY1", "PEY1", "PEY3", "PKY1", "PHY1", "PVY1"), None, 1),
             ("load", ("PDY2", "PEY2", "PKY2", "PHY2", "PVY2"), "load", 2),
             ("camber", ("PDY3", "PEY4", "PKY3", "PHY3", "PVY3"), "ia", 2),
             ("camber x load", ("PVY4",), "ia+load", 2)]},
    "mz": {
        61: [("shape", ("QBZ1", "QCZ1", "QDZ1", "QEZ1", "QEZ4", "QHZ1", "QDZ6"), None, 1),
             ("load", ("QBZ2", "QDZ2", "QEZ2", "QHZ2", "QDZ7"), "load", 2),
             ("load squared", ("QBZ3", "QEZ3"), "load", 3),
             ("camber", ("QBZ4", "QDZ3", "QDZ8", "QHZ3"), "ia", 2),
             ("camber x load", ("QDZ9", "QHZ4"), "ia+load", 2),
             ("pressure", ("PPZ1", "PPZ2"), "pressure", 2)],
        52: [("shape", ("QBZ1", "QCZ1", "QDZ1", "QEZ1", "QEZ4", "QHZ1", "QDZ6"), None, 1),
             ("load", ("QBZ2", "QDZ2", "QEZ2", "QHZ2", "QDZ7"), "load", 2),
             ("load squared", ("QBZ3", "QEZ3"), "load", 3),
             ("camber", ("QBZ4", "QDZ3", "QDZ8", "QHZ3"), "ia", 2),
             ("camber x load", ("QDZ9", "QHZ4"), "ia+load", 2)]},
    "fx": {
        61: [("shape", ("PCX1", "PDX1", "PEX1", "PEX4", "PKX1", "PHX1", "PVX1"), None, 1),
             ("load", ("PDX2", "PEX2", "PKX2", "PHX2", "PVX2"), "load", 2),
             ("load squared", ("PEX3", "PKX3"), "load", 3),
             ("camber", ("PDX3",), "ia", 2),
             ("pressure", ("PPX1", "PPX3"), "pressure", 2),
             ("pressure squared", ("PPX2", "PPX4"), "pressure", 3)],
        52: [("shape", ("PCX1", "PDX1", "PEX1", "PEX4", "PKX1", "PHX1", "PVX1"), None, 1),
             ("load", ("PDX2", "PEX2", "PKX2", "PHX2", "PVX2"), "load", 2),
             ("load squared", ("PEX3", "PKX3"), "load", 3),
             ("camber", ("PDX3",), "ia", 2)]},
}
#: bounds of the coefficients that have a physical range; all others (-50, 50)
BOUNDS = {"PCY1": (1.0, 2.0), "PDY1": (0.05, 6.0), "PEY1": (-20.0, 1.0), "PKY1": (-300.0, -0.1),
          "PKY2": (0.1, 20.0), "PHY1": (-0.1, 0.1), "PVY1": (-0.5, 0.5), "PCX1": (1.0, 2.0),
          "PDX1": (0.05, 6.0), "PEX1": (-20.0, 1.0), "PKX1": (0.1, 300.0), "PHX1": (-0.1, 0.1),
          "PVX1": (-0.5, 0.5), "QBZ1": (0.1, 100.0), "QCZ1": (0.1, 3.0), "QDZ1": (0.0, 1.0),
          "QEZ1": (-50.0, 1.0), "QHZ1": (-0.1, 0.1), "QDZ6": (-0.1, 0.1)}


@dataclasses.dataclass(frozen=True)
class FitStep(Record):
    """One step of the staged fit (module docstring): the force, the stage of :data:`STAGES` (or
    "all"), the coefficients it varied and lmfit's result."""

    force: str
    stage: str
    varied: tuple[str, ...]
    n_curves: int
    chisqr: float
    redchi: float
    nfev: int
    success: bool
    message: str
    values: dict[str, float]
    stderr: dict[str, float]


@dataclasses.dataclass(frozen=True)
class CurveError(Record):
    """How well the fitted MF reproduces one curve: RMS in N and relative to the curve's peak."""

    force: str
    test: str
    pressure_Pa: float
    load_N: float
    ia_deg: float
    rms_N: float
    rms_relative: float


@dataclasses.dataclass(frozen=True)
class MFFit(Record):
    parameters: MFParameters
    stages: tuple[FitStep, ...]
    curve_errors: tuple[CurveError, ...]
    constraints: dict[str, float]
    admissible: bool
    operating_range: OperatingRange
    provenance: Provenance = dataclasses.field(default_factory=Provenance)

    def worst_rms_relative(self, force: str | None = None) -> float:
        errs = [e.rms_relative for e in self.curve_errors if force is None or e.force == force]
        return max(errs) if errs else float("nan")


def _model(force: str) -> Callable:
    return {"fy": lambda v, t, c: sae_fy(v, t, c.load_N, c.slip, c.ia_deg, c.pressure_Pa),
            "mz": lambda v, t, c: sae_mz(v, t, c.load_N, c.slip, c.ia_deg, c.pressure_Pa),
            "fx": lambda v, t, c: sae_fx(v, t, c.load_N, c.slip, c.ia_deg, c.pressure_Pa)}[force]


def _data(force: str, c: SlipSweep) -> np.ndarray:
    return c.mz_Nm if force == "mz" else c.force_N


def _levels(values: Sequence[float], tol: float) -> int:
    levels: list[float] = []
    for v in sorted(values):
        if not levels or v - levels[-1] > tol:
            levels.append(v)
    return len(levels)


def start_parameters(curves: Sequence[SlipSweep], fittyp: int = 61, fnomin_N: float | None = None,
                     nompres_Pa: float | None = None, unloaded_radius_m: float = 0.2286,
                     longvl_m_per_s: float | None = None) -> MFParameters:
    """Start values from the data: FNOMIN the median load, NOMPRES the median pressure, mu from
    the peaks, PKY1 and PKX1 from the slopes at zero slip; shape factors at typical values."""
    loads = [c.load_N for c in curves]
    fz0 = float(np.median(loads)) if fnomin_N is None else fnomin_N
    p0 = float(np.median([c.pressure_Pa for c in curves])) if nompres_Pa is None else nompres_Pa
    speeds = [c.speed_m_per_s for c in curves if np.isfinite(c.speed_m_per_s)]
    v0 = longvl_m_per_s if longvl_m_per_s is not None else float(np.median(speeds)) if speeds else 0.0
    co = {"PCY1": 1.3, "PKY2": 1.5, "PKY4": 2.0, "PCX1": 1.6, "QBZ1": 10.0, "QCZ1": 1.2,
          "QDZ1": 0.1, "QEZ1": -1.0, "QBZ9": 10.0}
    lat = [c for c in curves if c.test == "cornering"]
    lon = [c for c in curves if c.test == "drive-brake"]
    if lat:
        co["PDY1"] = float(np.median([peak_mu(c) for c in lat]))
        ref = min(lat, key=lambda c: abs(c.load_N - fz0))
        kya = -math.degrees(cornering_stiffness_N_per_deg(ref))   # ISO-W, N/rad
        shape = math.sin(co["PKY4"] * math.atan(ref.load_N / (co["PKY2"] * fz0))) if fittyp == 61 \
            else math.sin(2 * math.atan(ref.load_N / (co["PKY2"] * fz0)))
        co["PKY1"] = float(np.clip(kya / (fz0 * shape), *BOUNDS["PKY1"]))
    if lon:
        co["PDX1"] = float(np.median([peak_mu(c) for c in lon]))
        ref = min(lon, key=lambda c: abs(c.load_N - fz0))
        co["PKX1"] = float(np.clip(longitudinal_stiffness_N(ref) / ref.load_N, *BOUNDS["PKX1"]))
    return MFParameters(fittyp=fittyp, fnomin_N=fz0, unloaded_radius_m=unloaded_radius_m,
                        nompres_Pa=p0, longvl_m_per_s=v0, coefficients=co)


def fit_magic_formula(curves: Sequence[SlipSweep], start: MFParameters | None = None,
                      fittyp: int = 61, progress: bool = False, **start_kw) -> MFFit:
    """Fit MF pure-slip coefficients to ``curves`` (see the module docstring); ``progress``
    shows the stages on stderr (tqdm). BLAS runs single-threaded here: the Jacobians are a few
    hundred by a few tens, where threads cost more than they give (20 ms against 1.4 ms per SVD
    measured on this 2-core machine under load)."""
    with threadpool_limits(limits=1, user_api="blas"):
        return _fit(curves, start, fittyp, progress, **start_kw)


def _fit(curves, start, fittyp, progress, **start_kw) -> MFFit:
    curves = list(curves)
    if not curves:
        raise InputError("no curves to fit")
    for c in curves:
        if c.test == "drive-brake" and c.slip_quantity != "sx_sae":
            raise InputError(f"drive/brake curve '{c.label}' uses {c.slip_quantity}; the Magic "
                             "Formula's kappa is the SAE slip ratio: give sx_sae curves (SL channel)")
    if start is not None:   # its FITTYP; reference values overridden where given
        params = dataclasses.replace(start, **{k: v for k, v in start_kw.items() if v is not None})
    else:
        params = start_parameters(curves, fittyp, **start_kw)
    fittyp = params.fittyp
    rng = OperatingRange(load_N=(min(c.load_N for c in curves), max(c.load_N for c in curves)),
                         ia_deg=(min(c.ia_deg for c in curves), max(c.ia_deg for c in curves)),
                         pressure_Pa=(min(c.pressure_Pa for c in curves), max(c.pressure_Pa for c in curves)))
    allowed = set(coefficient_keys(fittyp))
    stages: list[FitStep] = []
    bar = tqdm(desc="MF fit", unit="stage", disable=not progress, file=sys.stderr, leave=False)
    order = [("fy", "cornering", ("fy",)), ("mz", "cornering", ("fy", "mz")), ("fx", "drive-brake", ("fx",))]
    for force, test, checks in order:
        group = [c for c in curves if c.test == test and (force != "mz" or len(c.mz_Nm) == len(c.slip))]
        if not group:
            continue
        nominal = [c for c in group if abs(c.ia_deg) < 0.25
                   and abs(c.pressure_Pa - params.nompres_Pa) <= 0.03 * params.nompres_Pa] or group
        n_load = _levels([c.load_N for c in group], 0.05 * params.fnomin_N)
        n_ia = _levels([c.ia_deg for c in group], 0.25)
        n_p = _levels([c.pressure_Pa for c in group], 0.03 * params.nompres_Pa)
        levels = {None: 99, "load": n_load, "ia": n_ia, "pressure": n_p, "ia+load": min(n_ia, n_load)}
        free: list[str] = []
        for name, keys, needs, n_needed in STAGES[force][family(fittyp)]:
            if levels[needs] < n_needed:
                continue
            free += [k for k in keys if k in allowed]
            data = nominal if needs in (None, "load") else group
            bar.set_postfix_str(f"{force}: {name}")
            params, res = _fit_stage(lmfit, params, force, data, tuple(free), rng, checks)
            stages.append(_fit_step(force, name, tuple(free), len(data), res))
            bar.update()
        params, res = _fit_stage(lmfit, params, force, group, tuple(free), rng, checks)
        stages.append(_fit_step(force, "all", tuple(free), len(group), res))
        bar.update()
    bar.close()
    constraints = admissibility(params.values(), fittyp, rng, _present(curves))
    errors = tuple(_curve_error(params, force, c) for force, test, _ in order
                   for c in curves if c.test == test and (force != "mz" or len(c.mz_Nm) == len(c.slip)))
    prov = Provenance(synthetic=any(c.provenance.synthetic or c.source == "synthetic" for c in curves))
    prov = prov.merged(*(c.provenance for c in curves), mf_fit={"fittyp": fittyp,
                                                               "penalty_weight": PENALTY_WEIGHT})
    params = dataclasses.replace(params, provenance=prov)
    return MFFit(parameters=params, stages=tuple(stages), curve_errors=errors,
                 constraints=constraints, admissible=not violations(constraints),
                 operating_range=rng, provenance=prov)


def _present(curves) -> tuple[str, ...]:
    out = []
    if any(c.test == "cornering" for c in curves):
        out.append("fy")
        if any(len(c.mz_Nm) == len(c.slip) for c in curves if c.test == "cornering"):
            out.append("mz")
    if any(c.test == "drive-brake" for c in curves):
        out.append("fx")
    return tuple(out)


def _fit_stage(lmfit, params: MFParameters, force: str, data: list[SlipSweep], free: tuple[str, ...],
               rng: OperatingRange, checks: tuple[str, ...]):
    base = params.values()
    model = _model(force)
    # all curves as one set of points (the MF functions broadcast over load, IA and pressure)
    each = lambda value: np.concatenate([np.full(len(c.slip), value(c), float) for c in data])  # noqa: E731
    stacked = types.SimpleNamespace(slip=np.concatenate([c.slip for c in data]), load_N=each(lambda c: c.load_N),
                                    ia_deg=each(lambda c: c.ia_deg), pressure_Pa=each(lambda c: c.pressure_Pa))
    weight = 1.0 / (stacked.load_N * (params.unloaded_radius_m if force == "mz" else 1.0))
    target = np.concatenate([_data(force, c) for c in data])
    lp = lmfit.Parameters()
    for k in free:
        lo, hi = BOUNDS.get(k, (-50.0, 50.0))
        lp.add(k, value=float(np.clip(base[k], lo, hi)), min=lo, max=hi)

    def residual(lpv):
        v = {**base, **lpv.valuesdict()}
        c = admissibility(v, params.fittyp, rng, checks)
        return np.concatenate([(model(v, params.fittyp, stacked) - target) * weight,
                               PENALTY_WEIGHT * np.maximum(np.fromiter(c.values(), float), 0.0)])

    res = lmfit.minimize(residual, lp, method="least_squares", nan_policy="raise")
    return params.with_coefficients(**{k: float(res.params[k].value) for k in free}), res


def _fit_step(force, name, free, n, res) -> FitStep:
    return FitStep(force=force, stage=name, varied=free, n_curves=n, chisqr=float(res.chisqr),
                       redchi=float(res.redchi), nfev=int(res.nfev), success=bool(res.success),
                       message=str(res.message), values={k: float(res.params[k].value) for k in free},
                       stderr={k: float(res.params[k].stderr) if res.params[k].stderr is not None
                               else float("nan") for k in free})


def _curve_error(params: MFParameters, force: str, c: SlipSweep) -> CurveError:
    r = _model(force)(params.values(), params.fittyp, c) - _data(force, c)
    rms_N = rms(r)
    return CurveError(force=force, test=c.test, pressure_Pa=c.pressure_Pa, load_N=c.load_N,
                      ia_deg=c.ia_deg, rms_N=rms_N, rms_relative=rms_N / peak_magnitude(_data(force, c)))


def rms_relative(params: MFParameters, force: str, curve: SlipSweep) -> float:
    """RMS of (MF - curve) over the curve's points, relative to the curve's peak |value|."""
    return _curve_error(params, force, curve).rms_relative


def model_curve(params: MFParameters, like: SlipSweep, slip: np.ndarray | None = None,
                sx_per_sr: float | None = None) -> SlipSweep:
    """The MF's curve on ``like``'s condition (at its slip points, or ``slip``): a steady curve
    comparable with measured ones. A drive/brake curve on ``sr_loaded`` needs ``sx_per_sr``
    (:attr:`~workbench.validation.segment.Condition.sx_per_sr`): kappa = (1 + SR) sx_per_sr - 1."""
    x = like.slip if slip is None else np.asarray(slip, float)
    c = dataclasses.replace(like, slip=x, force_N=np.zeros_like(x), mz_Nm=np.zeros(0))
    force = "fy" if like.test == "cornering" else "fx"
    kappa_curve = c
    if like.test == "drive-brake" and like.slip_quantity == "sr_loaded":
        if sx_per_sr is None or not np.isfinite(sx_per_sr):
            raise InputError("the Magic Formula's slip ratio is sx_sae; an sr_loaded curve needs "
                             "the condition's sx_per_sr (an SL channel)")
        kappa_curve = dataclasses.replace(c, slip_quantity="sx_sae", slip=(1 + x) * sx_per_sr - 1)
    v = params.values()
    mz = _model("mz")(v, params.fittyp, c) if force == "fy" else np.zeros(0)
    return dataclasses.replace(c, direction="steady",
                               force_N=_model(force)(v, params.fittyp, kappa_curve),
                               mz_Nm=mz, source="magic-formula", label=f"MF {params.fittyp}",
                               provenance=params.provenance)
