"""Synthetic cyclic uniaxial tension of the Hoosier LC0 tread rubber (specimens TR-1..TR-4).

SYNTHETIC DATA, made to stand in for the study's tests (section 4.4.1, figs 4.8-4.9): TR-1 and
TR-2 in sessions 2 and 3 to 10 % strain, TR-3 and TR-4 in session 4 to 70 %, quasi-static
(0.0001 /s), six load-unload cycles each, written as raw tensile-frame exports (metadata block,
then time s, extension mm, load N).

Truth. The stable loading curve of a file, after its permanent set is removed as
:mod:`workbench.materials.cyclic` does (eqs. C.1-C.2), is

    T'(lambda') = s * f_n * T_Yeoh(lambda'; C10, C20, C30)                 (eq. 4.27)

with the study's Yeoh parameters (table 4.1), ``s`` the file's scale factor (specimen factor,
SD 2 %, times a session factor, SD 0.5 %, both normal, seeded) and f_n the cycle's softening
factor (below). Cycle by cycle (n = 1..6), in terms of the crosshead strain e = Delta L / L0:

* permanent set before cycle n: e_s(n-1) = e_set (1 - q^(n-1)), e_set = 6 % of the peak strain,
  q = 0.1 (the set grows mostly in the first cycle);
* loading: lambda' = (1 + e) / (1 + e_s(n-1)), T = s f_n T_Yeoh(lambda') / (1 + e_s(n-1)) for
  lambda' > 1, else 0 (slack); f_1 = 1 + v (first-cycle, Mullins-type softening: v = 0.15 on a
  virgin specimen, 0.05 in a repeat session), f_n = 1 + a r^(n-2) for n >= 2 (a = 0.0333,
  r = 0.1), so successive loadings differ by 3 %, 0.3 %, 0.03 %, ... of the peak stress and
  the 4th cycle is the first within 1 % of the previous one;
* unloading to the new set e_s(n): T(e) = eta(W) T_load(e_m), the cycle's loading curve at
  the strain e_m = e_s(n-1) + (e - e_s(n)) (e_max - e_s(n-1)) / (e_max - e_s(n)) (which maps
  the unloading range [e_s(n), e_max] onto the loading one), times the Ogden-Roxburgh damage
  function eta = 1 - erf((W_max - W) / (m W_max)) / r_or (r_or = 3, m = 0.5; W the Yeoh energy
  at e_m, W_max at the peak): unloading runs below loading (hysteresis), meets it at the peak
  and ends at zero stress at the new set; the virgin first cycle dissipates most.

Noise: load cell N(0, 0.01 N), encoder N(0, 0.2 um) on every sample. Geometry: ASTM D412 die C
(estimate, hoosier_lc0.md): gauge 33 mm x 6 mm, tread thickness about 2 mm (estimate); each
specimen's "measured" width and thickness scatter by 0.5 % SD and are written, rounded to
0.01 mm, in its header; the force is made with the rounded values, so the reader's nominal
stress is the truth above plus noise.

``python -m workbench.synthetic.tensile OUTDIR`` writes the CSV files and ``dataset.toml``;
the same seed gives byte-identical files.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

import numpy as np
from scipy.special import erf

from ..catalogue.datasets import write_dataset_toml
from ..errors import InputError
from ..materials.hyperelastic import get_model
from ..units import from_si

SEED = 20261213
YEOH_PA = {"C10": 0.566e6, "C20": -0.422e6, "C30": 0.229e6}     # table 4.1
DENSITY = "1122 kg/m^3"      # table 4.5 (0.000105 lbf s^2/in^4): the rubber card's density
SPECIMEN_SCALE_SD = 0.02
SESSION_SCALE_SD = 0.005
LOAD_NOISE_SD_N = 0.01
EXTENSION_NOISE_SD_M = 0.2e-6
GAUGE_LENGTH_M = 33e-3
WIDTH_M = 6e-3
THICKNESS_M = 2e-3
GEOMETRY_SD = 0.005
STRAIN_RATE_PER_S = 1e-4
CYCLES = 6
SAMPLES_PER_BRANCH = 200
VIRGIN_EXCESS = 0.15          # first loading of a virgin specimen above the stable curve
REPEAT_EXCESS = 0.05          # first loading in a repeat session (partly recovered)
SOFTENING_A, SOFTENING_R = 0.0333, 0.1
SET_FRACTION, SET_Q = 0.06, 0.1
OR_R, OR_M = 3.0, 0.5
DATE = "2026-12-13"

#: (specimen, session, peak nominal strain), in test order
RUNS = (("TR-1", "2", 0.10), ("TR-2", "2", 0.10), ("TR-1", "3", 0.10), ("TR-2", "3", 0.10),
        ("TR-3", "4", 0.70), ("TR-4", "4", 0.70))
SPECIMENS = ("TR-1", "TR-2", "TR-3", "TR-4")


@dataclasses.dataclass(frozen=True)
class Run:
    specimen: str
    session: str
    max_strain: float
    specimen_scale: float
    scale: float                   # specimen scale x session factor
    width_m: float
    thickness_m: float
    first_excess: float

    @property
    def filename(self) -> str:
        return f"{self.specimen}_session{self.session}.csv"

    def set_before(self, n: int) -> float:
        """Permanent set (nominal strain) before cycle n (1-based): e_set (1 - q^(n-1))."""
        return SET_FRACTION * self.max_strain * (1.0 - SET_Q ** (n - 1))

    def softening(self, n: int) -> float:
        return 1.0 + (self.first_excess if n == 1 else SOFTENING_A * SOFTENING_R ** (n - 2))


def yeoh_stress(stretch) -> np.ndarray:
    """Uniaxial nominal stress of the study's Yeoh rubber (eq. 4.27), Pa; 0 for stretch <= 1."""
    lam = np.maximum(np.asarray(stretch, dtype=float), 1.0)
    return get_model("yeoh").nominal_stress("uniaxial", lam, **YEOH_PA)


