"""Tire-level uncertainty: the declared inputs of a tire model and the perturbed model.

``uncertainty.toml`` beside ``tire.toml`` declares (see the file in fe_models/hoosier_lc0):

* ``[[estimate]]``: one ESTIMATE of tire.toml (``key = "table.key"``) uniform over
  [low, high], with its unit and why;
* ``[measured.cord_modulus]``: the coupon dataset and models whose inverse fit gives the cord
  modulus a Student-t distribution from its interval with specimen scatter,
  t_nu(E_w, se) (:meth:`workbench.coupon.inverse.InverseResult.interval95_Pa`), never the
  residual one;
* ``[measured.rubber]``: the tensile dataset whose Yeoh fit gives the covariance of
  (C10, C20, C30), Sigma_ij = rho_ij se_i se_j. Morris and Sobol need independent inputs, so the
  rubber enters as k independent standard normals z (``rubber_pc1..``) with
  C = C_card + L z, L L^T = Sigma (Cholesky): centred on the model's own card, spread as fitted.

:func:`perturbed` maps a dict of input values to the TireModel the FE run takes: the record's
parsed tire.toml tables (``TireModel.tire_toml``) with the estimates replaced, re-read into the
section, mesh spec and dimensions by the tire package's own readers, and the cards through
``TireModel.with_cards``. :class:`SpringRateEvaluator` is the picklable evaluator of the spring
rate over table 5.2's fixed range (50 lbf to the maximum load,
:func:`workbench.tire.deflect.fixed_range_spring_rate`), the same range for every run so the
band compares like with like.
"""

from __future__ import annotations

import copy
import dataclasses
import time
from pathlib import Path

import numpy as np

from ..catalogue.datasets import tensile_sessions
from ..coupon.inverse import fit_cord_modulus, read_curves, read_models
from ..errors import InputError
from ..materials.cyclic import stable_curves
from ..materials.fit import fit_hyperelastic
from ..records import Record
from ..tire.deflect import deflect_case, fixed_range_spring_rate
from ..tire.dimensions import dimensions_from_toml
from ..tire.mesh import mesh_spec_from_toml
from ..tire.model import TireModel, tire_mesh
from ..tire.section import CROWNS, ESTIMATE_KEYS, crown_of, section_from_toml
from ..tomlfile import read_toml
from ..units import parse_quantity
from .sensitivity import (Band, Sensitivity, UncertainInput, lhs_band, morris, ranked_names,
                          screen_with_sobol, sobol)

FILE = "uncertainty.toml"
CORD_E = "cord_modulus"
RUBBER_PARAMETERS = ("C10", "C20", "C30")


def _dimension(table: str, key: str) -> str:
    for name, k, dim in ESTIMATE_KEYS.values():
        if (name, k) == (table, key):
            return dim
    if (table, key) in (("dimensions", "rim_flange_height"), ("thickness", "crown_drop")):
        return "length"
    raise KeyError(key)


def estimate_inputs(model: TireModel) -> list[UncertainInput]:
    """The ``[[estimate]]`` entries of the model folder's ``uncertainty.toml`` as uniform inputs
    (SI), each range checked to hold the record's own value; an entry with ``crown =
    "generated"`` or ``"slick"`` applies only to a model of that crown (the record's ``[profile]
    crown``, which :func:`with_crown` sets)."""
    where = Path(model.model_dir) / FILE
    data = read_toml(where, f"no {FILE} in the model folder")
    tables = model.tire_toml
    crown = crown_of(tables)
    unknown = sorted(set(data) - {"estimate", "measured"})
    if unknown:
        raise InputError(f"unknown key(s) {', '.join(unknown)}: expected [[estimate]] entries "
                         "and [measured.*] tables", path=where)
    out = []
    for i, e in enumerate(data.get("estimate", [])):
        what = f"[[estimate]] entry {i + 1}"
        missing = [k for k in ("key", "low", "high", "why") if k not in e]
        if missing:
            raise InputError(f"{what} lacks {', '.join(missing)}", path=where)
        applies = e.get("crown", crown)
        if applies not in CROWNS:
            raise InputError(f"{what}: crown = '{applies}', expected one of {', '.join(CROWNS)}",
                             path=where)
        if applies != crown:
            continue
        table, _, key = str(e["key"]).partition(".")
        if key not in tables.get(table, {}):
            raise InputError(f"{what}: key '{e['key']}' is not in tire.toml", path=where)
        try:
            dim = _dimension(table, key)
        except KeyError:
            raise InputError(f"{what}: '{e['key']}' is not a tire.toml estimate the model reads",
                             path=where) from None
        unit = "1" if dim == "dimensionless" else {"length": "m", "angle": "rad"}[dim]
        lo, hi = (parse_quantity(e[k], dim, default_unit="1" if dim == "dimensionless" else None)
                  for k in ("low", "high"))
        nominal = parse_quantity(tables[table][key], dim,
                                 default_unit="1" if dim == "dimensionless" else None)
        if not lo <= nominal <= hi:
            raise InputError(f"{what}: range [{e['low']}, {e['high']}] does not hold the "
                             f"model's {tables[table][key]}", path=where)
        out.append(UncertainInput(str(e["key"]), "uniform", (lo, hi), unit, str(e["why"]),
                                  key=str(e["key"])))
    return out


