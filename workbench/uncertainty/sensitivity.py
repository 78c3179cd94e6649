"""Global sensitivity and uncertainty bands of any scalar model output (SALib inside).

Knows nothing of tires or coupons: a model is a picklable function ``f(values) -> float`` of
a dict ``{input name: value in SI}``, its inputs a list of :class:`UncertainInput`. The designs
live on the unit hypercube u in [0, 1]^k; each input maps u to its value through its quantile
function, x = F^-1(u) (uniform: lo + u (hi - lo)). Variance-based indices are invariant under
such monotone maps of independent inputs, and Morris' elementary effects are then per unit of
probability, the same scale for every input (what its ranking needs). Unbounded distributions
are cut at their 0.5 % and 99.5 % quantiles (Morris' grid reaches u = 0 and 1).

* Morris screening (Morris 1991; Campolongo et al. 2007, mu*): r trajectories of k + 1 runs on
  a p-level grid with step Delta = p / (2 (p - 1)); elementary effect
  EE_j = (f(u + Delta e_j) - f(u)) / Delta, mu*_j = mean |EE_j|, sigma_j = SD of EE_j
  (SALib.sample.morris / SALib.analyze.morris; mu*'s confidence by bootstrap).
* Sobol indices (Saltelli 2010 design, Jansen estimators in SALib.analyze.sobol):
  S1_j = V[E(f | x_j)] / V(f), ST_j = E[V(f | x_~j)] / V(f) from N (k + 2) runs, each with its
  95 % bootstrap confidence half-width.
* Latin-hypercube band: n stratified runs, the output's 5 / 50 / 95 % quantiles (``band``).

*Joint constraints* (``feasible``): where the inputs cannot take every combination of their
ranges (a tire whose bands do not fit in its wall is no tire), a predicate ``feasible(values)``
says which points exist. The distribution is then the product distribution conditioned on the
feasible set, sampled by rejection: Morris keeps the first r of ``oversample`` x r trajectories
whose k + 1 points are all feasible, the band the first n feasible points of an
``oversample`` x n hypercube (stratified no longer exactly, uniform over the feasible set);
too few feasible is an error naming the counts. Sobol's design cannot lose rows: an infeasible
point there is an error. The records count the rejected trajectories or points.

Runs go through an ``executor``: anything with ``map(fn, iterable)`` returning the results in
order (the builtin ``map``, a :class:`concurrent.futures.ProcessPoolExecutor`, or any executor of
:func:`workbench.parallel.executor`: serial, local processes, Dask).
"""

from __future__ import annotations

import dataclasses
import time
from typing import Callable

import numpy as np
from scipy import stats

from ..errors import InputError
from ..parallel import Executor
from ..records import Record

DISTRIBUTIONS = {"uniform": 2, "normal": 2, "student_t": 3}
TAIL = 0.005   # unbounded distributions are cut at these quantiles


@dataclasses.dataclass(frozen=True)
class UncertainInput(Record):
    """One uncertain input: ``distribution`` "uniform" (parameters lo, hi), "normal" (mean,
    sd) or "student_t" (location, scale, degrees of freedom); values in SI, ``unit`` the SI
    unit they are in, ``source`` where the spread comes from, ``key`` what it perturbs."""

    name: str
    distribution: str
    parameters: tuple[float, ...]
    unit: str
    source: str
    key: str = ""

    def __post_init__(self):
        n = DISTRIBUTIONS.get(self.distribution)
        if n is None:
            raise InputError(f"input '{self.name}': distribution '{self.distribution}' unknown "
                             f"(expected {', '.join(DISTRIBUTIONS)})")
        if len(self.parameters) != n:
            raise InputError(f"input '{self.name}': {self.distribution} takes {n} parameters, "
                             f"found {len(self.parameters)}")
        lo, hi = self.parameters[:2]
        dof_ok = self.distribution != "student_t" or self.parameters[2] > 0
        if not (np.isfinite(lo) and np.isfinite(hi) and dof_ok
                and hi > (lo if self.distribution == "uniform" else 0)):
            raise InputError(f"input '{self.name}': {self.distribution} parameters "
                             f"{self.parameters} are not a spread (hi > lo, sd > 0)")

    def value(self, u):
        """x = F^-1(u) for u in [0, 1] (module docstring)."""
        u = np.asarray(u, float)
        if self.distribution == "uniform":
            lo, hi = self.parameters
            return lo + u * (hi - lo)

        q = TAIL + (1 - 2 * TAIL) * u
        if self.distribution == "normal":
            return stats.norm.ppf(q, *self.parameters)
        loc, scale, dof = self.parameters
        return stats.t.ppf(q, dof, loc, scale)


