"""Cyclic tensile data (study section 4.4.1, figs 4.8-4.9): from a quasi-static cyclic run to
the single stable loading curve a hyperelastic fit takes.

Steps, each a small function:

1. Turning points of the extension (or strain) signal with a hysteresis band: a reversal counts
   only once the signal has moved back by more than ``band`` from its running extreme, so load
   cell and encoder noise never split a branch (:func:`turning_points`). Rising branches are
   loading, falling ones unloading; a cycle is a loading branch and the unloading that follows.
2. Permanent set of a branch: the nominal strain at which the stress leaves (loading) or
   returns to (unloading) zero. Found by a quadratic through the branch's points with
   ``z < T < 0.3 T_peak`` (``z`` the zero-stress threshold, above the noise), solved for
   T = 0 (:func:`zero_stress_strain`).
3. Stabilised cycle: successive loading branches at the file's largest strain level are compared
   at common strains (bin means on 10 bins between their set and their common peak); the first
   cycle whose loading differs from the previous one by less than ``tolerance`` (fraction of the
   peak stress) is the stable one (:func:`loading_difference`). The curve used is the loading
   branch of the last complete cycle at that level (the most stabilised one).
4. Removing the set (choice of this workbench; the study does not state one). With set
   ``e_s`` the unloaded specimen is L0 (1 + e_s) long; its set-free stretch and, with its volume
   kept, its set-free cross-section A0 / (1 + e_s) give

       lambda' = (1 + e) / (1 + e_s)                                              (C.1)
       T'      = F / (A0 / (1 + e_s)) = T (1 + e_s)                               (C.2)

   where e = Delta L / L0 and T = F / A0 are the recorded nominal strain and stress. (C.2)
   holds in all three modes: the loaded cross-section is (in-plane edge x thickness) and
   the set stretches it by (1 + e_s) while thinning it by 1 / (1 + e_s) (planar) or
   1 / (1 + e_s)^2 with the other edge also set (equibiaxial). Points with lambda' <= 1 or
   T <= z (slack specimen, noise) are dropped.

Monotonic files (a single loading branch, e.g. Treloar's tables) are their own curve. The
functions take :class:`~workbench.io.tensile.TensileTest` records; reading them is the
caller's (:func:`workbench.catalogue.datasets.tensile_sessions`).
"""

from __future__ import annotations

import dataclasses
from typing import Sequence

import numpy as np

from ..errors import InputError
from ..io.tensile import StressStretch, TensileTest
from ..records import Provenance, Record

N_BINS = 10


@dataclasses.dataclass(frozen=True)
class Cycle(Record):
    """One load-unload cycle; sample ranges are [start, stop] indices into the test's arrays."""

    index: int                                  # 1-based
    loading: tuple[int, int]
    unloading: tuple[int, int] | None
    peak_strain: float                          # nominal strain e = Delta L / L0
    peak_stress_Pa: float
    set_at_load_start: float                    # strain where the loading leaves zero stress
    set_at_unload_end: float                    # strain where the unloading returns to it (NaN)
    hysteresis_J_per_m3: float                  # loop area, integral of T de (NaN if no unloading)


@dataclasses.dataclass(frozen=True)
class CyclicAnalysis(Record):
    """Cycles of one run, its stabilised cycle, its permanent set and the chosen curve."""

    specimen: str
    session: str
    mode: str
    cycles: tuple[Cycle, ...]
    loading_differences: tuple[float, ...]      # d(k, k+1) over candidate cycles, / peak stress
    stable_cycle: int                           # first cycle within tolerance of its predecessor
    chosen_cycle: int                           # cycle whose loading branch is the curve
    permanent_set: float                        # strain at the start of the chosen loading
    tolerance: float
    band_strain: float
    zero_stress_Pa: float
    curve: StressStretch                        # set-free stable loading curve, eqs. C.1-C.2
    provenance: Provenance = dataclasses.field(default_factory=Provenance)


def turning_points(signal, band: float) -> np.ndarray:
    """Indices of the alternating extremes of ``signal`` whose swings exceed ``band``.

    The first entry is the start of the first swing, the last the final extreme; a tail that
    moves less than ``band`` after it is not a branch.
    """
    x = np.asarray(signal, dtype=float)
    hi = lo = 0
    trend = 0
    points: list[int] = []
    ext = 0
    for i in range(1, len(x)):
        if trend == 0:
            hi = i if x[i] > x[hi] else hi
            lo = i if x[i] < x[lo] else lo
            if x[hi] - x[lo] >= band:
                trend = 1 if hi > lo else -1
                points.append(lo if trend == 1 else hi)
                ext = hi if trend == 1 else lo
        elif trend * (x[i] - x[ext]) > 0:
            ext = i
        elif trend * (x[ext] - x[i]) >= band:
            points.append(ext)
            trend, ext = -trend, i
    if trend != 0:
        points.append(ext)
    return np.asarray(points, dtype=int)


