"""Segmenting a flat-track run: warm-up, steady conditions, sweeps, and the curves per condition.

1. Kind: a drive/brake run sweeps the slip ratio SR (2-98 % range above ``sr_sweep_min``), a
   cornering run the slip angle SA (range above ``sa_sweep_min_deg``); neither is an error.
2. Steady conditions: each condition variable (pressure, load, inclination, road speed, and for
   drive/brake runs the slip angle) is clustered into nominal levels: among the samples whose
   moving range over ``min_dwell_s`` is within 2 tolerances, the modes of a histogram of bin
   width ``tolerance/2`` holding at least ``min_dwell_s`` of samples, merged when adjacent (or
   the nominal levels given). A sample is steady when every variable is within its tolerance
   of a level; a block is a contiguous stretch of one combination lasting ``min_dwell_s``.
3. Warm-up: everything before the first steady block (or before ``warmup_s`` when given).
4. Sweeps: in each block the slip signal is split at its turning points (a reversal counts once
   the signal has come back by ``reversal_fraction`` of the block's slip range); each piece,
   without the samples held at its end values (dwells, within 2 % of the range), is a sweep
   labelled "up" (slip increasing) or "down".
5. Curves: per condition and direction all sweep samples are averaged in bins of the slip axis
   (``bin_width``, bins centred on multiples of it, at least ``min_bin_count`` samples, abscissa
   the bin's mean slip); the direction-averaged curve is the mean of up and down (slip and
   force) in the bins both have; the study's single curve
   (section 6.4: negative to positive sweep; section 6.5: up for SR < 0, down for SR > 0).
"""

from __future__ import annotations

import dataclasses

import numpy as np
from scipy.ndimage import maximum_filter1d, minimum_filter1d

from ..errors import InputError
from ..io.ttc import TTCRun
from ..metrics.curves import SlipSweep
from ..records import Provenance, Record


@dataclasses.dataclass(frozen=True)
class Tolerances(Record):
    """Half-widths within which a sample belongs to a nominal level."""

    pressure_Pa: float = 5.0e3
    load_N: float = 100.0
    ia_deg: float = 0.5
    speed_m_per_s: float = 1.5
    slip_angle_deg: float = 0.5


@dataclasses.dataclass(frozen=True)
class Condition(Record):
    """A steady condition: median values over its blocks, and where it was held."""

    index: int
    test: str
    pressure_Pa: float
    load_N: float
    ia_deg: float
    speed_m_per_s: float
    slip_angle_deg: float           # fixed SA of a drive/brake condition (0 for cornering)
    duration_s: float
    blocks_s: tuple[tuple[float, float], ...]
    n_up: int
    n_down: int
    #: median of (1 + SL) / (1 + SR) over the condition: kappa_sae = (1 + SR) * this - 1
    #: (= R_e / R_L; NaN without an SL channel)
    sx_per_sr: float = float("nan")


@dataclasses.dataclass(frozen=True)
class Sweep(Record):
    condition: int
    direction: str                  # "up" | "down"
    start_s: float
    end_s: float
    slip_start: float
    slip_end: float


@dataclasses.dataclass(frozen=True)
class Segmentation(Record):
    test: str
    slip_quantity: str
    warmup_end_s: float
    conditions: tuple[Condition, ...]
    sweeps: tuple[Sweep, ...]
    # per sample: condition and sweep index, -1 for none (not in JSON: as long as the run)
    sample_condition: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(0, int),
                                                     metadata={"json": False})
    sample_sweep: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(0, int),
                                                 metadata={"json": False})
    provenance: Provenance = dataclasses.field(default_factory=Provenance)


_VARIABLES = ("pressure_Pa", "load_N", "ia_deg", "speed_m_per_s", "slip_angle_deg")


SWEEP_MIN = {"sr_loaded": 0.06, "slip_angle_deg": 3.0}   # 2-98 % range that counts as a sweep


