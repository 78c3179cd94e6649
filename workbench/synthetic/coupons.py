"""Synthetic sandwich-coupon load-displacement files (SYNTHETIC: not measurements).

    python -m workbench.synthetic.coupons OUTDIR [--seed N] [--noise 0.01] [--refine 1.0]

For TC0D, TC90D, TC45D (three specimens each) and the planar sample, each specimen is this
workbench's own FE virtual test (:func:`workbench.coupon.virtual.simulate`) with the study's cord
parameters (table 4.2: 0.2826 mm^2, 0.838 mm, E = 3415 MPa) and its own scatter: total thickness
4.7 mm + N(0, 0.1 mm) (the tread takes the difference), both cord angles offset by
U(-2, +2) deg. The curve is resampled every 0.05 mm of crosshead travel at 10 mm/min and gets
load-cell noise N(0, noise x load + 0.02 N) and extension noise N(0, 1 um). Files are in the
raw tensile-frame format :func:`workbench.io.tensile.read_tensile` reads (a key,value header,
a blank line, column names, units in parentheses, then time, extension, load); dataset.toml
lists each file's coupon and the truth.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

import numpy as np
from scipy.interpolate import CubicSpline

from ..catalogue.datasets import write_dataset_toml
from ..coupon.model import read_coupon
from ..coupon.virtual import simulate
from ..records import write_atomic
from ..units import from_si, parse_quantity

COUPONS = {"TC0D": "tc0d.toml", "TC90D": "tc90d.toml", "TC45D": "tc45d.toml",
           "planar": "planar.toml"}
SPECIMENS = {"TC0D": 3, "TC90D": 3, "TC45D": 3, "planar": 1}
STEP_M = 0.05e-3
RATE_M_PER_S = parse_quantity("10 mm/min", "velocity")
THICKNESS_SD_M = 0.1e-3
ANGLE_SPREAD_DEG = 2.0
LOAD_FLOOR_N = 0.02
EXTENSION_SD_M = 1e-6


@dataclasses.dataclass(frozen=True)
class Specimen:
    coupon: str
    label: str
    thickness_m: float
    angle_offset_deg: float


def draw_specimens(rng: np.random.Generator, nominal_thickness_m: dict[str, float]):
    """The specimens of the coupon types in ``nominal_thickness_m``. The draws of every type
    are made in turn, so a subset of types gets the specimens the full set would."""
    out = []
    for coupon, n in SPECIMENS.items():
        for i in range(n):
            dt, angle = rng.normal(0, THICKNESS_SD_M), rng.uniform(-ANGLE_SPREAD_DEG, ANGLE_SPREAD_DEG)
            if coupon in nominal_thickness_m:
                out.append(Specimen(coupon, f"{coupon}-{i + 1}", nominal_thickness_m[coupon] + dt, angle))
    return out


def specimen_model(model, specimen: Specimen):
    a, b = model.ply_angles_deg
    d = specimen.angle_offset_deg
    return model.with_changes(thickness_m=specimen.thickness_m, ply_angles_deg=(a + d, b + d))


def raw_frame_text(specimen: Specimen, model, displacement_m, force_N, rng, noise: float) -> str:
    """A tensile-frame export of one specimen's curve (resampled, with noise)."""
    ext = np.arange(0.0, model.max_displacement_m + 1e-12, STEP_M)
    load = CubicSpline(displacement_m, force_N)(ext)
    load = load + rng.normal(0.0, noise * np.abs(load) + LOAD_FLOOR_N)
    ext_meas = ext + rng.normal(0.0, EXTENSION_SD_M, ext.shape)
    ext_meas[0] = 0.0
    time_s = ext / RATE_M_PER_S
    planar = model.shape == "rectangle"
    header = [("Specimen label", specimen.label),
              ("Test mode", "planar tension" if planar else "uniaxial tension"),
              ("Gauge length", f"{model.grip_separation_m * 1e3 if planar else model.gauge_length_m * 1e3:.2f},mm"),
              ("Width", f"{model.gauge_width_m * 1e3:.2f},mm"),
              ("Thickness", f"{specimen.thickness_m * 1e3:.3f},mm"),
              ("Rate 1", f"{from_si(RATE_M_PER_S, 'mm/min'):.3f},mm/min"),
              ("Synthetic", "true"),
              ("Generator", "workbench.synthetic.coupons (FE virtual test + scatter + noise)")]
    lines = [f"{k},{v}" for k, v in header] + ["", "Time,Extension,Load", "(s),(mm),(N)"]
    lines += [f"{t:.2f},{e * 1e3:.5f},{f:.4f}" for t, e, f in zip(time_s, ext_meas, load)]
    return "\n".join(lines) + "\n"