def noise_sd(values) -> float:
    """Robust noise SD of a smooth signal: MAD of second differences / (0.6745 sqrt 6)."""
    d2 = np.diff(np.asarray(values, dtype=float), 2)
    if d2.size == 0:
        return 0.0
    return float(np.median(np.abs(d2 - np.median(d2))) / 0.6745 / np.sqrt(6.0))


def zero_stress_strain(strain, stress, zero: float, window: float = 0.3) -> float:
    """Strain at which a branch (ordered by rising strain) leaves zero stress.

    The first point above ``zero`` that stays above it for 3 more samples starts the rise; a
    quadratic T(e) through the points from there up to ``window`` x the branch's peak stress
    is solved for T = 0 (the root next to the first point). The quadratic takes the curvature
    of the rubber's small-strain response, so the many points of the window average the noise
    without biasing the extrapolation. With fewer than 6 points, the crossing of ``zero`` is
    interpolated instead. NaN if the branch never rises above ``zero``.
    """
    e, T = np.asarray(strain, dtype=float), np.asarray(stress, dtype=float)
    above = T > zero
    run = above[:-3] & above[1:-2] & above[2:-1] & above[3:] if above.size > 3 else above
    starts = np.flatnonzero(run)
    if starts.size == 0:
        return float("nan")
    i0 = int(starts[0])
    stop = i0 + int(np.argmax(T[i0:] >= window * T.max())) if T[i0:].max() >= window * T.max() else len(T)
    if stop - i0 >= 6:
        roots = np.roots(np.polyfit(e[i0:stop], T[i0:stop], 2))
        roots = roots[np.isreal(roots)].real
        if roots.size:
            return float(roots[np.argmin(np.abs(roots - e[i0]))])
    if i0 == 0:
        return float(e[0])
    return float(np.interp(zero, [T[i0 - 1], T[i0]], [e[i0 - 1], e[i0]]))


def loading_difference(a: tuple[np.ndarray, np.ndarray], b: tuple[np.ndarray, np.ndarray],
                       lo: float, hi: float, peak_stress: float) -> float:
    """max over bins of |mean T_a - mean T_b| / peak_stress, N_BINS equal strain bins on [lo, hi]."""
    edges = np.linspace(lo, hi, N_BINS + 1)
    means = []
    for e, T in (a, b):
        k = np.digitize(e, edges) - 1
        ok = (k >= 0) & (k < N_BINS)
        sums = np.bincount(k[ok], weights=T[ok], minlength=N_BINS)
        counts = np.bincount(k[ok], minlength=N_BINS)
        with np.errstate(invalid="ignore", divide="ignore"):
            means.append(sums / counts)
    diff = np.abs(means[0] - means[1])
    diff = diff[np.isfinite(diff)]
    if diff.size == 0:
        return float("inf")
    return float(diff.max() / peak_stress)


def remove_set(strain, stress, permanent_set: float) -> tuple[np.ndarray, np.ndarray]:
    """Set-free stretch and nominal stress, eqs. C.1-C.2: lambda' = (1+e)/(1+e_s), T' = T (1+e_s)."""
    f = 1.0 + permanent_set
    return (1.0 + np.asarray(strain)) / f, np.asarray(stress) * f


def _loop_area(e_load, T_load, e_unload, T_unload) -> float:
    """Integral of T de around the loop: loading minus unloading work per unit volume."""
    def work(e, T):
        return float(np.sum(0.5 * (T[1:] + T[:-1]) * np.diff(e)))
    return work(e_load, T_load) + work(e_unload, T_unload)


def _branches(points: np.ndarray, x: np.ndarray) -> list[tuple[int, int, int]]:
    return [(int(a), int(b), 1 if x[b] > x[a] else -1) for a, b in zip(points[:-1], points[1:])]


