"""Reading camera images for DIC: grey levels as float arrays, one-line errors for bad files."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..records import sha256_file, write_atomic
from ..textfile import read_bytes
from ..units import parse_positive
from .compare import ImageFrame
from .subsets import CorrelationSettings

#: image suffixes a sequence folder is read from
IMAGE_SUFFIXES = (".png", ".tif", ".tiff", ".bmp", ".jpg", ".jpeg", ".pgm")


def read_image(path: str | Path) -> np.ndarray:
    """Grey-level image (2-D float64, the file's own grey scale: 0..255 or 0..65535).

    Colour images are converted to grey (ITU-R 601 weights, OpenCV's ``COLOR_BGR2GRAY``).
    """
    import cv2  # heavy (OpenCV): only when images are read or correlated

    path = Path(path)
    raw = read_bytes(path, "image file", "image file not found")
    image = cv2.imdecode(np.frombuffer(raw, np.uint8), cv2.IMREAD_UNCHANGED) if raw else None
    if image is None:
        raise InputError("not a readable image (expected PNG, TIFF, BMP or JPEG)", path=path)
    if image.ndim == 3:
        code = cv2.COLOR_BGRA2GRAY if image.shape[2] == 4 else cv2.COLOR_BGR2GRAY
        image = cv2.cvtColor(image, code)
    if image.ndim != 2 or min(image.shape) < 8:
        raise InputError(f"image of shape {image.shape} is not a 2-D picture", path=path)
    return image.astype(np.float64)


def read_mask(path: str | Path, shape: tuple[int, int]) -> np.ndarray:
    """A mask image (non-zero = specimen) of the given (rows, cols) shape, as bool."""
    mask = read_image(path) > 0
    if mask.shape != tuple(shape):
        raise InputError(f"mask is {mask.shape[1]}x{mask.shape[0]}, images are "
                         f"{shape[1]}x{shape[0]}", path=path)
    return mask


def sequence_files(folder: str | Path) -> list[Path]:
    """Image files of a folder in name order (the first is the reference); at least two."""
    folder = Path(folder)
    if not folder.is_dir():
        raise InputError("not a folder of images", path=folder)
    files = sorted(p for p in folder.iterdir() if p.suffix.lower() in IMAGE_SUFFIXES)
    if len(files) < 2:
        raise InputError(f"needs at least two images ({', '.join(IMAGE_SUFFIXES)}), found "
                         f"{len(files)}", path=folder)
    return files


def write_image(path: str | Path, image: np.ndarray) -> Path:
    """Write an 8-bit grey image (PNG by the suffix), atomically."""
    import cv2  # heavy (OpenCV): only when images are read or correlated

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    ok, data = cv2.imencode(path.suffix or ".png", np.asarray(image, dtype=np.uint8))
    if not ok:
        raise InputError("cannot encode image", path=path)
    return write_atomic(path, data.tobytes())


@dataclasses.dataclass(frozen=True)
class ImagePair:
    """A reference/deformed pair of a DIC dataset with what its ``dataset.toml`` says about it:
    the camera scale, where the FE frame sits in the image, the correlation settings, the
    specimen's coupon model."""

    reference: Path
    deformed: Path
    scale_m_per_px: float
    frame: "ImageFrame"
    settings: "CorrelationSettings"
    strain_window: int
    coupon: str


def dataset_pair(ds) -> ImagePair:
    """The image pair of a DIC dataset (:class:`~workbench.catalogue.datasets.Dataset`): the first and
    last of its ``[[images]]`` (hashes checked: raw files are never rewritten), ``[test]``
    ``length_per_px`` (with unit), ``origin_mm`` (the FE origin in the image's mm, x right, y
    down), ``rotation_deg``, ``flip_y``, ``[test.dic]`` subset_px / step_px / strain_window,
    ``[specimen] coupon``. Every missing or wrong value is a one-line error naming dataset.toml."""
    toml = Path(ds.root) / "dataset.toml"
    images = ds.extra.get("images")
    if not isinstance(images, list) or len(images) < 2 or not all(
            isinstance(i, dict) and isinstance(i.get("path"), str) and isinstance(i.get("sha256"), str)
            for i in images):
        raise InputError("[[images]] must list at least two images, each with path and sha256",
                         path=toml)
    paths = []
    for entry in (images[0], images[-1]):
        p = Path(ds.root) / entry["path"]
        if not p.is_file():
            raise InputError(f"image '{entry['path']}' listed in [[images]] is missing", path=toml)
        if sha256_file(p) != entry["sha256"]:
            raise InputError("sha256 differs from dataset.toml [[images]] (raw files are never "
                             "rewritten)", path=p)
        paths.append(p)
    test, dic = ds.test, ds.test.get("dic", {})

    def number(table, key, where, default=None, kind=float):
        v = table.get(key, default)
        if v is None or isinstance(v, bool) or not isinstance(v, (int, float)) \
                or not math.isfinite(v) or (kind is int and v != int(v)):
            raise InputError(f"[{where}] {key} must be a{'n integer' if kind is int else ' number'}"
                             f", found {v!r}", path=toml)
        return kind(v)

    origin = test.get("origin_mm")
    if not (isinstance(origin, list) and len(origin) == 2 and all(
            isinstance(o, (int, float)) and not isinstance(o, bool) and math.isfinite(o)
            for o in origin)):
        raise InputError("[test] origin_mm must be [x, y] (mm in the image, y down)", path=toml)
    flip = test.get("flip_y", True)
    if not isinstance(flip, bool):
        raise InputError(f"[test] flip_y must be true or false, found {flip!r}", path=toml)
    coupon = ds.specimen.get("coupon")
    if not isinstance(coupon, str):
        raise InputError("[specimen] coupon must name the coupon model (e.g. \"planar\")", path=toml)
    try:
        scale = parse_positive(str(test.get("length_per_px", "")), "length", "[test] length_per_px")
        settings = CorrelationSettings(subset_px=number(dic, "subset_px", "test.dic", 31, int),
                                       step_px=number(dic, "step_px", "test.dic", 8, int))
    except InputError as exc:
        raise InputError(exc.message, path=toml) from None
    frame = ImageFrame(origin_m=(origin[0] * 1e-3, origin[1] * 1e-3),
                       rotation_rad=math.radians(number(test, "rotation_deg", "test", 0.0)),
                       flip_y=flip)
    window = number(dic, "strain_window", "test.dic", 15, int)
    if window < 3 or window % 2 == 0:
        raise InputError(f"[test.dic] strain_window must be an odd number >= 3, found {window}",
                         path=toml)
    return ImagePair(paths[0], paths[1], scale, frame, settings, window, coupon)