def measured_sources(model_dir: str | Path) -> dict[str, dict[str, Path]]:
    """The ``[measured.*]`` tables with their paths resolved against the model folder."""
    where = Path(model_dir) / FILE
    data = read_toml(where, f"no {FILE} in the model folder")
    return {name: {k: (Path(model_dir) / v).resolve() for k, v in table.items()}
            for name, table in data.get("measured", {}).items()}


def cord_modulus_input(fit) -> UncertainInput:
    """t_nu(E_w, se) of an InverseResult's interval with specimen scatter."""
    if not (np.isfinite(fit.specimen_stderr_Pa) and fit.specimen_dof > 0):
        raise InputError("the coupon fit has no specimen-scatter interval (a coupon type with "
                         "fewer than two specimens): the cord modulus has no honest spread")
    lo, hi = fit.interval95_Pa()
    return UncertainInput(CORD_E, "student_t",
                          (fit.specimen_modulus_Pa, fit.specimen_stderr_Pa, fit.specimen_dof),
                          "Pa", f"coupon inverse fit, 95 % with specimen scatter "
                                f"{lo / 1e6:.0f}-{hi / 1e6:.0f} MPa", key="cord.E")


def rubber_inputs(fit) -> tuple[list[UncertainInput], np.ndarray]:
    """Independent standard normals ``rubber_pc1..`` and the Cholesky factor L of the Yeoh
    fit's covariance (module docstring)."""
    se = np.array([fit.parameters[p].stderr or np.nan for p in RUBBER_PARAMETERS])
    if not np.all(np.isfinite(se)):
        raise InputError(f"the {fit.model} fit has no standard errors for "
                         f"{', '.join(RUBBER_PARAMETERS)}")
    rho = np.eye(len(se))
    for i, a in enumerate(RUBBER_PARAMETERS):
        for j, b in enumerate(RUBBER_PARAMETERS):
            if i != j:
                rho[i, j] = fit.correlations.get(f"{a}:{b}", fit.correlations.get(f"{b}:{a}", 0.0))
    L = np.linalg.cholesky(rho * np.outer(se, se))
    spread = ", ".join(f"{p} {s:.3g} Pa" for p, s in zip(RUBBER_PARAMETERS, se))
    inputs = [UncertainInput(f"rubber_pc{k + 1}", "normal", (0.0, 1.0), "1",
                             f"{fit.model} fit covariance (se {spread})",
                             key="rubber." + ",".join(RUBBER_PARAMETERS))
              for k in range(len(se))]
    return inputs, L


def _rebuilt(tire: TireModel, edit) -> TireModel:
    """The TireModel with its section, mesh spec and dimensions re-read from its parsed
    tire.toml tables after ``edit(data)`` (a copy: the record keeps its own)."""
    data = copy.deepcopy(tire.tire_toml)
    edit(data)
    where = Path(tire.model_dir) / "tire.toml"
    return dataclasses.replace(tire, section=section_from_toml(data, tire.model_dir),
                               mesh_spec=mesh_spec_from_toml(data, where),
                               dimensions=dimensions_from_toml(data, where), tire_toml=data)


def with_crown(tire: TireModel, crown: str) -> TireModel:
    """The TireModel with ``[profile] crown`` set to ``crown`` (tire.toml's other values kept)."""
    return _rebuilt(tire, lambda data: data.setdefault("profile", {}).update(crown=crown))


