"""``workbench dic run|sequence|plot|synth``: digital image correlation from images to fields."""

from __future__ import annotations

import datetime
import json
import math
import time
from pathlib import Path

import numpy as np

from ..catalogue.datasets import load_dataset, write_dataset_toml
from ..dic.analysis import analyse_pair, field_from_truth, scale_from_length
from ..dic.compare import FESurfaceField, ImageFrame, compare_with_fe, sensor_readings
from ..dic.images import read_image, read_mask, sequence_files, write_image
from ..dic.plot import plot_comparison, plot_field
from ..dic.sequence import track_sequence
from ..dic.speckle import AffineMotion, SpecklePattern
from ..dic.strain import check_window
from ..dic.subsets import CorrelationSettings
from ..errors import InputError
from ..io.dicexport import read_dic_export, write_fields_csv
from ..records import Provenance, check_output_path, sha256_file
from ..textfile import read_text
from ..units import parse_positive, parse_quantity
from . import add_json_flag, emit, table


def register(sub) -> None:
    p = sub.add_parser("dic", help="2D digital image correlation: displacement and strain fields")
    s = p.add_subparsers(dest="action", metavar="ACTION", required=True)

    a = s.add_parser("run", help="correlate a reference/deformed image pair -> FIELDS.csv")
    a.add_argument("reference", help="reference image (PNG, TIFF, BMP, JPEG)")
    a.add_argument("deformed", help="deformed image, same size")
    _correlation_options(a)
    a.add_argument("--out", required=True, help="FIELDS.csv to write")
    add_json_flag(a)
    a.set_defaults(func=_run)

    a = s.add_parser("sequence", help="correlate every image of a folder with the first "
                                      "(total) or the previous (incremental)")
    a.add_argument("folder", help="folder of images; name order, the first is the reference")
    a.add_argument("--reference", choices=("total", "incremental"), default="total",
                   help="reference of each frame (default total)")
    _correlation_options(a)
    a.add_argument("--out", required=True, help="folder for FIELDS_<image>.csv, one per frame")
    add_json_flag(a)
    a.set_defaults(func=_sequence)

    a = s.add_parser("plot", help="contour overlay of a FIELDS.csv on its image (PNG)")
    a.add_argument("fields", help="FIELDS.csv (or a DIC export)")
    a.add_argument("--quantity", default="exx", help="u, v, exx, eyy, exy, e1, e2, corr")
    a.add_argument("--image", help="reference image underlay")
    a.add_argument("--mm", action="store_true", help="axes and displacements in mm")
    _fields_scale_option(a)
    a.add_argument("--out", required=True, help="PNG to write")
    add_json_flag(a)
    a.set_defaults(func=_plot)

    a = s.add_parser("compare", help="DIC field against an FE surface field: difference maps "
                                     "and sensor points (table 4.3)")
    a.add_argument("fields", help="FIELDS.csv (or a DIC export)")
    a.add_argument("fe", help="FE surface field as JSON (FESurfaceField.to_json())")
    a.add_argument("--origin-mm", required=True, metavar="X,Y",
                   help="FE origin in the DIC's mm coordinates (image x right, y down)")
    a.add_argument("--rotation-deg", type=float, default=0.0, help="FE x axis from image x")
    a.add_argument("--no-flip-y", action="store_true",
                   help="FE y points down like the image's (default: FE y up)")
    _fields_scale_option(a)
    a.add_argument("--quantity", default="exx", help="sensor quantity: exx, eyy or exy")
    a.add_argument("--sensors", default=None,
                   help="sensor points X,Y in mm (FE frame), ';'-separated (default: the FE field's "
                        "own, its coupon model's [test] sensor_x: table 4.3 for the study's coupons)")
    a.add_argument("--sensor-radius-mm", type=float, default=1.0,
                   help="DIC points within this distance of a sensor are averaged (default 1)")
    a.add_argument("--plot", help="PNG of DIC, FE and DIC - FE maps of the quantity")
    add_json_flag(a)
    a.set_defaults(func=_compare)

    a = s.add_parser("synth", help="synthetic speckle images with a known motion (labelled "
                                   "synthetic), to test DIC settings and a setup's noise floor")
    a.add_argument("out", help="folder to write images, truth.csv and dataset.toml into")
    a.add_argument("--size", default="256x256", help="WIDTHxHEIGHT in px (default 256x256)")
    a.add_argument("--translate", default="0,0", help="rigid translation DX,DY in px")
    a.add_argument("--gradient", default="0,0,0,0",
                   help="displacement gradient du/dx,du/dy,dv/dx,dv/dy about the image centre")
    a.add_argument("--frames", type=int, default=2,
                   help="images, the motion growing linearly from none to the full (default 2)")
    a.add_argument("--noise", type=float, default=1.0, help="noise SD in grey levels (default 1)")
    a.add_argument("--seed", type=int, default=0, help="seed of the pattern and the noise")
    a.add_argument("--length-per-px", help="camera scale to record in dataset.toml, e.g. "
                                           "'0.05 mm' (used by run/sequence without --scale)")
    add_json_flag(a)
    a.set_defaults(func=_synth)


