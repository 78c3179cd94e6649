"""Material cards: the TOML files the FE layer reads.

    [material]
    name = "hoosier_tread"
    model = "yeoh"                  # a hyperelastic model of workbench.materials.hyperelastic,
                                    # or "linear_elastic", or "rebar" (cords in a rubber layer)
    density_kg_per_m3 = 1122.0
    bulk_to_shear = 1000.0          # K0/G0 for hyperelastic rubber (>= 100, section 4.4.1)
    [parameters]                    # SI: Pa for moduli, m / m^2 for rebar geometry
    C10 = 566000.0
    C20 = -422000.0
    C30 = 229000.0
    [viscoelastic]                  # optional Prony series (table 7.1 form)
    g = [0.322, 0.125, 0.0893]
    tau_s = [1.86e-5, 1.81e-4, 1.6e-3]
    [provenance]                    # what the card was fitted from

A card may also hold a ``[published]`` table: the values its source published, as published
(quantities with their units) and ``source`` naming it, for reports to set beside a fit
(:func:`read_published`); the FE never reads it.

    [published]
    source = "table 4.2"
    spacing = "0.033 in"

A density, when given, must be positive (a rebar card may say 0: the cords' mass is
neglected, section 4.5.1). Parameter sets: a hyperelastic model's names (``C10``, ``mu1``
...); ``linear_elastic``: ``E``, ``nu``; ``rebar``: ``E`` (cord modulus), ``area_m2`` (cord
cross-section), ``spacing_m``.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import tomli_w

from ..errors import InputError
from ..records import Provenance, Record, write_atomic
from ..tomlfile import read_toml, table, value
from ..units import parse_quantity
from .hyperelastic import POLYNOMIAL_TERMS, get_model

LINEAR = {"linear_elastic": ("E", "nu"), "rebar": ("E", "area_m2", "spacing_m")}


@dataclasses.dataclass(frozen=True)
class MaterialCard(Record):
    name: str
    model: str
    parameters: dict[str, float]
    density_kg_per_m3: float = 0.0
    bulk_to_shear: float = 1000.0
    prony_g: tuple[float, ...] = ()
    prony_tau_s: tuple[float, ...] = ()
    provenance: Provenance = dataclasses.field(default_factory=Provenance)

    def __post_init__(self):
        if self.model in LINEAR:
            names = LINEAR[self.model]
            missing = [n for n in names if n not in self.parameters]
            if missing:
                raise InputError(f"material {self.name}: {self.model} needs {', '.join(missing)}")
            _check_linear(self.name, self.model, self.parameters)
        else:
            object.__setattr__(self, "model", get_model(self.model).name)
            get_model(self.model).check(self.parameters)
            if not self.shear_modulus_Pa > 0:
                raise InputError(f"material {self.name}: initial shear modulus "
                                 f"{self.shear_modulus_Pa:g} Pa is not positive (parameters "
                                 f"{self.parameters})")
            if not self.bulk_to_shear >= 100:   # section 4.4.1: nearly incompressible rubber
                raise InputError(f"material {self.name}: bulk_to_shear must be >= 100 (K0/G0 of "
                                 f"a nearly incompressible rubber), found {self.bulk_to_shear:g}")
        if self.density_kg_per_m3 < 0 or not np.isfinite(self.density_kg_per_m3):
            raise InputError(f"material {self.name}: density must be positive, found "
                             f"{self.density_kg_per_m3:g} kg/m^3")
        if len(self.prony_g) != len(self.prony_tau_s):
            raise InputError(f"material {self.name}: Prony g and tau have different lengths")
        if any(not 0 <= g < 1 for g in self.prony_g) or sum(self.prony_g) >= 1:
            raise InputError(f"material {self.name}: Prony g_i must be in [0, 1) with sum < 1")
        if any(not t > 0 for t in self.prony_tau_s):
            raise InputError(f"material {self.name}: Prony tau_i must be positive")

    @property
    def is_hyperelastic(self) -> bool:
        return self.model not in LINEAR

    @property
    def fe_usable(self) -> bool:
        """Whether the FE has a law for this card: linear elastic, rebar and the polynomial
        family (neo-Hookean, Mooney-Rivlin, Yeoh, polynomial2); Ogden, Arruda-Boyce and Gent
        fit tensile data but the FE refuses them."""
        return not self.is_hyperelastic or self.model in POLYNOMIAL_TERMS

    @property
    def shear_modulus_Pa(self) -> float:
        """Initial shear modulus G0 (for linear elastic, E / (2 (1 + nu)))."""
        if self.model == "linear_elastic":
            return self.parameters["E"] / (2 * (1 + self.parameters["nu"]))
        if self.model == "rebar":
            raise InputError(f"material {self.name}: a rebar card has no shear modulus")
        return float(get_model(self.model).shear_modulus(**self.parameters))

    @property
    def bulk_modulus_Pa(self) -> float:
        if self.model == "linear_elastic":
            E, nu = self.parameters["E"], self.parameters["nu"]
            return E / (3 * (1 - 2 * nu))
        return self.bulk_to_shear * self.shear_modulus_Pa


def _check_linear(name: str, model: str, p: dict[str, float]) -> None:
    """Positive moduli and sizes; 0 <= nu < 0.5 (a Poisson ratio of 0.5 or more has no finite
    bulk modulus, eq. K = E / (3 (1 - 2 nu)))."""
    for key in LINEAR[model]:
        if key != "nu" and not p[key] > 0:
            raise InputError(f"material {name}: [parameters] {key} must be positive, found {p[key]:g}")
    if model == "linear_elastic" and not 0 <= p["nu"] < 0.5:
        raise InputError(f"material {name}: [parameters] nu must be in [0, 0.5), found {p['nu']:g}")


def read_card(path: str | Path) -> MaterialCard:
    """Parse a material card (see the module docstring); every missing, mistyped or impossible
    value is a one-line InputError naming the card and the key."""
    path = Path(path)
    data = read_toml(path, "material card not found")
    head = table(data, "material", path, required=True)
    name, model = (value(head, k, str, path, "material") for k in ("name", "model"))
    params = table(data, "parameters", path)
    for k in params:
        value(params, k, float, path, "parameters")
    visco = table(data, "viscoelastic", path)
    prony = {}
    for k in ("g", "tau_s"):
        series = value(visco, k, list, path, "viscoelastic", default=[])
        if not all(isinstance(x, (int, float)) and not isinstance(x, bool) and np.isfinite(x)
                   for x in series):
            raise InputError(f"[viscoelastic] {k} must be an array of finite numbers", path=path)
        prony[k] = tuple(float(x) for x in series)
    try:
        provenance = Provenance.from_dict(table(data, "provenance", path))
    except (TypeError, ValueError, KeyError) as exc:   # a [provenance] table of the wrong shape
        raise InputError(f"[provenance] cannot be read ({exc})", path=path) from None
    try:
        return MaterialCard(
            name=name, model=model, parameters={k: float(v) for k, v in params.items()},
            density_kg_per_m3=value(head, "density_kg_per_m3", float, path, "material",
                                    default=0.0, positive=model != "rebar"),
            bulk_to_shear=value(head, "bulk_to_shear", float, path, "material", default=1000.0),
            prony_g=prony["g"], prony_tau_s=prony["tau_s"],
            provenance=provenance)
    except InputError as exc:
        raise InputError(exc.message, path=path) from None


@dataclasses.dataclass(frozen=True)
class PublishedValues(Record):
    """A card's ``[published]`` table in SI: what ``source`` published, read from ``path``."""

    path: str
    source: str
    values_si: dict[str, float]


