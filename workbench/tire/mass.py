"""Tire mass from region volumes and densities (section 4.5.1, table 4.5).

Each region's volume is its section cells revolved a full turn (exact for the bilinear cells:
V = 2 pi integral of r dA); its density comes from the region's material card. Cords are
neglected (natural textile, section 4.5.1): the rebar card's density is not used. The check is
against the weighed tire, tire.toml's ``[tire] weighed`` (the Hoosier: 7.03 lbf = 3.19 kg; the
study's model came within 5 %).
"""

from __future__ import annotations

import dataclasses

from ..records import Provenance, Record
from .mesh import SectionMesh, section_mesh
from .model import TireModel


@dataclasses.dataclass(frozen=True)
class TireMass(Record):
    """Mass of the model by region, with the rubber / bead-steel split."""

    mass_kg: float
    parts: dict[str, float]              # region -> kg
    volumes_m3: dict[str, float]         # region -> m^3
    densities_kg_per_m3: dict[str, float]
    rubber_kg: float                     # every region but the bead coil
    bead_steel_kg: float
    weighed_kg: float | None = None      # the weighed tire ([tire] weighed), if given
    provenance: Provenance = dataclasses.field(default_factory=Provenance)

    @property
    def relative_difference(self) -> float | None:
        """(model - weighed) / weighed; None without a weighed tire."""
        return None if self.weighed_kg is None else (self.mass_kg - self.weighed_kg) / self.weighed_kg


def tire_mass(tire: TireModel, mesh: SectionMesh | None = None) -> TireMass:
    """Sum of density (the record's cards) x revolved volume over the regions of the full
    section ``mesh`` (default: the section mesh of the record's [mesh] spec)."""
    if mesh is None:
        mesh = section_mesh(tire.section, tire.mesh_spec)
    vol = mesh.revolved_volumes_m3()
    volumes, parts, dens = {}, {}, {}
    for i, name in enumerate(mesh.region_names):
        volumes[name] = float(vol[mesh.cell_region == i].sum())
        dens[name] = tire.cards[name].density_kg_per_m3
        parts[name] = volumes[name] * dens[name]
    steel = parts.get("bead_coil", 0.0)
    total = float(sum(parts.values()))
    return TireMass(mass_kg=total, parts=parts, volumes_m3=volumes, densities_kg_per_m3=dens,
                    rubber_kg=total - steel, bead_steel_kg=steel, weighed_kg=tire.weighed_mass_kg,
                    provenance=tire.provenance.merged(Provenance(parameters={"cells": mesh.n_cells})))