def _fields_scale_option(a) -> None:
    a.add_argument("--scale", help="length per pixel, with unit, e.g. '0.05 mm', when the file "
                   "has no _mm columns")


def _correlation_options(a) -> None:
    a.add_argument("--subset", type=int, default=31, help="subset size in px, odd (default 31)")
    a.add_argument("--step", type=int, default=8, help="grid step in px (default 8)")
    a.add_argument("--strain-window", type=int, default=15,
                   help="plane-fit window in grid points, odd (default 15)")
    a.add_argument("--roi", help="region of interest x0,y0,x1,y1 in px")
    a.add_argument("--mask", help="mask image, non-zero where the specimen is")
    a.add_argument("--seed-point", action="append", metavar="X,Y",
                   help="seed position in px (repeatable; default the ROI centre)")
    a.add_argument("--min-corr", type=float, default=0.9,
                   help="ZNCC below which a point fails (default 0.9)")
    a.add_argument("--scale", help="length per pixel, with unit, e.g. '0.05 mm': adds x_mm, y_mm, "
                   "u_mm, v_mm")
    a.add_argument("--known-length", metavar="LENGTH,PIXELS",
                   help="scale from a length seen in the image, e.g. '25 mm,812.5'")


def _numbers(text: str, count: int, what: str, kind=float) -> list:
    parts = [t.strip() for t in str(text).replace("x", ",").split(",")]
    try:
        values = [kind(t) for t in parts]
    except ValueError:
        values = []
    if len(values) != count:
        raise InputError(f"{what} '{text}': expected {count} comma-separated numbers")
    return values


def _settings(args):
    check_window(args.strain_window)   # before the correlation, not after it
    return CorrelationSettings(subset_px=args.subset, step_px=args.step, min_corr=args.min_corr)


def _scale_m(args) -> float | None:
    known = getattr(args, "known_length", None)
    if known is not None:
        if args.scale is not None:
            raise InputError("give --scale or --known-length, not both")
        length, sep, pixels = known.rpartition(",")
        try:
            return scale_from_length(parse_quantity(length, "length"), float(pixels))
        except ValueError:
            raise InputError(f"--known-length '{known}': expected LENGTH,PIXELS such as "
                             "'25 mm,812.5'") from None
    if args.scale is None:
        return None
    return parse_positive(args.scale, "length", "--scale (length per pixel)")


def _common(args, shape, paths):
    roi = tuple(_numbers(args.roi, 4, "--roi", int)) if args.roi else None
    mask = read_mask(args.mask, shape) if args.mask else None
    seeds = [tuple(_numbers(s, 2, "--seed-point")) for s in args.seed_point or []]
    dataset = _image_dataset(paths[0])
    prov = Provenance.of_files(paths, synthetic=bool(dataset and dataset.synthetic))
    scale = _scale_m(args)
    if scale is None and dataset is not None and "length_per_px" in dataset.test:
        scale = _metadata_scale(dataset)
    return roi, mask, seeds, prov, scale


def _image_dataset(image: Path):
    """The dataset whose folder holds the image (its dataset.toml), or None."""
    toml_path = Path(image).resolve().parent / "dataset.toml"
    return load_dataset(toml_path) if toml_path.is_file() else None


def _metadata_scale(dataset) -> float:
    """``[test] length_per_px = "0.05 mm"`` of a dataset: its camera's calibration, in m/px."""
    toml_path = Path(dataset.root) / "dataset.toml"
    try:
        scale = parse_quantity(dataset.test["length_per_px"], "length")
    except InputError as exc:
        raise InputError(f"[test] length_per_px: {exc}", path=toml_path) from None
    if not scale > 0:
        raise InputError("[test] length_per_px must be positive", path=toml_path)
    return scale


def _summary(field) -> dict:
    ok = ~field.failed
    mean = {q: float(np.nanmean(getattr(field, q))) if np.isfinite(getattr(field, q)).any()
            else None for q in ("exx", "eyy", "exy")}
    corr = field.corr[ok]
    return {"points": int(field.size), "failed": int((~ok).sum()),
            "mean_strain": mean, "strain_measure": field.strain_measure,
            "corr_min": float(corr.min()) if corr.size else None,
            "corr_median": float(np.median(corr)) if corr.size else None}