def read_published(path: str | Path, dimensions: dict[str, str]) -> PublishedValues:
    """The ``[published]`` table of a card: each key of ``dimensions`` a quantity of that
    dimension (``spacing = "0.033 in"``, converted to SI), and its ``source``; a missing table,
    key or unit is a one-line InputError naming the card and the key."""
    path = Path(path)
    published = table(read_toml(path, "material card not found"), "published", path, required=True)
    values = {}
    for key, dimension in dimensions.items():
        raw = value(published, key, str, path, "published")
        try:
            values[key] = parse_quantity(raw, dimension)
        except InputError as exc:
            raise InputError(f"[published] {key}: {exc.message}", path=path) from None
    return PublishedValues(str(path), value(published, "source", str, path, "published"), values)


def card_toml(card: MaterialCard) -> str:
    data = {"material": {"name": card.name, "model": card.model,
                         "density_kg_per_m3": card.density_kg_per_m3,
                         "bulk_to_shear": card.bulk_to_shear,
                         # informative only (read_card derives it from the model)
                         "fe_usable": card.fe_usable},
            "parameters": dict(card.parameters)}
    if card.prony_g:
        data["viscoelastic"] = {"g": list(card.prony_g), "tau_s": list(card.prony_tau_s)}
    data["provenance"] = card.provenance.to_dict()
    return tomli_w.dumps(data)


def write_card(card: MaterialCard, path: str | Path) -> Path:
    return write_atomic(path, card_toml(card))