def analyse_cycles(test: TensileTest, tolerance: float = 0.01, band_fraction: float = 0.05,
                   zero_fraction: float = 0.02) -> CyclicAnalysis:
    """Split a cyclic run into cycles, find the stabilised one, measure and remove the set.

    ``tolerance``: largest difference between successive loading branches, as a fraction of
    the peak stress, for the later one to count as stabilised. ``band_fraction``: hysteresis
    band of the turning-point search, as a fraction of the strain range. ``zero_fraction``: the
    zero-stress threshold as a fraction of the peak stress (raised to 5 noise SDs if needed).
    Raises InputError when the run has no complete cycle or never stabilises.
    """
    where = next(iter(test.provenance.inputs), test.label)
    e = test.stretch - 1.0
    T = test.nominal_stress_Pa
    band = band_fraction * float(np.ptp(e))
    zero = max(zero_fraction * float(T.max()), 5.0 * noise_sd(T))
    branches = _branches(turning_points(e, band), e)
    cycles: list[Cycle] = []
    for k, (a, b, sign) in enumerate(branches):
        if sign < 0:
            continue
        nxt = branches[k + 1] if k + 1 < len(branches) else None
        unl = (nxt[0], nxt[1]) if nxt is not None else None
        set_end, loop = float("nan"), float("nan")
        if unl is not None:
            eu, Tu = e[unl[0]:unl[1] + 1], T[unl[0]:unl[1] + 1]
            set_end = zero_stress_strain(eu[::-1], Tu[::-1], zero)
            loop = _loop_area(e[a:b + 1], T[a:b + 1], eu, Tu)
        cycles.append(Cycle(len(cycles) + 1, (a, b), unl, float(e[b]), float(T[a:b + 1].max()),
                            zero_stress_strain(e[a:b + 1], T[a:b + 1], zero), set_end, loop))
    if not cycles:
        raise InputError("no loading branch found in the extension signal", path=where)
    if len(cycles) == 1 and cycles[0].unloading is None:
        raise InputError("monotonic data has no cycles (use stable_curve, which takes it as is)",
                         path=where)
    top = max(c.peak_strain for c in cycles)
    candidates = [c for c in cycles if c.peak_strain >= top - band]
    diffs = []
    for c0, c1 in zip(candidates[:-1], candidates[1:]):
        s0 = max(c0.set_at_load_start, c1.set_at_load_start)
        hi = min(c0.peak_strain, c1.peak_strain)
        lo = s0 + 0.1 * (hi - s0)
        diffs.append(loading_difference(
            (e[c0.loading[0]:c0.loading[1] + 1], T[c0.loading[0]:c0.loading[1] + 1]),
            (e[c1.loading[0]:c1.loading[1] + 1], T[c1.loading[0]:c1.loading[1] + 1]),
            lo, hi, max(c0.peak_stress_Pa, c1.peak_stress_Pa)))
    stable = next((candidates[k + 1] for k, d in enumerate(diffs) if d < tolerance), None)
    if stable is None:
        shown = ", ".join(f"{100 * d:.2g} %" for d in diffs) or "none (one cycle)"
        raise InputError(f"loading branches do not stabilise: successive differences {shown} of "
                         f"the peak stress, tolerance {100 * tolerance:.2g} %", path=where)
    chosen = candidates[-1]
    a, b = chosen.loading
    lam, Tf = remove_set(e[a:b + 1], T[a:b + 1], chosen.set_at_load_start)
    keep = (lam > 1.0) & (T[a:b + 1] > zero)
    prov = test.provenance.merged(tolerance=tolerance, band_fraction=band_fraction,
                                  zero_fraction=zero_fraction, stable_cycle=stable.index,
                                  chosen_cycle=chosen.index, permanent_set=chosen.set_at_load_start)
    curve = StressStretch(test.mode, lam[keep], Tf[keep], label=f"{test.label} cycle {chosen.index}",
                          provenance=prov, specimen=test.specimen, session=test.session)
    return CyclicAnalysis(test.specimen, test.session, test.mode, tuple(cycles), tuple(diffs),
                          stable.index, chosen.index, chosen.set_at_load_start, tolerance, band,
                          zero, curve, prov)


def is_monotonic(test: TensileTest, band_fraction: float = 0.05) -> bool:
    """True when the strain signal has a single loading branch and no unloading beyond the band."""
    e = test.stretch - 1.0
    return len(turning_points(e, band_fraction * float(np.ptp(e)))) <= 2