def perturbed(tire: TireModel, values: dict, rubber_factor: np.ndarray | None = None) -> TireModel:
    """The TireModel with ``values`` (input name -> SI value, names as :func:`estimate_inputs`,
    :func:`cord_modulus_input`, :func:`rubber_inputs` give them) applied."""
    estimates = {name: v for name, v in values.items() if "." in name}

    def edit(data):
        for name, v in estimates.items():
            table, _, key = name.partition(".")
            if key not in data.get(table, {}):
                raise InputError(f"'{name}' is not in tire.toml",
                                 path=Path(tire.model_dir) / "tire.toml")
            dim = _dimension(table, key)
            data[table][key] = float(v) if dim == "dimensionless" else \
                f"{float(v)!r} {'m' if dim == 'length' else 'rad'}"

    out = _rebuilt(tire, edit) if estimates else tire
    if CORD_E in values:
        params = dict(tire.cord_card.parameters, E=float(values[CORD_E]))
        card = dataclasses.replace(tire.cord_card, parameters=params)
        out = out.with_cards(cord=card)
    z = [values[k] for k in sorted(v for v in values if v.startswith("rubber_pc"))]
    if z:
        if rubber_factor is None:
            raise InputError("rubber components given without the fit's Cholesky factor")
        rubber = next(c for c in tire.cards.values() if c.is_hyperelastic)
        shift = rubber_factor @ np.asarray(z, float)
        params = dict(rubber.parameters)
        for p, dp in zip(RUBBER_PARAMETERS, shift):
            params[p] = params[p] + float(dp)
        out = out.with_cards(rubber=dataclasses.replace(rubber, parameters=params))
    return out


@dataclasses.dataclass(frozen=True)
class SpringRateEvaluator:
    """f(values) = the spring rate (N/m) of the perturbed tire at ``pressure_Pa`` over table
    5.2's fixed range to ``max_load_N`` (picklable: goes to worker processes as is)."""

    tire: TireModel
    pressure_Pa: float
    max_load_N: float
    mesh_overrides: dict | None = None
    rubber_factor: np.ndarray | None = None
    engine: str = "kernel"

    def __call__(self, values: dict) -> float:
        model = perturbed(self.tire, values, self.rubber_factor)
        case = deflect_case(model, self.pressure_Pa, self.max_load_N,
                            mesh_overrides=self.mesh_overrides, progress=False, engine=self.engine)
        return fixed_range_spring_rate(case.loading_test(), self.max_load_N).rate_N_per_m


OUTPUTS = {"spring_rate": ("N/m", SpringRateEvaluator)}


@dataclasses.dataclass(frozen=True)
class SectionBuilds:
    """The joint constraint of a tire's inputs: the perturbed tire's section mesh builds, i.e.
    its profile exists and every band fits in its wall (TireSection.band_distances: the carcass,
    turn-up and bead cover thinner than the wall near the bead). The Hoosier's declared box
    passes it everywhere tried (every range end, 30 random corners); a box reaching thinner walls
    does not. A check costs about a second (the profile fit), an FE run a minute. Picklable, like
    :class:`SpringRateEvaluator`."""

    tire: TireModel
    mesh_overrides: dict | None = None
    rubber_factor: np.ndarray | None = None

    def __call__(self, values: dict) -> bool:
        try:
            tire_mesh(perturbed(self.tire, values, self.rubber_factor), "wedge", self.mesh_overrides)
        except InputError:
            return False
        return True

#: a coarse 3D mesh for checking the plumbing with real FE runs (about 75 s a spring rate to
#: 150 lbf on a loaded 2-core machine; 80.8 N/mm at 10 psi): not for results
COARSE_MESH = {"contact_half_angle_rad": float(np.radians(30.0)),
               "contact_element_angle_rad": float(np.radians(10.0)),
               "coarse_element_angle_rad": float(np.radians(60.0)),
               "columns": {"tread": 6, "sidewall_top": 3, "sidewall_middle": 2, "sidewall_root": 2,
                           "bead": 1}}


