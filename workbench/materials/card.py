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

Parameter sets: a hyperelastic model's names (``C10``, ``mu1`` ...); ``linear_elastic``: ``E``,
``nu``; ``rebar``: ``E`` (cord modulus), ``area_m2`` (cord cross-section), ``spacing_m``.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..tomlfile import read_toml
from ..records import Provenance, Record, write_atomic
from .hyperelastic import get_model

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
        else:
            object.__setattr__(self, "model", get_model(self.model).name)
            get_model(self.model).check(self.parameters)
        if len(self.prony_g) != len(self.prony_tau_s):
            raise InputError(f"material {self.name}: Prony g and tau have different lengths")

    @property
    def is_hyperelastic(self) -> bool:
        return self.model not in LINEAR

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


def read_card(path: str | Path) -> MaterialCard:
    path = Path(path)
    data = read_toml(path, "material card not found")
    head = data.get("material")
    if not head or "model" not in head or "name" not in head:
        raise InputError("[material] needs 'name' and 'model'", path=path)
    params = data.get("parameters", {})
    bad = [k for k, v in params.items() if not isinstance(v, (int, float)) or not np.isfinite(v)]
    if bad:
        raise InputError(f"[parameters] {', '.join(bad)} must be finite numbers in SI", path=path)
    visco = data.get("viscoelastic", {})
    try:
        return MaterialCard(
            name=head["name"], model=head["model"], parameters={k: float(v) for k, v in params.items()},
            density_kg_per_m3=float(head.get("density_kg_per_m3", 0.0)),
            bulk_to_shear=float(head.get("bulk_to_shear", 1000.0)),
            prony_g=tuple(visco.get("g", ())), prony_tau_s=tuple(visco.get("tau_s", ())),
            provenance=Provenance.from_dict(data["provenance"]) if "provenance" in data else Provenance())
    except InputError as exc:
        raise InputError(exc.message, path=path) from None


def card_toml(card: MaterialCard) -> str:
    import tomli_w

    data = {"material": {"name": card.name, "model": card.model,
                         "density_kg_per_m3": card.density_kg_per_m3,
                         "bulk_to_shear": card.bulk_to_shear},
            "parameters": dict(card.parameters)}
    if card.prony_g:
        data["viscoelastic"] = {"g": list(card.prony_g), "tau_s": list(card.prony_tau_s)}
    data["provenance"] = card.provenance.to_dict()
    return tomli_w.dumps(data)


def write_card(card: MaterialCard, path: str | Path) -> Path:
    return write_atomic(path, card_toml(card))