def yeoh_energy(stretch) -> np.ndarray:
    lam = np.maximum(np.asarray(stretch, dtype=float), 1.0)
    return get_model("yeoh").strain_energy("uniaxial", lam, **YEOH_PA)


def ogden_roxburgh(W, W_max: float) -> np.ndarray:
    """eta = 1 - erf((W_max - W) / (m W_max)) / r  (Ogden & Roxburgh 1999, beta = 0)."""
    return 1.0 - erf((W_max - np.asarray(W)) / (OR_M * W_max)) / OR_R


def plan(seed: int = SEED) -> list[Run]:
    """The runs with their seeded scale factors and measured geometry (fixed draw order)."""
    rng = np.random.default_rng(seed)
    spec_scale = dict(zip(SPECIMENS, 1.0 + SPECIMEN_SCALE_SD * rng.standard_normal(len(SPECIMENS))))
    width = dict(zip(SPECIMENS, np.round(WIDTH_M * (1 + GEOMETRY_SD * rng.standard_normal(4)), 5)))
    thick = dict(zip(SPECIMENS, np.round(THICKNESS_M * (1 + GEOMETRY_SD * rng.standard_normal(4)), 5)))
    session_scale = 1.0 + SESSION_SCALE_SD * rng.standard_normal(len(RUNS))
    seen: set[str] = set()
    runs = []
    for (spec, session, e_max), f in zip(RUNS, session_scale):
        runs.append(Run(spec, session, e_max, float(spec_scale[spec]), float(spec_scale[spec] * f),
                        float(width[spec]), float(thick[spec]),
                        REPEAT_EXCESS if spec in seen else VIRGIN_EXCESS))
        seen.add(spec)
    return runs


def crosshead_strain(run: Run) -> tuple[np.ndarray, np.ndarray]:
    """Time (s) and crosshead strain of CYCLES triangular cycles 0 -> e_max -> 0."""
    up = np.linspace(0.0, run.max_strain, SAMPLES_PER_BRANCH + 1)
    one = np.concatenate([up, up[-2::-1]])
    e = np.concatenate([one] + [one[1:]] * (CYCLES - 1))
    dt = run.max_strain / STRAIN_RATE_PER_S / SAMPLES_PER_BRANCH
    return dt * np.arange(e.size), e


def nominal_stress(run: Run, e: np.ndarray) -> np.ndarray:
    """Noise-free recorded nominal stress T = F / A0 along the crosshead strain history e."""
    T = np.zeros_like(e)
    per_cycle = 2 * SAMPLES_PER_BRANCH
    for n in range(1, CYCLES + 1):
        s0, s1 = run.set_before(n), run.set_before(n + 1)
        f = run.scale * run.softening(n)

        def loading(strain):
            return f * yeoh_stress((1 + strain) / (1 + s0)) / (1 + s0)

        a = (n - 1) * per_cycle
        load = slice(a, a + SAMPLES_PER_BRANCH + 1)
        unload = slice(a + SAMPLES_PER_BRANCH, a + per_cycle + 1)
        T[load] = loading(e[load])
        mapped = s0 + (e[unload] - s1) * (run.max_strain - s0) / (run.max_strain - s1)
        W = yeoh_energy((1 + mapped) / (1 + s0))
        W_max = float(yeoh_energy((1 + run.max_strain) / (1 + s0)))
        T[unload] = np.where(e[unload] > s1, ogden_roxburgh(W, W_max) * loading(mapped), 0.0)
    return T