def _run(args) -> int:
    check_output_path(args.out)
    ref_path, def_path = Path(args.reference), Path(args.deformed)
    ref, de = read_image(ref_path), read_image(def_path)
    if ref.shape != de.shape:
        raise InputError(f"is {de.shape[1]}x{de.shape[0]} px, reference {ref_path.name} is "
                         f"{ref.shape[1]}x{ref.shape[0]}", path=def_path)
    roi, mask, seeds, prov, scale = _common(args, ref.shape, [ref_path, def_path])
    start = time.perf_counter()
    corr, field = analyse_pair(ref, de, _settings(args), args.strain_window, roi, mask,
                               scale, seeds or None, prov, progress=True)
    seconds = time.perf_counter() - start
    if field.failed.all():
        raise InputError(f"no subset correlated ({_status_text(corr.status_counts())}): "
                         "textureless or unrelated images?", path=def_path)
    out = write_fields_csv(field, args.out)
    valid = int(np.asarray(corr.status != 1).sum())
    result = dict(_summary(field), out=str(out), status=corr.status_counts(),
                  seconds=seconds, subsets_per_s=valid / seconds,
                  scale_m_per_px=field.scale_m_per_px, synthetic=prov.synthetic)
    return emit(args, result, lambda r: (
        f"{r['points'] - r['failed']}/{r['points']} points correlated "
        f"({_status_text(r['status'])}) in {r['seconds']:.2f} s\n"
        f"mean Green-Lagrange strain exx {_fmt(r['mean_strain']['exx'])} "
        f"eyy {_fmt(r['mean_strain']['eyy'])} exy {_fmt(r['mean_strain']['exy'])}\n"
        f"wrote {r['out']}" + ("  [synthetic]" if r["synthetic"] else "")))


def _sequence(args) -> int:
    check_output_path(args.out, folder=True)
    files = sequence_files(args.folder)
    images = [read_image(f) for f in files]
    for f, im in zip(files[1:], images[1:]):
        if im.shape != images[0].shape:
            raise InputError(f"is {im.shape[1]}x{im.shape[0]} px, {files[0].name} is "
                             f"{images[0].shape[1]}x{images[0].shape[0]}", path=f)
    roi, mask, _, prov, scale = _common(args, images[0].shape, files)
    if args.seed_point:
        raise InputError("--seed-point is not used by sequences (seeds come from frame 0)")
    start = time.perf_counter()
    fields = track_sequence(images, _settings(args), args.reference, args.strain_window, roi,
                            mask, scale, prov, progress=True)
    seconds = time.perf_counter() - start
    out = Path(args.out)
    frames = []
    for f, field in zip(files[1:], fields):
        path = write_fields_csv(field, out / f"FIELDS_{f.stem}.csv")
        frames.append(dict(_summary(field), image=f.name, out=str(path)))
    result = {"reference": args.reference, "reference_image": files[0].name, "frames": frames,
              "seconds": seconds, "synthetic": prov.synthetic}
    return emit(args, result, lambda r: table(
        [[x["image"], x["points"] - x["failed"], x["points"], x["mean_strain"]["exx"],
          x["mean_strain"]["eyy"], x["mean_strain"]["exy"], x["corr_min"]] for x in r["frames"]],
        ["image", "ok", "points", "exx", "eyy", "exy", "min ZNCC"])
        + f"\n{args.reference} reference, {r['seconds']:.1f} s; fields in {out}")


def _plot(args) -> int:
    check_output_path(args.out)
    field = _read_fields(args)
    if args.mm and field.x_m is None:
        raise InputError("--mm needs a scale: the file has no _mm columns; give --scale "
                         "LENGTH_PER_PX (e.g. '0.05 mm')", path=args.fields)
    image = read_image(args.image) if args.image else None
    out = plot_field(field, args.quantity, args.out, image=image, in_mm=args.mm)
    return emit(args, {"out": str(out), "quantity": args.quantity, "points": field.size,
                       "failed": int(field.failed.sum())}, lambda r: f"wrote {r['out']}")