@dataclasses.dataclass(frozen=True)
class Sensitivity(Record):
    """Indices of one output: Morris' (``mu_star`` etc.) and / or Sobol's (``S1``, ``ST``),
    per input in ``names`` order (NaN where not computed), the runs and wall time."""

    output: str
    unit: str
    names: tuple[str, ...]
    mu_star: np.ndarray
    mu_star_conf: np.ndarray
    sigma: np.ndarray
    S1: np.ndarray
    S1_conf: np.ndarray
    ST: np.ndarray
    ST_conf: np.ndarray
    runs: int
    wall_s: float
    rejected: int = 0           # Morris trajectories outside the joint constraint

    def ranking(self) -> list[dict]:
        """Inputs by decreasing ST (where computed), else mu*; plain values."""
        key = self.ST if np.all(np.isfinite(self.ST)) else self.mu_star
        order = np.argsort(-np.nan_to_num(key, nan=-np.inf), kind="stable")
        return [{"input": self.names[i], "mu_star": float(self.mu_star[i]),
                 "mu_star_conf": float(self.mu_star_conf[i]), "sigma": float(self.sigma[i]),
                 "S1": float(self.S1[i]), "S1_conf": float(self.S1_conf[i]),
                 "ST": float(self.ST[i]), "ST_conf": float(self.ST_conf[i])} for i in order]


@dataclasses.dataclass(frozen=True)
class Band(Record):
    """The output's 5, 50 and 95 % quantiles over a Latin-hypercube sample of the inputs."""

    output: str
    unit: str
    p05: float
    p50: float
    p95: float
    samples: np.ndarray         # (n, k) input values, SI
    values: np.ndarray          # (n,) output
    runs: int
    wall_s: float
    rejected: int = 0           # hypercube points outside the joint constraint


def problem(inputs: list[UncertainInput]) -> dict:
    """SALib's problem on the unit hypercube."""
    names = [i.name for i in inputs]
    if len(set(names)) != len(names) or not names:
        raise InputError(f"uncertain inputs must have distinct names, found {names}")
    return {"num_vars": len(inputs), "names": names, "bounds": [[0.0, 1.0]] * len(inputs)}


def physical(inputs: list[UncertainInput], U: np.ndarray) -> np.ndarray:
    """Each row of unit-cube points as input values (SI)."""
    return np.column_stack([inp.value(U[:, j]) for j, inp in enumerate(inputs)])


class _Call:
    """``fn`` of a dict built from one row and the fixed values (picklable for processes)."""

    def __init__(self, fn: Callable[[dict], float], names: list[str], fixed: dict):
        self.fn, self.names, self.fixed = fn, names, fixed

    def __call__(self, row) -> float:
        return float(self.fn({**self.fixed, **dict(zip(self.names, (float(v) for v in row)))}))


def evaluate(fn: Callable[[dict], float], inputs: list[UncertainInput], X: np.ndarray,
             executor=None, fixed: dict | None = None, progress: str | None = None) -> np.ndarray:
    """f at every row of X (input values; ``fixed`` the inputs held) through
    ``executor.map`` (the builtin map if None); a :class:`workbench.parallel.Executor` shows
    a bar named ``progress``."""
    call = _Call(fn, [i.name for i in inputs], dict(fixed or {}))
    if isinstance(executor, Executor):
        Y = executor.map(call, list(X), progress=progress)
    else:
        Y = list((map if executor is None else executor.map)(call, list(X)))
    Y = np.array(Y, float)
    if not np.all(np.isfinite(Y)):
        bad = int(np.sum(~np.isfinite(Y)))
        raise InputError(f"{bad} of {len(Y)} model runs returned a non-finite output")
    return Y


def _nan(k: int) -> np.ndarray:
    return np.full(k, np.nan)


def feasible_rows(feasible, inputs: list[UncertainInput], X: np.ndarray, fixed: dict | None = None) -> np.ndarray:
    """Which rows of X (input values) satisfy the joint constraint ``feasible`` (all, if None)."""
    if feasible is None:
        return np.ones(len(X), bool)
    names = [i.name for i in inputs]
    return np.array([bool(feasible({**(fixed or {}), **dict(zip(names, (float(v) for v in row)))}))
                     for row in X], bool)


def first_feasible(feasible, inputs: list[UncertainInput], groups: np.ndarray, wanted: int,
                   what: str, fixed: dict | None = None) -> tuple[np.ndarray, int]:
    """The indices of the first ``wanted`` groups (axis 0 of ``groups``: (g, rows, k) input
    values) whose rows all satisfy ``feasible``, and how many groups were rejected before the
    last one kept. Checks lazily, in order, each group up to its first infeasible row: a check
    may cost a section build, so no more are made than the answer needs."""
    if feasible is None:
        return np.arange(min(wanted, len(groups))), 0
    kept, rejected = [], 0
    for g, rows in enumerate(groups):
        if all(feasible_rows(feasible, inputs, row[None, :], fixed)[0] for row in rows):
            kept.append(g)
            if len(kept) == wanted:
                break
        else:
            rejected += 1
    _enough(len(kept), wanted, len(groups), what)
    return np.asarray(kept, int), rejected


def _enough(kept: int, wanted: int, drawn: int, what: str) -> None:
    if kept < wanted:
        raise InputError(f"only {kept} of {drawn} {what} lie inside the inputs' joint constraint, "
                         f"{wanted} needed: narrow the ranges or raise the oversampling")