def _span(run: TTCRun, quantity: str) -> float:
    lo, hi = np.percentile(run[quantity], [2, 98])
    return float(hi - lo)


def run_kind(run: TTCRun, test: str | None = None) -> str:
    """"drive-brake" if SR is swept, "cornering" if SA is, else an InputError (no sweep);
    ``test`` given: checks that its slip is swept."""
    if test is not None:
        if test not in ("cornering", "drive-brake"):
            raise InputError(f"test must be cornering or drive-brake, got '{test}'", path=run.path)
        q = "slip_angle_deg" if test == "cornering" else "sr_loaded"
        if _span(run, q) <= SWEEP_MIN[q]:
            raise InputError(f"no sweep for a {test} run: {q} spans {_span(run, q):.2g}",
                             path=run.path, channel="SA" if test == "cornering" else "SR")
        return test
    if _span(run, "sr_loaded") > SWEEP_MIN["sr_loaded"]:
        return "drive-brake"
    if _span(run, "slip_angle_deg") > SWEEP_MIN["slip_angle_deg"]:
        return "cornering"
    raise InputError(f"no sweep: SA spans {_span(run, 'slip_angle_deg'):.2g} deg and SR "
                     f"{_span(run, 'sr_loaded'):.2g}; expected a slip-angle or slip-ratio sweep",
                     path=run.path, channel="SA")


def _variables(run: TTCRun) -> dict[str, np.ndarray]:
    return {"pressure_Pa": run["pressure_Pa"], "load_N": run.load_N,
            "ia_deg": run["inclination_angle_deg"], "speed_m_per_s": run["road_speed_m_per_s"],
            "slip_angle_deg": run["slip_angle_deg"]}


