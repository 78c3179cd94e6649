"""The tire's nominal dimensions as a vehicle model states them (a .tir file's [DIMENSION]): section
width, aspect ratio, rim radius and rim width, from the ``[dimensions]`` table of ``tire.toml``.

WIDTH = section_width, ASPECT_RATIO = (overall_diameter - rim_diameter) / 2 / section_width
(section height over width), RIM_RADIUS = rim_diameter / 2, RIM_WIDTH = rim_width.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

from ..errors import InputError
from ..records import Record
from ..tomlfile import read_toml
from ..units import parse_quantity


@dataclasses.dataclass(frozen=True)
class TireDimensions(Record):
    """[DIMENSION] entries from the tire model: section width, aspect ratio (section height /
    width), rim radius (half the rim diameter) and rim width."""

    width_m: float
    aspect_ratio: float
    rim_radius_m: float
    rim_width_m: float


def dimensions_from_toml(data: dict, where: Path) -> TireDimensions:
    """The :class:`TireDimensions` of ``data``, the parsed ``tire.toml`` at ``where`` (module
    docstring)."""
    dims = data.get("dimensions")
    if not isinstance(dims, dict):
        raise InputError("no [dimensions] table", path=where)

    def length(key):
        if key not in dims:
            raise InputError(f"[dimensions] {key} missing", path=where)
        try:
            return parse_quantity(dims[key], "length")
        except InputError as exc:
            raise InputError(f"[dimensions] {key}: {exc.message}", path=where) from None

    od, sw, rd, rw = (length(k) for k in ("overall_diameter", "section_width", "rim_diameter", "rim_width"))
    return TireDimensions(width_m=sw, aspect_ratio=(od - rd) / 2 / sw, rim_radius_m=rd / 2, rim_width_m=rw)


def read_dimensions(model_dir: str | Path) -> TireDimensions:
    """The :class:`TireDimensions` of a tire model folder's ``tire.toml`` (for a stage or
    command without a :class:`~workbench.tire.model.TireModel`: the record has them as
    ``dimensions``)."""
    where = Path(model_dir) / "tire.toml"
    return dimensions_from_toml(read_toml(where, "no tire.toml in the model folder"), where)