def _compare(args) -> int:
    if args.plot:
        check_output_path(args.plot)
    field = _read_fields(args)
    fe = _read_fe(Path(args.fe))
    ox, oy = _numbers(args.origin_mm, 2, "--origin-mm")
    frame = ImageFrame(origin_m=(ox * 1e-3, oy * 1e-3),
                       rotation_rad=math.radians(args.rotation_deg), flip_y=not args.no_flip_y)
    quantities = tuple(q for q in ("exx", "eyy", "exy") if q in fe.values)
    if args.quantity not in quantities:
        raise InputError(f"FE field has no '{args.quantity}' (has {', '.join(fe.values)})",
                         path=args.fe)
    comparison = compare_with_fe(field, fe, frame, quantities)
    sensors = fe.sensors_m if args.sensors is None else [
        tuple(v * 1e-3 for v in _numbers(t, 2, "--sensors")) for t in args.sensors.split(";")]
    if not sensors:
        raise InputError("the FE field names no sensor points: give --sensors X,Y;...", path=args.fe)
    readings = sensor_readings(comparison, sensors, args.quantity, args.sensor_radius_mm * 1e-3)
    result = {"summary": comparison.summary, "sensors": readings, "quantity": args.quantity,
              "synthetic": field.provenance.synthetic or fe.provenance.synthetic}
    if args.plot:
        result["plot"] = str(plot_comparison(comparison, args.quantity, args.plot))
    return emit(args, result, lambda r: table(
        [[f"{1e3 * x.x_m:g}", f"{1e3 * x.y_m:g}", x.dic, x.fe, x.difference, x.dic_points]
         for x in readings], ["x (mm)", "y (mm)", f"DIC {args.quantity}", f"FE {args.quantity}",
                              "DIC - FE", "DIC points"])
        + "\n" + "\n".join(f"{q}: mean DIC - FE {v['mean_difference']:.4g}, rms "
                            f"{v['rms_difference']:.4g} over {v['points']} points"
                            for q, v in r["summary"].items()))


def _read_fields(args):
    """The FIELDS.csv / export of ``args.fields``, with ``--scale`` applied when given."""
    field = read_dic_export(args.fields)
    scale = _scale_m(args)
    return field if scale is None else field.with_scale(scale)


def _read_fe(path: Path):
    text = read_text(path, "JSON file", "FE field file not found")
    try:
        data = json.loads(text)
        return FESurfaceField.from_dict(data)
    except json.JSONDecodeError as exc:
        raise InputError(f"not JSON ({exc})", path=path) from None
    except (TypeError, KeyError, AttributeError, ValueError):
        raise InputError("not an FE surface field (expected keys x_m, y_m, values)",
                         path=path) from None


def _synth(args) -> int:
    check_output_path(args.out, folder=True)
    width, height = _numbers(args.size, 2, "--size", int)
    if min(width, height) < 64 or max(width, height) > 8192:
        raise InputError(f"--size {args.size}: each side must be 64..8192 px")
    if args.frames < 2:
        raise InputError(f"--frames must be >= 2, got {args.frames}")
    if not args.noise >= 0 or args.seed < 0:
        raise InputError(f"--noise (grey levels) and --seed must be >= 0, got {args.noise:g} and "
                         f"{args.seed}")
    translate = _numbers(args.translate, 2, "--translate")
    if args.length_per_px is not None:
        parse_quantity(args.length_per_px, "length")   # a unit is required, checked here
    ux, uy, vx, vy = _numbers(args.gradient, 4, "--gradient")
    pattern = SpecklePattern(width, height, seed=args.seed)
    out = Path(args.out)
    names, motion = [], None
    for k in range(args.frames):
        f = k / (args.frames - 1)
        motion = AffineMotion(translation_px=(f * translate[0], f * translate[1]),
                              gradient=((f * ux, f * uy), (f * vx, f * vy)),
                              centre_px=((width - 1) / 2, (height - 1) / 2))
        name = ("ref.png", "def.png")[k] if args.frames == 2 else f"frame_{k:03d}.png"
        write_image(out / name, pattern.render(None if k == 0 else motion, args.noise,
                                               noise_seed=args.seed + 1 + k))
        names.append(name)
    write_fields_csv(field_from_truth(motion, width, height), out / "truth.csv")
    meta = {"dataset": {"title": f"Synthetic speckle {width}x{height}, {args.frames} frames",
                        "synthetic": True, "format": "dic-export",
                        "source": "generated by `workbench dic synth` (analytic Gaussian dots "
                                  "at inverse-mapped coordinates, seeded noise, 8-bit)",
                        "date": datetime.date.today().isoformat()},
            "test": {"translation_px": translate, "gradient": [ux, uy, vx, vy],
                     "noise_sd_grey": args.noise, "seed": args.seed,
                     **({"length_per_px": args.length_per_px} if args.length_per_px else {})},
            "files": [{"path": "truth.csv", "frame": names[-1]}],
            "images": [{"path": n, "sha256": sha256_file(out / n)} for n in names]}
    write_dataset_toml(out, meta)
    exx, eyy, exy = motion.green_lagrange()
    result = {"out": str(out), "images": names, "truth": str(out / "truth.csv"),
              "final_green_lagrange": {"exx": exx, "eyy": eyy, "exy": exy}, "synthetic": True}
    return emit(args, result, lambda r: f"wrote {len(names)} synthetic images and truth.csv to "
                                        f"{r['out']} (final Exx {exx:.6g}, Eyy {eyy:.6g}, "
                                        f"Exy {exy:.6g})")


def _status_text(counts: dict) -> str:
    return ", ".join(f"{v} {k}" for k, v in counts.items())


def _fmt(v) -> str:
    return "n/a" if v is None else f"{v:.6g}"