def nominal_levels(values: np.ndarray, tolerance: float, min_count: int) -> np.ndarray:
    """Levels a signal dwells at: histogram modes (bin ``tolerance/2``) with >= ``min_count``
    samples, adjacent bins merged, each level the median of its samples."""
    width = tolerance / 2
    idx = np.floor(values / width).astype(np.int64)
    bins, counts = np.unique(idx, return_counts=True)
    dense = bins[counts >= max(min_count // 2, 1)]
    levels, group = [], []
    for b in dense:
        if group and b != group[-1] + 1:
            levels.append(group)
            group = []
        group.append(b)
    if group:
        levels.append(group)
    out = []
    for g in levels:
        sel = (idx >= g[0]) & (idx <= g[-1])
        if sel.sum() >= min_count:
            out.append(float(np.median(values[sel])))
    return np.asarray(out)


def segment_run(run: TTCRun, tolerances: Tolerances = Tolerances(), min_dwell_s: float = 5.0,
                warmup_s: float | None = None, nominal: dict[str, list[float]] | None = None,
                reversal_fraction: float = 0.2, min_sweep_fraction: float = 0.3,
                test: str | None = None) -> Segmentation:
    """Conditions and sweeps of ``run`` (see the module docstring); ``test`` ("cornering" or
    "drive-brake") overrides the detected kind of run."""
    kind = run_kind(run, test)
    slip_q = "slip_angle_deg" if kind == "cornering" else "sr_loaded"
    t = run["elapsed_time_s"]
    dt = float(np.median(np.diff(t))) if len(t) > 1 else 1.0
    min_count = max(int(round(min_dwell_s / dt)), 3)
    variables = _variables(run)
    names = [v for v in _VARIABLES if kind == "drive-brake" or v != "slip_angle_deg"]
    after = t >= (warmup_s if warmup_s is not None else -np.inf)
    labels = np.zeros((len(t), len(names)), dtype=np.int64)
    steady = after.copy()
    for k, name in enumerate(names):
        tol = getattr(tolerances, name)
        x = variables[name]
        held = after & _locally_steady(x, tol, min_count)
        if nominal and name in nominal:
            levels = np.asarray(nominal[name], float)
        else:
            levels = nominal_levels(x[held], tol, min_count)
        if levels.size == 0:
            raise InputError(f"no steady level of {name} lasting {min_dwell_s} s", path=run.path)
        nearest = np.argmin(np.abs(x[:, None] - levels[None, :]), axis=1)
        steady &= np.abs(x - levels[nearest]) <= tol
        labels[:, k] = nearest
    blocks = _blocks(steady, labels, min_count)
    if not blocks:
        raise InputError(f"no steady condition lasting {min_dwell_s} s", path=run.path)
    warmup_end = t[blocks[0][0]] if warmup_s is None else max(warmup_s, float(t[0]))
    slip = run[slip_q]
    combos: dict[tuple, list[tuple[int, int]]] = {}
    for i0, i1 in blocks:
        combos.setdefault(tuple(labels[i0]), []).append((i0, i1))
    sample_condition = np.full(len(t), -1)
    sample_sweep = np.full(len(t), -1)
    conditions, sweeps = [], []
    for key, spans in sorted(combos.items(), key=lambda kv: kv[1][0][0]):
        sw = []
        for i0, i1 in spans:
            for a, b in _split_sweeps(slip[i0:i1], reversal_fraction):
                s0, s1 = slip[i0 + a], slip[i0 + b - 1]
                if np.ptp(slip[i0:i1]) == 0 or abs(s1 - s0) < min_sweep_fraction * np.ptp(slip[i0:i1]):
                    continue
                sw.append((i0 + a, i0 + b, "up" if s1 > s0 else "down"))
        if not sw:
            continue
        cidx = len(conditions)
        sel = np.concatenate([np.arange(a, b) for a, b in spans])
        med = {n: float(np.median(variables[n][sel])) for n in _VARIABLES}
        for a, b, d in sw:
            sample_sweep[a:b] = len(sweeps)
            sweeps.append(Sweep(cidx, d, float(t[a]), float(t[b - 1]), float(slip[a]), float(slip[b - 1])))
        sample_condition[sel] = cidx
        conditions.append(Condition(
            index=cidx, test=kind, pressure_Pa=med["pressure_Pa"], load_N=med["load_N"],
            ia_deg=med["ia_deg"], speed_m_per_s=med["speed_m_per_s"],
            slip_angle_deg=med["slip_angle_deg"] if kind == "drive-brake" else 0.0,
            duration_s=float(sum(t[b - 1] - t[a] for a, b in spans)),
            blocks_s=tuple((float(t[a]), float(t[b - 1])) for a, b in spans),
            n_up=sum(d == "up" for *_, d in sw), n_down=sum(d == "down" for *_, d in sw),
            sx_per_sr=float(np.median((1 + run["sx_sae"][sel]) / (1 + run["sr_loaded"][sel])))
            if "sx_sae" in run.channels else float("nan")))
    if not conditions:
        raise InputError(f"no sweep of {slip_q} in any steady condition", path=run.path)
    prov = run.provenance.merged(segmentation={
        "tolerances": tolerances.to_dict(), "min_dwell_s": min_dwell_s, "warmup_s": warmup_s,
        "nominal": nominal, "reversal_fraction": reversal_fraction,
        "min_sweep_fraction": min_sweep_fraction, "test": test})
    return Segmentation(test=kind, slip_quantity=slip_q, warmup_end_s=float(warmup_end),
                        conditions=tuple(conditions), sweeps=tuple(sweeps),
                        sample_condition=sample_condition, sample_sweep=sample_sweep, provenance=prov)


def _locally_steady(x: np.ndarray, tol: float, window: int) -> np.ndarray:
    """Samples whose centred moving range over ``window`` samples is within 2 ``tol``."""
    return maximum_filter1d(x, window) - minimum_filter1d(x, window) <= 2 * tol


def _blocks(steady: np.ndarray, labels: np.ndarray, min_count: int) -> list[tuple[int, int]]:
    """Contiguous [start, end) stretches of steady samples with one label, >= min_count long."""
    change = np.ones(len(steady), bool)
    change[1:] = (steady[1:] != steady[:-1]) | np.any(labels[1:] != labels[:-1], axis=1)
    starts = np.flatnonzero(change)
    ends = np.append(starts[1:], len(steady))
    return [(int(a), int(b)) for a, b in zip(starts, ends) if steady[a] and b - a >= min_count]


def _split_sweeps(x: np.ndarray, reversal_fraction: float) -> list[tuple[int, int]]:
    """[start, end) pieces of ``x`` between turning points (zig-zag with a reversal threshold)."""
    if len(x) < 3 or np.ptp(x) == 0:
        return []
    threshold = reversal_fraction * np.ptp(x)
    turns, trend, ext, hi, lo = [0], 0, 0, 0, 0
    for i in range(1, len(x)):
        if trend == 0:                      # direction not known yet: watch both extremes
            hi = i if x[i] > x[hi] else hi
            lo = i if x[i] < x[lo] else lo
            if x[i] - x[lo] >= threshold or x[hi] - x[i] >= threshold:
                trend = 1 if x[i] - x[lo] >= threshold else -1
                turns.append(lo if trend == 1 else hi)
                ext = i
        elif trend * (x[i] - x[ext]) >= 0:  # still going the same way
            ext = i
        elif abs(x[i] - x[ext]) >= threshold:
            turns.append(ext)
            trend, ext = -trend, i
    turns.append(len(x) - 1)
    turns = sorted(set(turns))
    return [_trim_dwell(x, a, b + 1, 0.02 * np.ptp(x)) for a, b in zip(turns[:-1], turns[1:]) if b > a]


def _trim_dwell(x: np.ndarray, a: int, b: int, tau: float) -> tuple[int, int]:
    """Drop the samples held at a piece's end values (within ``tau``): dwells are not sweep."""
    piece = x[a:b]
    start = a + int(np.flatnonzero(np.abs(piece - piece[0]) <= tau)[-1]) if len(piece) > 1 else a
    end = a + int(np.flatnonzero(np.abs(piece - piece[-1]) <= tau)[0]) + 1
    return (start, end) if end - start >= 2 else (a, b)


def default_bin_width(slip_quantity: str) -> float:
    return 0.25 if slip_quantity == "slip_angle_deg" else 0.005


def bin_curve(slip: np.ndarray, force: np.ndarray, width: float, min_count: int = 3,
              extra: np.ndarray | None = None):
    """Bin means on the slip axis, bins centred on k * width with >= ``min_count`` samples:
    (mean slip, mean force, mean extra, bin index k). The mean slip, not the bin centre, is the
    abscissa, so a bin the sweep fills only partly is not biased by the slope."""
    k = np.round(slip / width).astype(np.int64)
    keys, inverse, counts = np.unique(k, return_inverse=True, return_counts=True)
    keep = counts >= min_count
    mean = lambda v: (np.bincount(inverse, weights=v) / counts)[keep]  # noqa: E731
    return mean(slip), mean(force), None if extra is None else mean(extra), keys[keep]


def condition_curves(run: TTCRun, seg: Segmentation, condition: Condition,
                     bin_width: float | None = None, min_bin_count: int = 3,
                     slip: str | None = None) -> dict[str, SlipSweep]:
    """The up, down, mean and study curves of one condition (binned on the slip axis).

    ``slip`` picks the slip axis of a drive/brake curve: ``sr_loaded`` (default, the machine's
    SR) or ``sx_sae`` (SL, based on R_e: what the Magic Formula takes); sweep directions are
    those of SR either way.
    """
    slip_q = slip or seg.slip_quantity
    if slip_q != seg.slip_quantity and not (seg.test == "drive-brake" and slip_q == "sx_sae"):
        raise InputError(f"a {seg.test} curve cannot use slip '{slip_q}'", path=run.path)
    if slip_q not in run.channels:
        raise InputError("channel needed for sx_sae curves is missing", path=run.path, channel="SL")
    width = bin_width or default_bin_width(slip_q)
    force_ch = "fy_N" if seg.test == "cornering" else "fx_N"
    # records are SAE J670: an ISO-W cornering run has SA, FY and MZ reversed (so up <-> down)
    flip = run.axes == "iso-w"
    sign = -1.0 if flip else 1.0
    out, bins = {}, {}
    for d in ("up", "down"):
        ids = [i for i, s in enumerate(seg.sweeps) if s.condition == condition.index and s.direction == d]
        sel = np.isin(seg.sample_sweep, ids)
        if not sel.any():
            continue
        slip_sign = sign if seg.test == "cornering" else 1.0
        x, f, m, k = bin_curve(run[slip_q][sel] * slip_sign, run[force_ch][sel] * slip_sign,
                               width, min_bin_count, run["mz_Nm"][sel] * sign)
        sae_d = {"up": "down", "down": "up"}[d] if slip_sign < 0 else d
        if len(x) >= 3:
            out[sae_d] = _curve(run, seg, condition, sae_d, x, f, m, width, slip_q)
            bins[sae_d] = k
    if "up" in out and "down" in out:
        up, down = out["up"], out["down"]
        _, iu, idn = np.intersect1d(bins["up"], bins["down"], return_indices=True)
        if len(iu) >= 3:
            mean = lambda a, b: (a[iu] + b[idn]) / 2  # noqa: E731
            out["mean"] = _curve(run, seg, condition, "mean", mean(up.slip, down.slip),
                                 mean(up.force_N, down.force_N), mean(up.mz_Nm, down.mz_Nm),
                                 width, slip_q)
        split = condition.sx_per_sr - 1 if slip_q == "sx_sae" else 0.0
        out["study"] = study_curve(up, down, split)
    elif "up" in out and seg.test == "cornering":
        out["study"] = dataclasses.replace(out["up"], direction="study")
    return out


def study_curve(up: SlipSweep, down: SlipSweep, split: float = 0.0) -> SlipSweep:
    """The single curve the study validates against.

    Cornering (section 6.4): the sweep from negative to positive slip angle ("up").
    Drive/brake (section 6.5): the up sweep for SR < 0 joined to the down sweep for SR >= 0;
    ``split`` is where SR = 0 lies on the curve's slip axis (0 for SR, sx_per_sr - 1 for S_X).
    """
    if up.test == "cornering":
        return dataclasses.replace(up, direction="study")
    lo, hi = up.slip < split, down.slip >= split
    return dataclasses.replace(up, direction="study", slip=np.concatenate([up.slip[lo], down.slip[hi]]),
                               force_N=np.concatenate([up.force_N[lo], down.force_N[hi]]),
                               mz_Nm=np.concatenate([up.mz_Nm[lo], down.mz_Nm[hi]]))


def _curve(run, seg, c: Condition, direction, x, f, m, width, slip_q) -> SlipSweep:
    source = "synthetic" if run.provenance.synthetic else "measured"
    return SlipSweep(test=seg.test, pressure_Pa=c.pressure_Pa, load_N=c.load_N, ia_deg=c.ia_deg,
                     direction=direction, slip_quantity=slip_q, slip=np.asarray(x),
                     force_N=np.asarray(f), mz_Nm=np.asarray(m), slip_angle_deg=c.slip_angle_deg,
                     speed_m_per_s=c.speed_m_per_s, source=source,
                     label=f"{run.path} condition {c.index}",
                     provenance=seg.provenance.merged(condition=c.index, direction=direction,
                                                      bin_width=width))


def all_curves(run: TTCRun, seg: Segmentation | None = None, **kwargs) -> list[tuple[Condition, dict[str, SlipSweep]]]:
    """Every condition of ``run`` with its curves."""
    seg = seg or segment_run(run)
    return [(c, condition_curves(run, seg, c, **kwargs)) for c in seg.conditions]