def generate(outdir: str | Path, seed: int = 20261213, noise: float = 0.01,
             refine: float = 1.0, models_dir: str | Path | None = None,
             coupons: tuple[str, ...] = tuple(COUPONS), progress: bool = True) -> Path:
    """Write the synthetic coupon dataset into ``outdir``; return its dataset.toml path."""
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    base = Path(models_dir) if models_dir else Path(__file__).resolve().parents[2] / "fe_models" / "coupons"
    models = {c: read_coupon(base / COUPONS[c]).refined(refine) for c in coupons}
    rng = np.random.default_rng(seed)
    specimens = draw_specimens(rng, {c: m.thickness_m for c, m in models.items()})
    files = []
    for spec in specimens:
        model = specimen_model(models[spec.coupon], spec)
        result = simulate(model, progress=progress)
        name = f"{spec.label}.csv"
        write_atomic(outdir / name, raw_frame_text(spec, model, result.displacement_m,
                                                   result.force_N, rng, noise))
        files.append({"path": name, "coupon": spec.coupon, "specimen": spec.label,
                      "thickness_m": spec.thickness_m, "angle_offset_deg": spec.angle_offset_deg})
    cord = next(iter(models.values())).cord.parameters
    meta = {"dataset": {"title": "Hoosier LC0 sandwich coupons TC0D/TC90D/TC45D and planar "
                                 "tension, load vs crosshead displacement (SYNTHETIC)",
                        "synthetic": True,
                        "source": "generated by `python -m workbench.synthetic.coupons OUTDIR` "
                                  f"(seed {seed}) from the workbench's FE virtual tests with the "
                                  "study's cord parameters (table 4.2) plus specimen scatter and "
                                  "noise; not a measurement",
                        "date": "2026-12-13", "format": "tensile"},
            "specimen": {"material": "tread rubber over two carcass plies (crown of Hoosier LC0)",
                         "angle_tolerance_deg": ANGLE_SPREAD_DEG,   # cords cut within +/- this
                         "die": "ASTM D412 die C (estimate); planar 168 x 33 x 4.7 mm"},
            "test": {"note": "extension is crosshead displacement between clamped grips"},
            "truth": {"cord_modulus_Pa": cord["E"], "cord_area_m2": cord["area_m2"],
                      "cord_spacing_m": cord["spacing_m"], "seed": seed,
                      "load_noise_fraction": noise, "load_noise_floor_N": LOAD_FLOOR_N,
                      "extension_noise_sd_m": EXTENSION_SD_M, "thickness_sd_m": THICKNESS_SD_M,
                      "angle_spread_deg": ANGLE_SPREAD_DEG,
                      "mesh": {c: dict(m.mesh) for c, m in models.items()}},
            "files": files}
    return write_dataset_toml(outdir, meta)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m workbench.synthetic.coupons",
                                     description=__doc__.splitlines()[0])
    parser.add_argument("outdir")
    parser.add_argument("--seed", type=int, default=20261213)
    parser.add_argument("--noise", type=float, default=0.01, help="relative load noise (SD)")
    parser.add_argument("--refine", type=float, default=1.0, help="mesh refinement factor")
    args = parser.parse_args(argv)
    path = generate(args.outdir, seed=args.seed, noise=args.noise, refine=args.refine)
    print(path, file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
