"""Synthetic DIC image pair of the planar-tension coupon (SYNTHETIC: not a measurement).

    python -m workbench.synthetic.dic_planar OUTDIR [--seed N] [--noise 1.0] [--refine 2]

The planar sample's FE virtual test (``fe_models/coupons/planar.toml`` with the study's cord
modulus, table 4.2: E = 3415 MPa; the mesh refined ``refine`` times) gives the in-plane
displacement of its top face at the full extension (2.5 mm). A speckle pattern painted on that
face is seen by a camera at ``LENGTH_PER_PX_M`` (0.1 mm/px), image x along the pull (FE x), image
y down (FE y up: the frame's flip), the image centre on the gauge centre, the window
``WINDOW_M`` of the reference face (28 x 40 mm: the gauge between the grips, 33 mm apart, and
the central part of the 168 mm width). The reference image is the pattern; the deformed image
is the same pattern carried by the FE displacement, ``I_def(x) = I(phi^-1(x))``
(:class:`~workbench.dic.speckle.FieldMotion`: no image is resampled), each with Gaussian noise of
``noise`` grey levels, 8-bit. ``truth.csv`` holds the FE field on the DIC grid (Green-Lagrange
strain and displacement interpolated from the FE surface, DIC-export format) so that
``workbench datasets check`` parses the dataset; ``dataset.toml`` records the frame, the scale
and the FE model that made the images. A DIC run on the pair shows what the correlation and its
strain plane fits recover of a known, heterogeneous field (the free edges are outside the
window, the grips' shear is inside it), not that the FE model is right.
"""

from __future__ import annotations

import argparse
import datetime
import sys
from pathlib import Path

import numpy as np

from ..catalogue.datasets import write_dataset_toml
from ..coupon.model import read_coupon
from ..coupon.virtual import simulate
from ..dic.compare import interpolate_linear
from ..dic.images import write_image
from ..dic.speckle import FieldMotion, SpecklePattern
from ..io.dicexport import DICField, write_fields_csv
from ..records import sha256_file

LENGTH_PER_PX_M = 0.1e-3
WINDOW_M = (28e-3, 40e-3)          # reference face seen by the camera: along, across the pull
CORD_MODULUS_PA = 3415e6           # table 4.2
DIC_SETTINGS = {"subset_px": 31, "step_px": 8, "strain_window": 7}


def image_frame(width_px: int, height_px: int) -> dict:
    """The DIC-to-FE frame of the images: FE origin at the image centre (mm, image axes), FE y
    up (flipped), no rotation; what ``workbench dic compare --origin-mm`` takes."""
    return {"origin_mm": [(width_px - 1) / 2 * LENGTH_PER_PX_M * 1e3,
                          (height_px - 1) / 2 * LENGTH_PER_PX_M * 1e3],
            "rotation_deg": 0.0, "flip_y": True}


def fe_to_px(x_m, y_m, width_px: int, height_px: int):
    """Image pixel coordinates of FE surface points (the frame of :func:`image_frame`)."""
    s = LENGTH_PER_PX_M
    return (width_px - 1) / 2 + np.asarray(x_m) / s, (height_px - 1) / 2 - np.asarray(y_m) / s


def planar_pair(fe_field, seed: int = 20261217, noise_sd: float = 1.0):
    """(reference, deformed) 8-bit images of the FE surface field's motion (module docstring)."""
    width = int(round(WINDOW_M[0] / LENGTH_PER_PX_M))
    height = int(round(WINDOW_M[1] / LENGTH_PER_PX_M))
    x_px, y_px = fe_to_px(fe_field.x_m, fe_field.y_m, width, height)
    motion = FieldMotion(x_px, y_px, np.asarray(fe_field.values["u_m"]) / LENGTH_PER_PX_M,
                         -np.asarray(fe_field.values["v_m"]) / LENGTH_PER_PX_M)
    pattern = SpecklePattern(width, height, seed=seed)
    return (pattern.render(None, noise_sd, noise_seed=seed + 1),
            pattern.render(motion, noise_sd, noise_seed=seed + 2))


