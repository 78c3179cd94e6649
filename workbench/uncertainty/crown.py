"""The crown study (issue 15): the generated crown against the slick alternative, both on the
tire's own parameters, through the static load-deflection test (section 5.2.2).

The generated profile's tread is rounded (its outer surface drops 14 mm from the centre to the
tread edge), a slick's is nearly flat (``[thickness] crown_drop``, 3 mm). For each crown the
virtual test to the maximum load gives, at each output load W: the deflection, the footprint's
half width and half length, the centre and shoulder contact pressures
(:class:`workbench.tire.footprint.Footprint`) and the share of the load the air carries through
the footprint, p A / W (the study: the structure carries 10-15 %, section 7.0.2); and over the
whole path the spring rate over table 5.2's fixed range (50 lbf to the maximum, the same range
for both, so the change between the crowns compares like with like), the slopes of each 50 lbf
interval, and the fig. 5.5 test: whether the automatic linear-region search
(``workbench.metrics.spring_rate``) finds a straight upper range, and which. That search
needs six points in its range: the path runs on past the rate's range (to ``path_to_N``,
400 lbf by default; a hyperelastic static path, so the points up to the range are the same).
The footprint's extent is resolved inside the elements (:func:`workbench.tire.footprint.
footprint_extent`), but the FE contact edge itself stays near a node: on the sweep mesh's 5 deg
ring (20 mm) the half length moves in near-element steps, so the area and p A / W are coarse
where the footprint is short (p A / W = 1.34 for the slick at 50 lbf, 0.85-0.96 for the
generated crown over 100-250 lbf).
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from ..errors import InputError
from ..metrics.spring_rate import spring_rate
from ..parallel import executor as make_executor
from ..records import Record, to_plain
from ..tire.deflect import LOAD_STEP_N, deflect_case, fixed_range_spring_rate, regression_range_N
from ..tire.mass import tire_mass
from ..tire.model import TireModel
from ..units import parse_quantity
from .tire import with_crown


@dataclasses.dataclass(frozen=True)
class CrownCase(Record):
    """One crown's load-deflection path and footprint (module docstring; SI)."""

    crown: str
    tread_drop_m: float               # the unloaded outer surface's drop at the tread edge
    mass_kg: float
    load_N: np.ndarray
    deflection_m: np.ndarray
    half_width_m: np.ndarray
    half_length_m: np.ndarray
    centre_pressure_Pa: np.ndarray
    shoulder_pressure_Pa: np.ndarray
    air_share: np.ndarray             # p A / W
    spring_rate_N_per_m: float        # over the fixed range
    interval_slopes_N_per_m: np.ndarray
    linear_region_N: tuple[float, float] | None    # the fig. 5.5 test's range, None: not found
    linear_rate_N_per_m: float | None


@dataclasses.dataclass(frozen=True)
class CrownStudy(Record):
    pressure_Pa: float
    max_load_N: float
    range_N: tuple[float, float]
    cases: tuple[CrownCase, ...]
    wall_s: float

    def spring_rate_change(self) -> float:
        """(k_slick - k_generated) / k_generated over the fixed range."""
        k = {c.crown: c.spring_rate_N_per_m for c in self.cases}
        return k["slick"] / k["generated"] - 1.0

    def summary(self) -> dict:
        """The JSON of ``workbench tire crown-study`` (SI; NaN as null)."""
        return to_plain({"pressure_Pa": self.pressure_Pa, "max_load_N": self.max_load_N,
                         "spring_rate_range_N": self.range_N,
                         "spring_rate_change": self.spring_rate_change(),
                         "cases": [c.to_dict() for c in self.cases], "wall_s": self.wall_s})


def tread_drop_m(section) -> float:
    """The drop of the section's outer surface from the centre to half the tread width."""
    outer = section.profile.outer.polyline(200)
    crown = outer[: int(np.argmax(outer[:, 1])) + 1]
    return float(outer[0, 0] - np.interp(section.estimates.tread_width_m / 2, crown[:, 1],
                                         crown[:, 0]))


#: where the crown study's paths end by default: past table 5.2's 250 lbf so the fig. 5.5 test
#: has points enough (benchmarks/tire_spring_rate.py: to 400 lbf the flatter crown's linear
#: region is 150-400 lbf)
PATH_TO_N = parse_quantity("400 lbf", "force")


def crown_case(tire: TireModel, crown: str, pressure_Pa: float, rate_to_N: float,
               path_to_N: float | None = None, mesh_overrides: dict | None = None) -> CrownCase:
    """The virtual load-deflection test of ``tire`` with ``crown`` to ``path_to_N``, its spring
    rate over table 5.2's range to ``rate_to_N`` (module docstring)."""
    model = with_crown(tire, crown)
    path_to_N = max(path_to_N or rate_to_N, rate_to_N)
    case = deflect_case(model, pressure_Pa, path_to_N, mesh_overrides=mesh_overrides)
    test = case.loading_test()
    fixed = fixed_range_spring_rate(test, rate_to_N)
    try:
        auto = spring_rate(test)
    except InputError:     # the automatic test's "no linear region": its verdict, not an error
        auto = None
    out = case.load_N >= LOAD_STEP_N * 0.99       # the output loads, 50 lbf on
    W, d = case.load_N[out], case.deflection_m[out]
    return CrownCase(
        crown=crown, tread_drop_m=tread_drop_m(model.section), mass_kg=tire_mass(model).mass_kg,
        load_N=W, deflection_m=d, half_width_m=case.footprint_half_width_m[out],
        half_length_m=case.footprint_half_length_m[out],
        centre_pressure_Pa=case.centre_pressure_Pa[out],
        shoulder_pressure_Pa=case.shoulder_pressure_Pa[out],
        air_share=pressure_Pa * case.footprint_area_m2[out] / W,
        spring_rate_N_per_m=fixed.rate_N_per_m, interval_slopes_N_per_m=np.diff(W) / np.diff(d),
        linear_region_N=None if auto is None else tuple(float(v) for v in auto.load_range_N),
        linear_rate_N_per_m=None if auto is None else float(auto.rate_N_per_m))


@dataclasses.dataclass(frozen=True)
class _Case:
    """Picklable: one crown on a worker."""

    tire: TireModel
    pressure_Pa: float
    rate_to_N: float
    path_to_N: float
    mesh_overrides: dict | None

    def __call__(self, crown: str) -> CrownCase:
        return crown_case(self.tire, crown, self.pressure_Pa, self.rate_to_N, self.path_to_N,
                          self.mesh_overrides)


def crown_study(tire: TireModel, pressure_Pa: float, rate_to_N: float, mesh_overrides: dict | None = None,
                executor=None, path_to_N: float = PATH_TO_N) -> CrownStudy:
    """Both crowns (in parallel on ``executor``): paths to ``path_to_N``, spring rates over
    table 5.2's range to ``rate_to_N``."""
    t0 = time.perf_counter()
    ex = executor or make_executor("serial")
    cases = ex.map(_Case(tire, pressure_Pa, rate_to_N, max(path_to_N, rate_to_N), mesh_overrides),
                   ["generated", "slick"], progress="crown study")
    return CrownStudy(float(pressure_Pa), float(max(path_to_N, rate_to_N)),
                      regression_range_N(rate_to_N), tuple(cases), time.perf_counter() - t0)