def raw_file(run: Run, rng: np.random.Generator) -> str:
    """The run as a raw tensile-frame export (Bluehill-style header block)."""
    t, e = crosshead_strain(run)
    force = nominal_stress(run, e) * run.width_m * run.thickness_m
    force = force + LOAD_NOISE_SD_N * rng.standard_normal(e.size)
    ext = e * GAUGE_LENGTH_M + EXTENSION_NOISE_SD_M * rng.standard_normal(e.size)
    rate_mm_min = from_si(STRAIN_RATE_PER_S * GAUGE_LENGTH_M, "mm/min")
    head = [
        ("Specimen label", run.specimen), ("Test mode", "uniaxial tension"),
        ("Session", run.session), ("Date", DATE),
        ("Gauge length", f"{GAUGE_LENGTH_M * 1e3:.2f}", "mm"),
        ("Width", f"{run.width_m * 1e3:.2f}", "mm"), ("Thickness", f"{run.thickness_m * 1e3:.2f}", "mm"),
        ("Rate 1", f"{rate_mm_min:.4f}", "mm/min"), ("Cycles", str(CYCLES)),
        ("Maximum strain", f"{100 * run.max_strain:g}", "%"), ("Synthetic", "true"),
        ("Generator", f"workbench.synthetic.tensile seed {SEED}"),
    ]
    lines = [",".join(h) for h in head] + ["", "Time,Extension,Load", "(s),(mm),(N)"]
    lines += [f"{a:.1f},{b * 1e3:.5f},{c:.4f}" for a, b, c in zip(t, ext, force)]
    return "\n".join(lines) + "\n"


def dataset_meta(runs: list[Run], seed: int) -> dict:
    return {
        "dataset": {
            "title": "Hoosier LC0 tread rubber TR-1..TR-4, quasi-static cyclic uniaxial tension (SYNTHETIC)",
            "synthetic": True,
            "source": (f"generated by `python -m workbench.synthetic.tensile OUTDIR` "
                       f"(workbench.synthetic.tensile, seed {seed}) from the study's Yeoh parameters "
                       f"C10 = 0.566, C20 = -0.422, C30 = 0.229 MPa (table 4.1), with Mullins-type "
                       f"first-cycle softening, permanent set, Ogden-Roxburgh hysteresis, "
                       f"specimen scatter and load-cell noise; not a measurement"),
            "date": DATE, "format": "tensile",
        },
        "specimen": {"material": "Hoosier LC0 tread rubber",
                     "die": "ASTM D412 die C (estimate): gauge 33 mm x 6 mm",
                     "thickness_note": "about 2 mm (estimate); each file's header holds its measured size",
                     "density": DENSITY, "density_source": "table 4.5"},
        "test": {"mode": "uniaxial", "strain_rate": "0.0001 /s (quasi-static)",
                 "standard": "ASTM D412-06a(2013)"},
        "truth": {
            "model": "yeoh", **{f"{k}_Pa": v for k, v in YEOH_PA.items()}, "seed": seed,
            "specimen_scale_sd": SPECIMEN_SCALE_SD, "session_scale_sd": SESSION_SCALE_SD,
            "load_noise_sd_N": LOAD_NOISE_SD_N, "extension_noise_sd_m": EXTENSION_NOISE_SD_M,
            "cycles": CYCLES, "virgin_excess": VIRGIN_EXCESS, "repeat_excess": REPEAT_EXCESS,
            "softening_a": SOFTENING_A, "softening_r": SOFTENING_R,
            "set_fraction_of_peak_strain": SET_FRACTION, "set_q": SET_Q,
            "ogden_roxburgh_r": OR_R, "ogden_roxburgh_m": OR_M,
            "first_stable_cycle": 4,
            "mean_scale_factor": float(np.mean([r.scale for r in runs])),
            "specimen_scale_factors": {r.specimen: r.specimen_scale for r in runs},
            "note": ("stable set-free loading curve of a file = scale_factor x Yeoh(C10, C20, C30) x "
                     "f_n, f_6 - 1 = 3e-6; a joint Yeoh fit returns C_i x (a weighted mean of the "
                     "files' scale factors)"),
        },
        "files": [{"path": r.filename, "specimen": r.specimen, "session": r.session,
                   "max_strain": r.max_strain, "cycles": CYCLES, "scale_factor": r.scale,
                   "permanent_set_first_cycle": r.set_before(2),
                   "permanent_set_last_cycle": r.set_before(CYCLES)} for r in runs],
    }


def generate(outdir: str | Path, seed: int = SEED, force: bool = False) -> list[Path]:
    """Write the raw files and dataset.toml into ``outdir``; existing different files are kept
    unless ``force`` (raw files are never silently rewritten)."""
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    runs = plan(seed)
    rng = np.random.default_rng([seed, 1])
    texts = {r.filename: raw_file(r, rng) for r in runs}
    for name, text in texts.items():
        target = outdir / name
        if target.exists() and target.read_text() != text and not force:
            raise InputError("exists with different content; not overwritten (use --force)", path=target)
    written = []
    for name, text in texts.items():
        (outdir / name).write_text(text)
        written.append(outdir / name)
    written.append(write_dataset_toml(outdir, dataset_meta(runs, seed)))
    return written


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m workbench.synthetic.tensile", description=__doc__.splitlines()[0])
    p.add_argument("outdir")
    p.add_argument("--seed", type=int, default=SEED)
    p.add_argument("--force", action="store_true", help="overwrite files that differ")
    args = p.parse_args(argv)
    try:
        for path in generate(args.outdir, args.seed, args.force):
            print(path)
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