def truth_field(fe_field, width_px: int, height_px: int, step_px: int):
    """The FE field on the DIC grid as a DICField (Green-Lagrange, image axes: FE y up is image
    y down, so E_xy and v change sign)."""
    ys, xs = np.arange(0, height_px, step_px), np.arange(0, width_px, step_px)
    yy, xx = np.meshgrid(ys.astype(float), xs.astype(float), indexing="ij")
    px = np.column_stack(fe_to_px(fe_field.x_m, fe_field.y_m, width_px, height_px))
    q = np.column_stack([xx.ravel(), yy.ravel()])
    names = list(fe_field.values)
    at = interpolate_linear(px, np.column_stack([fe_field.values[k] for k in names]), q)
    v = dict(zip(names, at.T))
    s = LENGTH_PER_PX_M
    return DICField(exx=v["exx"], eyy=v["eyy"], exy=-v["exy"], corr=np.ones(len(q)),
                    x_px=q[:, 0], y_px=q[:, 1], u_px=v["u_m"] / s, v_px=-v["v_m"] / s,
                    grid_shape=xx.shape, strain_measure="green-lagrange",
                    label="FE truth (synthetic)").with_scale(s)


def generate(outdir: str | Path, seed: int = 20261217, noise_sd: float = 1.0,
             refine: float = 2.0, models_dir: str | Path | None = None,
             progress: bool = True) -> Path:
    """Write the synthetic planar DIC dataset into ``outdir``; return its dataset.toml path."""
    outdir = Path(outdir)
    base = Path(models_dir) if models_dir else Path(__file__).resolve().parents[2] / "fe_models" / "coupons"
    model = read_coupon(base / "planar.toml").refined(refine)
    result = simulate(model, CORD_MODULUS_PA, progress=progress)
    fe = result.surface_field()
    reference, deformed = planar_pair(fe, seed, noise_sd)
    height, width = reference.shape
    write_image(outdir / "planar_ref.png", reference)
    write_image(outdir / "planar_def.png", deformed)
    write_fields_csv(truth_field(fe, width, height, DIC_SETTINGS["step_px"]), outdir / "truth.csv")
    meta = {"dataset": {"title": "Planar-tension coupon (rectangular TC90D), DIC image pair at "
                                 f"{model.max_displacement_m * 1e3:g} mm extension (SYNTHETIC)",
                        "synthetic": True, "format": "dic-export",
                        "source": "generated by `python -m workbench.synthetic.dic_planar OUTDIR` "
                                  f"(seed {seed}): a speckle pattern carried by the workbench's own "
                                  "FE displacement field of the planar virtual test (cord E = "
                                  f"{CORD_MODULUS_PA / 1e6:.0f} MPa, table 4.2; mesh x{refine:g}), "
                                  f"Gaussian noise {noise_sd:g} grey levels, 8-bit; not a "
                                  "measurement",
                        "date": datetime.date.today().isoformat()},
            "specimen": {"coupon": "planar", "model": "fe_models/coupons/planar.toml",
                         "gauge": "168 x 33 x 4.7 mm, cords +/-60 deg to the pull"},
            "test": {"extension": f"{model.max_displacement_m * 1e3:g} mm",
                     "length_per_px": f"{LENGTH_PER_PX_M * 1e3:g} mm", **image_frame(width, height),
                     "noise_sd_grey": noise_sd, "seed": seed, "dic": DIC_SETTINGS},
            "truth": {"cord_modulus_Pa": CORD_MODULUS_PA, "mesh_refine": refine,
                      "force_N": float(result.force_N[-1])},
            "files": [{"path": "truth.csv", "frame": "planar_def.png"}],
            "images": [{"path": n, "sha256": sha256_file(outdir / n)}
                       for n in ("planar_ref.png", "planar_def.png")]}
    return write_dataset_toml(outdir, meta)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m workbench.synthetic.dic_planar",
                                     description=__doc__.splitlines()[0])
    parser.add_argument("outdir", help="folder for the images, truth.csv and dataset.toml")
    parser.add_argument("--seed", type=int, default=20261217, help="pattern and noise seed")
    parser.add_argument("--noise", type=float, default=1.0, help="noise SD in grey levels")
    parser.add_argument("--refine", type=float, default=2.0, help="FE mesh refinement factor")
    args = parser.parse_args(argv)
    print(generate(args.outdir, seed=args.seed, noise_sd=args.noise, refine=args.refine),
          file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