def morris(fn, inputs: list[UncertainInput], trajectories: int = 10, levels: int = 4,
           seed: int = 0, executor=None, output: str = "f", unit: str = "1",
           fixed: dict | None = None, feasible=None, oversample: int = 4) -> Sensitivity:
    """Morris screening (module docstring): r (k + 1) runs; ``feasible`` a joint constraint."""
    from SALib.analyze import morris as analyze  # heavy (about 1-2 s): only when a design is sampled
    from SALib.sample import morris as sample

    t0 = time.perf_counter()
    prob = problem(inputs)
    k = len(inputs)
    drawn = trajectories if feasible is None else oversample * trajectories
    U = sample.sample(prob, drawn, num_levels=levels, seed=seed)
    keep, rejected = first_feasible(feasible, inputs, physical(inputs, U).reshape(drawn, k + 1, k),
                                    trajectories, "Morris trajectories", fixed)
    U = U.reshape(drawn, k + 1, k)[keep].reshape(-1, k)
    Y = evaluate(fn, inputs, physical(inputs, U), executor, fixed, progress=f"Morris {output}")
    res = analyze.analyze(prob, U, Y, num_levels=levels, seed=seed)
    return Sensitivity(output, unit, tuple(prob["names"]), np.asarray(res["mu_star"], float),
                       np.asarray(res["mu_star_conf"], float), np.asarray(res["sigma"], float),
                       _nan(k), _nan(k), _nan(k), _nan(k), runs=len(Y),
                       wall_s=time.perf_counter() - t0, rejected=rejected)


def sobol(fn, inputs: list[UncertainInput], base_samples: int = 64, seed: int = 0,
          executor=None, output: str = "f", unit: str = "1",
          fixed: dict | None = None, feasible=None) -> Sensitivity:
    """First-order and total Sobol indices with 95 % confidence (module docstring):
    ``base_samples`` (a power of two) x (k + 2) runs; every one must satisfy ``feasible``."""
    from SALib.analyze import sobol as analyze  # heavy (about 1-2 s): only when a design is sampled
    from SALib.sample import sobol as sample

    t0 = time.perf_counter()
    prob = problem(inputs)
    U = sample.sample(prob, base_samples, calc_second_order=False, seed=seed)
    ok = feasible_rows(feasible, inputs, physical(inputs, U), fixed)
    if not ok.all():
        raise InputError(f"{int(np.sum(~ok))} of {len(ok)} points of the Sobol design lie outside the "
                         "inputs' joint constraint (its design cannot drop them): narrow the ranges")
    Y = evaluate(fn, inputs, physical(inputs, U), executor, fixed, progress=f"Sobol {output}")
    res = analyze.analyze(prob, Y, calc_second_order=False, seed=seed)
    k = len(inputs)
    return Sensitivity(output, unit, tuple(prob["names"]), _nan(k), _nan(k), _nan(k),
                       np.asarray(res["S1"], float), np.asarray(res["S1_conf"], float),
                       np.asarray(res["ST"], float), np.asarray(res["ST_conf"], float),
                       runs=len(Y), wall_s=time.perf_counter() - t0)


def lhs_band(fn, inputs: list[UncertainInput], n: int = 32, seed: int = 0, executor=None,
             output: str = "f", unit: str = "1", fixed: dict | None = None,
             feasible=None, oversample: int = 4) -> Band:
    """The 5 / 50 / 95 % band of the output over an n-run Latin hypercube (its first n
    feasible points of an ``oversample`` x n one under a joint constraint ``feasible``)."""
    from SALib.sample import latin  # heavy (about 1-2 s): only when a design is sampled

    t0 = time.perf_counter()
    drawn = n if feasible is None else oversample * n
    X = physical(inputs, latin.sample(problem(inputs), drawn, seed=seed))
    keep, rejected = first_feasible(feasible, inputs, X[:, None, :], n, "hypercube points", fixed)
    X = X[keep]
    Y = evaluate(fn, inputs, X, executor, fixed, progress=f"band {output}")
    p05, p50, p95 = np.percentile(Y, [5, 50, 95])
    return Band(output, unit, float(p05), float(p50), float(p95), X, Y, runs=len(Y),
                wall_s=time.perf_counter() - t0, rejected=rejected)


def screen_with_sobol(screen: Sensitivity, indices: Sensitivity | None) -> Sensitivity:
    """Morris' columns of ``screen`` with the Sobol columns of ``indices`` (a subset of its
    inputs, or None) filled in where computed."""
    if indices is None:
        return screen
    at = {n: i for i, n in enumerate(indices.names)}
    cols = {}
    for name in ("S1", "S1_conf", "ST", "ST_conf"):
        src = getattr(indices, name)
        cols[name] = np.array([src[at[n]] if n in at else np.nan for n in screen.names])
    return dataclasses.replace(screen, **cols, runs=screen.runs + indices.runs,
                               wall_s=screen.wall_s + indices.wall_s)


def ranked_names(result: Sensitivity, top: int) -> list[str]:
    """The ``top`` inputs by mu* (the few that matter, for a Sobol or band stage)."""
    return [r["input"] for r in result.ranking()[:top]]