def measured_inputs(model_dir: str | Path, progress: bool = False, given: dict | None = None):
    """The measured inputs ``uncertainty.toml`` declares, from their fits: (inputs, the rubber
    Cholesky factor or None, the fits by name). A fit in ``given`` (by name: ``cord_modulus``
    an InverseResult, ``rubber`` a Yeoh HyperelasticFit; the workflow passes its own stages')
    is used as it is; the others run here: the coupon inverse fit (a few minutes) and the Yeoh
    fit (seconds)."""
    sources = measured_sources(model_dir)
    inputs, factor, fits = [], None, dict(given or {})
    if CORD_E in sources:
        src = sources[CORD_E]
        if fits.get(CORD_E) is None:
            fits[CORD_E] = fit_cord_modulus(read_models(src["models"]),
                                            read_curves(src["coupons"]), progress=progress)
        inputs.append(cord_modulus_input(fits[CORD_E]))
    if "rubber" in sources:
        if fits.get("rubber") is None:
            curves = [c for c in stable_curves(tensile_sessions(sources["rubber"]["tensile"], mode="uniaxial"))
                      if c.stretch.max() > 1.3]      # the rubber stage's large-strain sessions
            if not curves:
                raise InputError("no tensile session reaches 30 % strain for the Yeoh fit",
                                 path=sources["rubber"]["tensile"])
            fits["rubber"] = fit_hyperelastic("yeoh", curves, error="relative")
        pcs, factor = rubber_inputs(fits["rubber"])
        inputs.extend(pcs)
    return inputs, factor, fits


@dataclasses.dataclass(frozen=True)
class TireSensitivity(Record):
    """A tire output's Morris screen over every declared input, its Latin-hypercube band and
    (optionally) Sobol indices of the top inputs."""

    output: str
    unit: str
    inputs: tuple[UncertainInput, ...]
    screen: Sensitivity       # Morris, with Sobol columns where computed
    band: Band
    nominal: float            # the output of the model as defined (no input perturbed)
    wall_s: float

    def summary(self) -> dict:
        """The issue's JSON: output, band, ranking, runs, wall time (SI)."""
        ranking = self.screen.ranking()
        by_name = {i.name: i for i in self.inputs}
        for r in ranking:
            inp = by_name[r["input"]]
            r.update(distribution=inp.distribution, parameters=list(inp.parameters),
                     unit=inp.unit, source=inp.source)
        return {"output": self.output, "unit": self.unit, "nominal": self.nominal,
                "band": {"p05": self.band.p05, "p50": self.band.p50, "p95": self.band.p95,
                         "runs": self.band.runs, "rejected": self.band.rejected},
                "rejected_trajectories": self.screen.rejected,
                "ranking": ranking, "runs": self.screen.runs + self.band.runs + 1,
                "wall_s": self.wall_s}


def tire_sensitivity(fn, inputs: list[UncertainInput], output: str, unit: str,
                     trajectories: int = 4, band_runs: int = 32, sobol_top: int = 0,
                     sobol_base: int = 8, seed: int = 0, executor=None,
                     feasible=None) -> TireSensitivity:
    """Morris over all ``inputs`` (r (k + 1) runs), the nominal run (the model as it is
    defined: ``fn({})``), an LHS band over all
    inputs (``band_runs``), and with ``sobol_top`` > 0 Sobol indices of the top inputs by mu*
    (the rest at their medians; ``sobol_base`` (m + 2) runs); ``feasible`` the inputs' joint
    constraint (e.g. :class:`SectionBuilds`), applied by rejection (workbench.uncertainty.
    sensitivity)."""
    t0 = time.perf_counter()
    screen = morris(fn, inputs, trajectories=trajectories, seed=seed, executor=executor,
                    output=output, unit=unit, feasible=feasible)
    medians = {i.name: float(i.value(0.5)) for i in inputs}
    nominal = float(fn({}))
    band = lhs_band(fn, inputs, n=band_runs, seed=seed, executor=executor, output=output,
                    unit=unit, feasible=feasible)
    if sobol_top > 0:
        top = set(ranked_names(screen, sobol_top))
        sub = [i for i in inputs if i.name in top]
        screen = screen_with_sobol(screen, sobol(fn, sub, base_samples=sobol_base, seed=seed,
                                                 executor=executor, output=output, unit=unit,
                                                 feasible=feasible,
                                                 fixed={k: v for k, v in medians.items() if k not in top}))
    return TireSensitivity(output, unit, tuple(inputs), screen, band, nominal,
                           time.perf_counter() - t0)
