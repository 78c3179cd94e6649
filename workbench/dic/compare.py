"""DIC against FE: an FE surface field on the DIC points, difference maps, sensor points.

The FE layer hands over an :class:`FESurfaceField`: in-plane coordinates of surface points of
the model (m, FE frame) and named values there. The DIC field is placed in the FE frame by an
:class:`ImageFrame` (origin, rotation, and the flip of the image's downward y axis), its strain
tensor rotated with it (``E' = Q E Q^T``), and the FE values are interpolated linearly on the
Delaunay triangulation of the FE points onto the DIC points (NaN outside the FE surface's
convex hull).
Differences are DIC minus FE. The study compares the tensile strain at three "sensor points" on
the specimen axis (table 4.3: x = -15, 0, +15 mm from the centre of the gauge section).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..errors import InputError
from ..io.dicexport import DICField
from ..records import Provenance, Record

#: sensor points of table 4.3 (m, FE frame: x along the specimen axis, origin at the centre)

#: quantities an FE surface field may carry (strains Green-Lagrange, FE axes)
FE_QUANTITIES = ("exx", "eyy", "exy", "u_m", "v_m")


@dataclasses.dataclass(frozen=True)
class FESurfaceField(Record):
    """FE result values at points of a specimen surface, in the plane the camera sees.

    ``x_m``, ``y_m``: coordinates of surface nodes or integration points (FE frame, m);
    ``values``: quantity -> array at those points, names from :data:`FE_QUANTITIES`
    (``exx, eyy, exy`` Green-Lagrange tensor components along the FE x, y axes; ``u_m, v_m``
    in-plane displacements).
    """

    x_m: np.ndarray
    y_m: np.ndarray
    values: dict[str, np.ndarray]
    label: str = ""
    sensors_m: tuple[tuple[float, float], ...] = ()   # the model's sensor points (FE frame), e.g. table 4.3's
    provenance: Provenance = dataclasses.field(default_factory=Provenance)

    def __post_init__(self):
        n = len(self.x_m)
        if len(self.y_m) != n:
            raise InputError("FE surface field: x_m and y_m differ in length")
        for name, v in self.values.items():
            if name not in FE_QUANTITIES:
                raise InputError(f"FE surface field: unknown quantity '{name}' "
                                 f"(known: {', '.join(FE_QUANTITIES)})")
            if len(v) != n:
                raise InputError(f"FE surface field: '{name}' has {len(v)} values for {n} points")


@dataclasses.dataclass(frozen=True)
class ImageFrame(Record):
    """Where the DIC's physical coordinates sit in the FE frame.

    ``X_fe = Q (x_dic - origin_m)`` with ``Q = R(rotation_rad) diag(1, -1 if flip_y else 1)``:
    ``origin_m`` is the FE origin in the DIC's metric coordinates (x right, y down in the
    image), ``flip_y`` turns the image's downward y into the FE's upward y.
    """

    origin_m: tuple[float, float] = (0.0, 0.0)
    rotation_rad: float = 0.0
    flip_y: bool = True

    def matrix(self) -> np.ndarray:
        c, s = math.cos(self.rotation_rad), math.sin(self.rotation_rad)
        return np.array([[c, -s], [s, c]]) @ np.diag([1.0, -1.0 if self.flip_y else 1.0])


def dic_in_fe_frame(dic: DICField, frame: ImageFrame) -> dict[str, np.ndarray]:
    """DIC positions, displacements and strains expressed in the FE frame (m, SI)."""
    x, y, u, v = dic.metres()
    q = frame.matrix()
    px, py = x - frame.origin_m[0], y - frame.origin_m[1]
    e = np.array([[dic.exx, dic.exy], [dic.exy, dic.eyy]])           # (2, 2, n)
    e_fe = np.einsum("ik,kln,jl->ijn", q, e, q)
    return {"x_m": q[0, 0] * px + q[0, 1] * py, "y_m": q[1, 0] * px + q[1, 1] * py,
            "u_m": q[0, 0] * u + q[0, 1] * v, "v_m": q[1, 0] * u + q[1, 1] * v,
            "exx": e_fe[0, 0], "eyy": e_fe[1, 1], "exy": e_fe[0, 1]}


@dataclasses.dataclass(frozen=True)
class FieldComparison(Record):
    """DIC and FE values at the DIC points (FE frame), their differences and summaries.

    ``summary[q]``: ``mean_difference``, ``rms_difference``, ``points`` (where both exist).
    """

    x_m: np.ndarray
    y_m: np.ndarray
    dic: dict[str, np.ndarray]
    fe: dict[str, np.ndarray]
    difference: dict[str, np.ndarray]
    summary: dict[str, dict[str, float]]
    grid_shape: tuple[int, int] | None = None
    provenance: Provenance = dataclasses.field(default_factory=Provenance)


def compare_with_fe(dic: DICField, fe: FESurfaceField, frame: ImageFrame = ImageFrame(),
                    quantities: tuple[str, ...] = ("exx", "eyy", "exy")) -> FieldComparison:
    """Interpolate the FE field onto the DIC points and difference them (DIC - FE)."""
    missing = [q for q in quantities if q not in fe.values]
    if missing:
        raise InputError(f"FE surface field '{fe.label}' lacks {', '.join(missing)}")
    local = dic_in_fe_frame(dic, frame)
    at_dic = interpolate_linear(np.column_stack([fe.x_m, fe.y_m]),
                                np.column_stack([fe.values[q] for q in quantities]),
                                np.column_stack([local["x_m"], local["y_m"]]))
    fe_vals = {q: at_dic[:, i] for i, q in enumerate(quantities)}
    dic_vals = {q: local[q] for q in quantities}
    diff = {q: dic_vals[q] - fe_vals[q] for q in quantities}
    summary = {}
    for q in quantities:
        d = diff[q][np.isfinite(diff[q])]
        summary[q] = {"mean_difference": float(d.mean()) if d.size else float("nan"),
                      "rms_difference": float(np.sqrt((d ** 2).mean())) if d.size else float("nan"),
                      "points": int(d.size)}
    return FieldComparison(x_m=local["x_m"], y_m=local["y_m"], dic=dic_vals, fe=fe_vals,
                        difference=diff, summary=summary, grid_shape=dic.grid_shape,
                        provenance=dic.provenance.merged(fe.provenance))


def interpolate_linear(points: np.ndarray, values: np.ndarray, query: np.ndarray) -> np.ndarray:
    """Piecewise-linear interpolation on the Delaunay triangulation of scattered points.

    ``values`` (n, k) at ``points`` (n, 2) -> (m, k) at ``query`` (m, 2); NaN outside the
    triangulation. Triangles are found by matplotlib's trapezoid map (O(log n) a point; scipy
    1.17's ``Delaunay.find_simplex`` took 30 ms a point here).
    """
    # heavy (about 1 s): only when a figure is drawn
    from matplotlib.tri import LinearTriInterpolator, Triangulation

    tri = Triangulation(points[:, 0], points[:, 1])
    finder = tri.get_trifinder()
    out = np.full((len(query), values.shape[1]), np.nan)
    for k in range(values.shape[1]):
        z = LinearTriInterpolator(tri, values[:, k], trifinder=finder)(query[:, 0], query[:, 1])
        out[:, k] = np.ma.filled(z.astype(float), np.nan)
    return out


@dataclasses.dataclass(frozen=True)
class SensorReading(Record):
    """One quantity at one sensor point: DIC (mean within ``radius_m``) and FE (interpolated)."""

    x_m: float
    y_m: float
    quantity: str
    dic: float
    fe: float
    difference: float
    dic_points: int


def sensor_readings(comparison: FieldComparison, points_m, quantity: str = "exx",
                    radius_m: float = 1.0e-3) -> list[SensorReading]:
    """The study's sensor-point table (table 4.3) for one quantity at ``points_m`` ((x, y) in
    the FE frame, m; the coupon model's sensors: :attr:`FESurfaceField.sensors_m`).

    DIC: mean of the valid DIC points within ``radius_m`` of the sensor; FE: its value
    interpolated at the DIC points, averaged over the same points (so both see the same
    neighbourhood). A sensor with no valid DIC point nearby reads NaN with ``dic_points = 0``.
    """
    if quantity not in comparison.dic:
        raise InputError(f"comparison has no '{quantity}' (has {', '.join(comparison.dic)})")
    out = []
    for x, y in points_m:
        near = np.hypot(comparison.x_m - x, comparison.y_m - y) <= radius_m
        both = near & np.isfinite(comparison.dic[quantity]) & np.isfinite(comparison.fe[quantity])
        d = float(comparison.dic[quantity][both].mean()) if both.any() else float("nan")
        f = float(comparison.fe[quantity][both].mean()) if both.any() else float("nan")
        out.append(SensorReading(x_m=float(x), y_m=float(y), quantity=quantity, dic=d, fe=f,
                                 difference=d - f, dic_points=int(both.sum())))
    return out
