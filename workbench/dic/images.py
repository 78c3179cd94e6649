"""Reading camera images for DIC: grey levels as float arrays, one-line errors for bad files."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import InputError
from ..io.text import read_bytes
from ..records import write_atomic

#: image suffixes a sequence folder is read from
IMAGE_SUFFIXES = (".png", ".tif", ".tiff", ".bmp", ".jpg", ".jpeg", ".pgm")


def read_image(path: str | Path) -> np.ndarray:
    """Grey-level image (2-D float64, the file's own grey scale: 0..255 or 0..65535).

    Colour images are converted to grey (ITU-R 601 weights, OpenCV's ``COLOR_BGR2GRAY``).
    """
    import cv2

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
    import cv2

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    ok, data = cv2.imencode(path.suffix or ".png", np.asarray(image, dtype=np.uint8))
    if not ok:
        raise InputError("cannot encode image", path=path)
    return write_atomic(path, data.tobytes())
