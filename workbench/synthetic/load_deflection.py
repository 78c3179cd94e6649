"""Synthetic load-deflection runs of a tire on a flat plate, labelled synthetic.

Not measured data: a generator that exercises the load-deflection reader and the spring-rate
regression with the shape of figures 5.4-5.5. The loading path is a quadratic transition joined
with matching slope to a line of slope k (the spring rate):

    F(d) = k d^2 / (2 d_t)          for d < d_t
    F(d) = k (d - d_t / 2)          for d >= d_t

The unloading path lies below by a hysteresis H 4 x (1 - x), x = d / d_max (zero at both ends).
Quasi-static runs (displacement control at a crosshead speed, sampled at 2 Hz) are stiffer than
the static ones by ``rate_factor`` and have more hysteresis; static manual runs are
load-controlled held points every 25 lbf. Noise: 0.4 lbf on load (quasi-static), 0.001 in on
the dial deflection (static). The spring rates are invented inside the plausibility band of
reference/hoosier_lc0.md (300-900 lbf/in at 10 psi); they are not the study's (withheld).

``python -m workbench.synthetic.load_deflection [FOLDER]`` writes the example dataset
(default ``lab_data/hoosier_lc0/load_deflection``).
"""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import numpy as np

from ..catalogue.datasets import write_dataset_toml
from ..records import write_atomic
from ..units import from_si, to_si

SEED = 5

#: invented static spring rates, lbf/in, by pressure in psi
RATES_LBF_PER_IN = {8: 470.0, 10: 560.0, 12: 650.0, 14: 740.0}
TRANSITION_IN = 0.08          # d_t: end of the quadratic transition
PEAK_LBF = 250.0
SESSIONS = (  # session, control, speed (in/min or "static"), rate factor, hysteresis / peak load
    ("1", "DC", 0.2, 1.03, 0.06),
    ("1_manual", "LC", "static", 1.00, 0.03),
    ("6", "DC", 0.6, 1.04, 0.08),
)


@dataclasses.dataclass(frozen=True)
class Run:
    session: str
    pressure_psi: float
    control: str
    speed: float | str
    rate_N_per_m: float               # the slope of the linear region of this run
    time_s: np.ndarray | None
    deflection_m: np.ndarray
    load_N: np.ndarray


def loading_load(d_m, rate_N_per_m: float, transition_m: float) -> np.ndarray:
    """The loading path: quadratic transition, then linear with slope ``rate``."""
    d = np.asarray(d_m, dtype=float)
    return np.where(d < transition_m, rate_N_per_m * d**2 / (2 * transition_m),
                    rate_N_per_m * (d - transition_m / 2))


def loading_deflection(f_N, rate_N_per_m: float, transition_m: float) -> np.ndarray:
    """Inverse of :func:`loading_load`."""
    f = np.asarray(f_N, dtype=float)
    f_t = rate_N_per_m * transition_m / 2
    return np.where(f < f_t, np.sqrt(2 * transition_m * np.maximum(f, 0) / rate_N_per_m),
                    f / rate_N_per_m + transition_m / 2)


def make_runs(seed: int = SEED) -> list[Run]:
    rng = np.random.default_rng(seed)
    runs = []
    d_t = to_si(TRANSITION_IN, "in")
    peak = to_si(PEAK_LBF, "lbf")
    for session, control, speed, factor, hyst in SESSIONS:
        for p_psi, k_lbf in sorted(RATES_LBF_PER_IN.items(), reverse=True):   # 14 -> 8 psi, as table 5.1
            k = to_si(k_lbf, "lbf/in") * factor
            d_max = float(loading_deflection(peak, k, d_t))
            if control == "DC":
                v = to_si(speed, "in/min")
                n = int(np.ceil(d_max / v * 2.0))                            # 2 Hz
                up = np.linspace(0, d_max, n + 1)
                d = np.concatenate([up, up[-2::-1]])
                time = np.arange(len(d)) * 0.5
                f = loading_load(d, k, d_t)
                f[n + 1:] -= hyst * peak * 4 * (d[n + 1:] / d_max) * (1 - d[n + 1:] / d_max)
                f += rng.normal(0, to_si(0.4, "lbf"), len(f))
            else:
                steps = to_si(np.arange(0, PEAK_LBF + 1e-9, 25.0), "lbf")
                f = np.concatenate([steps, steps[-2::-1]])
                d = loading_deflection(f, k, d_t)
                # unloading: the same hysteresis, expressed as extra deflection at the held load
                down = slice(len(steps), None)
                x = d[down] / d_max
                d[down] += hyst * peak * 4 * x * (1 - x) / k
                d = d + rng.normal(0, to_si(0.001, "in"), len(d))
                d[0] = 0.0
                time = None
            runs.append(Run(session, float(p_psi), control, speed, k, time, d, f))
    return runs


def run_csv(run: Run) -> str:
    speed = run.speed if isinstance(run.speed, str) else f"{run.speed} in/min"
    head = [f"# SYNTHETIC load-deflection run (workbench.synthetic.load_deflection, seed {SEED})",
            f"# session: {run.session}", f"# pressure: {run.pressure_psi:g} psi",
            f"# control: {run.control}", f"# speed: {speed}"]
    if run.time_s is not None:
        rows = ["Time (s),Deflection (in),Load (lbf)"] + [
            f"{t:.1f},{from_si(d, 'in'):.5f},{from_si(f, 'lbf'):.2f}"
            for t, d, f in zip(run.time_s, run.deflection_m, run.load_N)]
    else:
        rows = ["Deflection (in),Load (lbf)"] + [
            f"{from_si(d, 'in'):.4f},{from_si(f, 'lbf'):.1f}" for d, f in zip(run.deflection_m, run.load_N)]
    return "\n".join(head + rows) + "\n"


def file_name(run: Run) -> str:
    return f"session{run.session}_{run.pressure_psi:g}psi.csv"


def write_dataset(folder: str | Path, seed: int = SEED) -> Path:
    """Write every run and a dataset.toml (synthetic = true) into ``folder``."""
    folder = Path(folder)
    runs = make_runs(seed)
    files = []
    for run in runs:
        write_atomic(folder / file_name(run), run_csv(run))
        files.append({"path": file_name(run), "session": run.session,
                      "pressure": f"{run.pressure_psi:g} psi", "control": run.control,
                      "speed": run.speed if isinstance(run.speed, str) else f"{run.speed} in/min"})
    meta = {
        "dataset": {"title": "Hoosier LC0 static and quasi-static load-deflection (SYNTHETIC example)",
                    "synthetic": True,
                    "source": f"generated by workbench.synthetic.load_deflection (seed {seed}); not measured",
                    "date": "2026-12-13", "format": "load-deflection"},
        "specimen": {"tire": "Hoosier LC0 18.0x6.0-10", "rim": "10 x 7 in"},
        "test": {"matrix": "table 5.1 layout: DC at 0.2 and 0.6 in/min (quasi-static), LC manual (static)",
                 "plate": "flat rigid plate, fixture 8150 lbf/in"},
        "generator": {"static_rates_lbf_per_in": {f"{p}psi": k for p, k in RATES_LBF_PER_IN.items()},
                      "transition": f"{TRANSITION_IN} in",
                      "rate_factors": {s[0]: s[3] for s in SESSIONS}},
        "files": files,
    }
    return write_dataset_toml(folder, meta)


if __name__ == "__main__":
    root = Path(__file__).resolve().parents[2]
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else root / "lab_data" / "hoosier_lc0" / "load_deflection"
    print(write_dataset(out))