def stable_curve(test: TensileTest, **options) -> StressStretch:
    """The curve a fit takes: a monotonic run as recorded (up to its largest strain), else the
    set-free stable loading branch of :func:`analyse_cycles`."""
    if is_monotonic(test, options.get("band_fraction", 0.05)):
        end = int(np.argmax(test.stretch)) + 1
        c = test.curve()
        return dataclasses.replace(c, stretch=c.stretch[:end], nominal_stress_Pa=c.nominal_stress_Pa[:end])
    return analyse_cycles(test, **options).curve


def stable_curves(tests: Sequence[TensileTest], **options) -> list[StressStretch]:
    """:func:`stable_curve` of each test (the sessions of a dataset, read by the caller:
    :func:`workbench.catalogue.datasets.tensile_sessions`)."""
    return [stable_curve(t, **options) for t in tests]


@dataclasses.dataclass(frozen=True)
class SessionScatter(Record):
    """Scatter of curves of one material (sessions, specimens) at common stretches.

    ``relative_sd`` = SD / mean of the stress over curves at each stretch (ddof = 1);
    ``within_specimen_relative_sd``: pooled SD of sessions about their specimen's mean, over
    specimens with two or more sessions; ``between_specimen_relative_sd``: SD of the specimen
    means. Both are means over the grid, relative to the grand mean (NaN when not defined).
    """

    labels: tuple[str, ...]
    specimens: tuple[str, ...]
    sessions: tuple[str, ...]
    stretch: np.ndarray
    mean_stress_Pa: np.ndarray
    sd_stress_Pa: np.ndarray
    relative_sd: np.ndarray
    curve_deviation: tuple[float, ...]          # mean of T_curve / T_mean - 1 over the grid
    mean_relative_sd: float
    max_relative_sd: float
    within_specimen_relative_sd: float
    between_specimen_relative_sd: float
    provenance: Provenance = dataclasses.field(default_factory=Provenance)


def session_scatter(curves: Sequence[StressStretch], stretch=None, n_points: int = 20) -> SessionScatter:
    """Mean and SD of the nominal stress of ``curves`` at common stretches.

    The default grid is ``n_points`` stretches over the upper three quarters of the range all
    curves share (below it the stresses are near zero and a relative SD says nothing).
    """
    if len(curves) < 2:
        raise InputError(f"scatter needs at least 2 curves, got {len(curves)}")
    modes = {c.mode for c in curves}
    if len(modes) > 1:
        raise InputError(f"scatter of curves in different modes ({', '.join(sorted(modes))})")
    lo = max(float(np.min(c.stretch)) for c in curves)
    hi = min(float(np.max(c.stretch)) for c in curves)
    if stretch is None:
        if not hi > lo:
            raise InputError(f"the curves share no stretch range (largest start {lo:.4g}, "
                             f"smallest end {hi:.4g})")
        grid = np.linspace(lo + 0.25 * (hi - lo), hi, n_points)
    else:
        grid = np.asarray(stretch, dtype=float)
        if grid.min() < lo or grid.max() > hi:
            raise InputError(f"stretch grid {grid.min():.4g}..{grid.max():.4g} leaves the range "
                             f"all curves share, {lo:.4g}..{hi:.4g}")
    table = np.array([np.interp(grid, *_sorted(c)) for c in curves])
    mean = table.mean(axis=0)
    sd = table.std(axis=0, ddof=1)
    specimens = [c.specimen or c.label for c in curves]
    groups = {s: table[[i for i, x in enumerate(specimens) if x == s]] for s in dict.fromkeys(specimens)}
    within = [g - g.mean(axis=0) for g in groups.values() if len(g) > 1]
    dof = sum(len(g) - 1 for g in groups.values() if len(g) > 1)
    within_sd = (np.sqrt(sum((w**2).sum(axis=0) for w in within) / dof) / mean).mean() if dof else np.nan
    means = np.array([g.mean(axis=0) for g in groups.values()])
    between_sd = (means.std(axis=0, ddof=1) / mean).mean() if len(means) > 1 else np.nan
    prov = curves[0].provenance.merged(*[c.provenance for c in curves[1:]])
    return SessionScatter(
        tuple(c.label for c in curves), tuple(specimens), tuple(c.session for c in curves), grid,
        mean, sd, sd / mean, tuple(float(x) for x in (table / mean - 1.0).mean(axis=1)),
        float((sd / mean).mean()), float((sd / mean).max()), float(within_sd), float(between_sd),
        prov)


def _sorted(c: StressStretch) -> tuple[np.ndarray, np.ndarray]:
    order = np.argsort(c.stretch, kind="stable")
    return np.asarray(c.stretch)[order], np.asarray(c.nominal_stress_Pa)[order]
