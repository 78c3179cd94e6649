"""The tire model: one record read from ``tire.toml``, and the FE tire built from it.

*Record* (:class:`TireModel`, :func:`read_tire_model`): ``tire.toml`` is read once into the
section (profile, estimates, bands, rebar layers), the mesh spec, the nominal dimensions, the
material card of every region and the carcass cord card (each card file read once), the pinned
cards and the provenance; the record keeps the parsed tables it was built from, so a changed
model (another crown, perturbed estimates: ``workbench.uncertainty.tire``) is rebuilt from them.
Every virtual test (inflate, deflect, roll) takes this record; nothing below it opens the model
folder again.

*Cards and their origin* (:meth:`TireModel.with_cards`, issue 11): the cards of the model file
are the study's published values (tables 4.1, 4.2). A fitted card replaces them by a stated rule:

* rubber: the fitted hyperelastic card (its parameters, density and bulk ratio) becomes the card
  of every region whose model-file card is hyperelastic (tread, sidewall top and middle; the
  linear-elastic root sidewall, bead filler and bead coil keep theirs);
* cord: the fitted cord modulus E replaces the carcass cord card's E; the cord area and spacing
  stay the model's (they are the tire's ply geometry, not a fitted value).

A region (or ``carcass_cord``) named in the ``[pinned]`` table of ``tire.toml`` keeps its file
card whatever is fitted; the table's value says where the card's numbers come from (``tread =
"table 4.1"``). Each region's :class:`CardOrigin` (model file, pinned, or fitted from which
dataset with its digest) goes into the provenance of every result built from the record.

*FE tire* (:func:`build_tire`): the section, wedge or 3D mesh of ``workbench.tire.mesh`` with
one rebar ply per element row (the carcass and turn-up bands get two rows, the inner row hosts
the ply at offset 0.25, the outer the one at 0.75, each with half the band's thickness: the FE
body takes one ply per host region); beads tied to the rigid rim (the ``bead_tie`` nodes, bead
base and flange contact of the 7 in rim the mounted profile is drawn on, held fixed:
:func:`rim_bcs`); inflation as follower pressure on the inner surface (``workbench.fe.pressure``,
:func:`pressure_load`); the wedge made axisymmetric by eliminating its hoop DOFs
(``workbench.fe.axisym``, :func:`ties`); the road as a rigid plane in frictionless penalty
contact with ``tread_surface`` (``workbench.fe.contact``, :func:`road_contact`). The inflated
state is :func:`inflated_path` (step 1 of every virtual test). ``engine`` selects the FE engine
(``"kernel"``, the default, or ``"sfepy"``: SfePy's own terms, the reference; the same model).
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np

from ..errors import InputError, NotBuiltError, SolverError
from ..fe.axisym import wedge_ties
from ..fe.body import Body, RebarPly
from ..fe.contact import PlaneContact, tributary_areas_m2
from ..fe.mesh import HexMesh
from ..fe.model import FEModel
from ..fe.pressure import FollowerPressure
from ..fe.solver import Dirichlet, LoadPath, NewtonOptions
from ..materials.card import MaterialCard, read_card
from ..records import Provenance, Record, sha256_file
from ..units import from_si, parse_positive, parse_quantity, parse_quantity_list
from .dimensions import TireDimensions, dimensions_from_toml
from .mesh import MeshSpec, mesh_spec_from_toml, revolve, ring_angles, section_mesh, wedge_mesh
from .section import BANDS, REGIONS, TireSection, read_tire_toml, section_from_toml

CONTACT_PENALTY_PA_PER_M = 2.0e9          # 35 um penetration at 10 psi
CONTACT_SMOOTHING_M = 1.0e-4              # quadratic onset up to 14.5 psi: fewer Newton flips
CORD = "carcass_cord"                     # the cord card's key in origins and [pinned]
ENGINES = ("kernel", "sfepy")


@dataclasses.dataclass(frozen=True)
class CardOrigin(Record):
    """Where one region's card came from: ``how`` "model file" (the card file tire.toml names),
    "pinned" (that file, pinned in [pinned]: ``source`` says from where), "fitted" (a stage's
    fit: ``source`` the dataset id, ``sha256`` its digest) or "card file" (a card given
    by the user: ``source`` its path); ``rule`` how the card entered the model."""

    how: str
    source: str
    sha256: str
    card: str                       # the card's name
    rule: str = ""

    def describe(self) -> str:
        """One line for reports and text output."""
        what = {"model file": f"model file {self.source}", "pinned": f"pinned: {self.source}",
                "fitted": f"fitted from dataset {self.source}", "card file": f"card file {self.source}"}
        text = f"{self.card} ({what.get(self.how, self.source)}, sha256 {self.sha256[:12]})"
        return text + (f"; {self.rule}" if self.rule else "")


@dataclasses.dataclass(frozen=True)
class StudyTests(Record):
    """The ``[reproduce]`` table of tire.toml: the virtual tests ``workbench reproduce`` runs on
    the model (defaults: the study's, sections 5.1-5.2). ``published_pressures_Pa``: the
    pressures of the second sweep with the model file's (published) cards, run beside the
    fitted-card sweep when fitted cards replaced any (``[]``: none); ``ring``: "sweep" (``SWEEP_MESH`` of
    ``workbench.tire.deflect``) or "model" (the [mesh] table as it is); ``rolling_slip_angles_deg``
    and ``rolling_slip_ratios`` (SAE S_X, eq. 6.3): the sweeps of the rolling stage at each
    flat-track load (defaults: the study's ranges, -12..12 deg and -0.15..0.15, with at least
    five points within the stiffness's window, 2 deg and 0.03, reaching half of it on each side
    of zero: the cubic of ``workbench.metrics.slip.slope_at_zero``)."""

    inflation_pressure_Pa: float = parse_quantity("10 psi", "pressure")
    pressures_Pa: tuple[float, ...] = tuple(parse_quantity_list("8, 10, 12, 14 psi", "pressure"))
    max_load_N: float = parse_quantity("250 lbf", "force")
    published_pressures_Pa: tuple[float, ...] = (parse_quantity("10 psi", "pressure"),)
    ring: str = "sweep"
    rolling_slip_angles_deg: tuple[float, ...] = (-12.0, -8.0, -4.0, -2.0, -1.0, 0.0, 1.0, 2.0, 4.0,
                                                  8.0, 12.0)
    rolling_slip_ratios: tuple[float, ...] = (-0.15, -0.1, -0.05, -0.03, -0.02, -0.01, 0.0, 0.01,
                                              0.02, 0.03, 0.04, 0.05, 0.06, 0.1, 0.15)


#: tire.toml [published]: the study's own results for the tire, shown beside the model's in the
#: report and never used to compute -> their dimension
PUBLISHED_KEYS = {"phb_max_difference": "dimensionless"}


def _weighed_mass_kg(table: dict, where: Path) -> float | None:
    """[tire] weighed: the weighed tire as a mass, or as a weight (lbf, N: over standard
    gravity, as a scale reads it); None when not given."""
    if "weighed" not in table:
        return None
    for dimension in ("mass", "force"):
        try:
            value = parse_positive(table["weighed"], dimension, "[tire] weighed")
        except InputError:
            continue
        return value if dimension == "mass" else from_si(value, "kgf")
    raise InputError(f"[tire] weighed: expected a mass ('3.19 kg') or a weight ('7.03 lbf'), got "
                     f"'{table['weighed']}'", path=where)


def _published(table: dict, where: Path) -> dict[str, float]:
    unknown = sorted(set(table) - set(PUBLISHED_KEYS))
    if unknown:
        raise InputError(f"[published] unknown key(s) {', '.join(unknown)} (known: "
                         f"{', '.join(PUBLISHED_KEYS)})", path=where)
    try:
        return {k: parse_quantity(v, PUBLISHED_KEYS[k], default_unit="1") for k, v in table.items()}
    except InputError as exc:
        raise InputError(f"[published] {exc.message}", path=where) from None


def _study_tests(table: dict, where: Path) -> StudyTests:
    known = {"inflation_pressure", "pressures", "max_load", "published_pressures", "ring",
             "rolling_slip_angles", "rolling_slip_ratios"}
    unknown = sorted(set(table) - known)
    if unknown:
        raise InputError(f"[reproduce] unknown key(s) {', '.join(unknown)} (known: {', '.join(sorted(known))})",
                         path=where)
    values = {}
    try:
        if "inflation_pressure" in table:
            values["inflation_pressure_Pa"] = parse_quantity(table["inflation_pressure"], "pressure")
        for key in ("pressures", "published_pressures"):
            if key in table and not (key == "published_pressures" and table[key] in ("", [])):
                values[f"{key}_Pa"] = tuple(parse_quantity_list(table[key], "pressure"))
            elif key in table:
                values[f"{key}_Pa"] = ()
        if "max_load" in table:
            values["max_load_N"] = parse_quantity(table["max_load"], "force")
        if "rolling_slip_angles" in table:
            values["rolling_slip_angles_deg"] = tuple(
                math.degrees(a) for a in parse_quantity_list(table["rolling_slip_angles"], "angle"))
        if "rolling_slip_ratios" in table:
            ratios = table["rolling_slip_ratios"]
            if not (isinstance(ratios, list) and ratios and all(
                    isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                    and abs(v) < 1 for v in ratios)):
                raise InputError(f"rolling_slip_ratios must be a list of numbers in (-1, 1), got "
                                 f"{ratios!r}")
            values["rolling_slip_ratios"] = tuple(float(v) for v in ratios)
    except InputError as exc:
        raise InputError(f"[reproduce] {exc.message}", path=where) from None
    if table.get("ring", "sweep") not in ("sweep", "model"):
        raise InputError(f"[reproduce] ring must be 'sweep' or 'model', got {table['ring']!r}", path=where)
    tests = StudyTests(**values, ring=table.get("ring", "sweep"))
    if min(tests.inflation_pressure_Pa, *tests.pressures_Pa, *tests.published_pressures_Pa, tests.max_load_N) <= 0:
        raise InputError("[reproduce] pressures and the maximum load must be positive", path=where)
    return tests


@dataclasses.dataclass(frozen=True)
class TireModel(Record):
    """A tire model folder read once (module docstring): section, mesh spec, cards, origins."""

    name: str
    model_dir: str
    section: TireSection
    mesh_spec: MeshSpec
    cards: dict[str, MaterialCard]           # region -> matrix material
    cord_card: MaterialCard                  # the carcass plies and turn-ups
    origins: dict[str, CardOrigin]           # region (and CORD) -> origin
    dimensions: TireDimensions               # [DIMENSION] of a .tir
    tire_toml: dict                          # the parsed tire.toml the record was built from
    weighed_mass_kg: float | None = None     # [tire] weighed: the mass check's reference
    published: dict[str, float] = dataclasses.field(default_factory=dict)   # [published], SI
    pinned: dict[str, str] = dataclasses.field(default_factory=dict)
    study_tests: StudyTests = dataclasses.field(default_factory=StudyTests)
    provenance: Provenance = dataclasses.field(default_factory=Provenance)

    @property
    def estimates(self):
        return self.section.estimates

    def card_summary(self) -> dict:
        """Per region (and the cord): card name, model, parameters and origin (plain values)."""
        cards = dict(self.cards, **{CORD: self.cord_card})
        return {k: {"card": c.name, "model": c.model, "parameters": dict(c.parameters),
                    "density_kg_per_m3": c.density_kg_per_m3,
                    **({"bulk_to_shear": c.bulk_to_shear} if c.is_hyperelastic else {}),
                    "origin": self.origins[k].to_dict()} for k, c in cards.items()}

    def with_cards(self, rubber: MaterialCard | None = None, rubber_origin: CardOrigin | None = None,
                   cord: MaterialCard | None = None, cord_origin: CardOrigin | None = None) -> "TireModel":
        """The model with a fitted rubber card and / or cord modulus by the module docstring's
        rule (pinned cards kept); the origins and the provenance say which card is where."""
        cards, origins, cord_card = dict(self.cards), dict(self.origins), self.cord_card
        if rubber is not None:
            if not rubber.is_hyperelastic:
                raise InputError(f"rubber card '{rubber.name}' is {rubber.model}, expected a "
                                 "hyperelastic card")
            origin = _with_rule(rubber_origin or fitted_origin(rubber),
                                "in place of the model file's hyperelastic card")
            for region, card in self.cards.items():
                if card.is_hyperelastic and region not in self.pinned:
                    cards[region] = rubber
                    origins[region] = origin
        if cord is not None and CORD not in self.pinned:
            if cord.model != "rebar":
                raise InputError(f"cord card '{cord.name}' is {cord.model}, expected a rebar card")
            p = self.cord_card.parameters
            cord_card = dataclasses.replace(
                self.cord_card, name=cord.name, parameters=dict(p, E=cord.parameters["E"]),
                provenance=cord.provenance)
            origins[CORD] = _with_rule(
                cord_origin or fitted_origin(cord),
                f"its E; cord area {p['area_m2']:.4g} m^2 and spacing {p['spacing_m']:.4g} m "
                "from the model's cord card")
        params = {"cards": {k: o.to_dict() for k, o in origins.items()}}
        inputs = {f"card:{k}": o.sha256 for k, o in origins.items()}
        return dataclasses.replace(self, cards=cards, cord_card=cord_card, origins=origins,
                                   provenance=self.provenance.merged(Provenance(inputs=inputs,
                                                                                parameters=params)))


def _with_rule(origin: CardOrigin, rule: str) -> CardOrigin:
    return dataclasses.replace(origin, rule=f"{origin.rule}; {rule}" if origin.rule else rule)


def fitted_origin(card: MaterialCard) -> CardOrigin:
    """Origin of a fitted card record: the dataset id and digest its provenance names
    (``dataset``, ``dataset_sha256``: ``workbench.catalogue.datasets.dataset_digest``, SHA-256 over the
    dataset.toml and every file, set by the stage that fitted it) and its rule;
    without them, the provenance's key stands for its inputs."""
    p = card.provenance.parameters
    return CardOrigin("fitted", str(p.get("dataset", "unnamed inputs")),
                      str(p.get("dataset_sha256", card.provenance.key())), card.name,
                      rule=str(p.get("rule", "")))


def card_origin(path: str | Path, card: MaterialCard) -> CardOrigin:
    """The origin of a card read from the file ``path`` (and the dataset it was fitted from,
    when its provenance names one)."""
    dataset = card.provenance.parameters.get("dataset")
    source = f"{path} (fitted from {dataset})" if dataset else str(path)
    return CardOrigin("card file", source, sha256_file(path), card.name)


def read_tire_model(model_dir: str | Path) -> TireModel:
    """Read ``tire.toml`` of ``model_dir`` (once) and every card it names (once each)."""
    model_dir = Path(model_dir).resolve()
    where = model_dir / "tire.toml"
    data = read_tire_toml(model_dir)
    section = section_from_toml(data, model_dir)
    spec = mesh_spec_from_toml(data, where)
    pinned = data.get("pinned", {})
    bad = [k for k, v in pinned.items() if k not in (*REGIONS, CORD) or not isinstance(v, str) or not v]
    if bad:
        raise InputError(f"[pinned] {', '.join(bad)}: expected a region ({', '.join(REGIONS)}) or "
                         f"'{CORD}' = \"where its values come from\"", path=where)
    read: dict[str, MaterialCard] = {}
    for path in {*section.region_cards.values(), section.rebar[0].card_path}:
        read[path] = read_card(path)

    def origin(key, path):
        rel = str(Path(path).relative_to(model_dir)) if Path(path).is_relative_to(model_dir) else path
        if key in pinned:
            return CardOrigin("pinned", f"{pinned[key]} ({rel})", section.provenance.inputs[path],
                              read[path].name)
        return CardOrigin("model file", rel, section.provenance.inputs[path], read[path].name)

    cards = {r: read[p] for r, p in section.region_cards.items()}
    cord_path = section.rebar[0].card_path
    origins = {r: origin(r, p) for r, p in section.region_cards.items()}
    origins[CORD] = origin(CORD, cord_path)
    provenance = section.provenance.merged(Provenance(parameters={
        "cards": {k: o.to_dict() for k, o in origins.items()}}))
    return TireModel(name=section.name, model_dir=str(model_dir), section=section, mesh_spec=spec,
                     cards=cards, cord_card=read[cord_path], origins=origins,
                     dimensions=dimensions_from_toml(data, where), tire_toml=data,
                     weighed_mass_kg=_weighed_mass_kg(data.get("tire", {}), where),
                     published=_published(data.get("published", {}), where), pinned=dict(pinned),
                     study_tests=_study_tests(data.get("reproduce", {}), where), provenance=provenance)


# ------------------------------------------------------------------------------- FE tire

@dataclasses.dataclass(frozen=True, eq=False)
class TireFE:
    """The FE tire of a :class:`TireModel`: mesh spec, revolved mesh and FE model."""

    tire: TireModel
    kind: str                    # "wedge" | "3d"
    spec: MeshSpec               # with the ply rows and any overrides
    mesh: object                 # RevolvedMesh
    model: object                # FEModel

    @property
    def section(self) -> TireSection:
        return self.tire.section

    @property
    def engine(self) -> str:
        return self.model.engine

    @property
    def rim_nodes(self) -> np.ndarray:
        return self.mesh.node_sets["bead_tie"]


def _ply_spec(spec: MeshSpec, overrides: dict | None) -> MeshSpec:
    """The mesh spec with any overrides and two rows in the ply bands (one ply per row)."""
    spec = dataclasses.replace(spec, **(overrides or {}))
    rows = dict(spec.rows, carcass=max(2, spec.rows["carcass"]), turnup=max(2, spec.rows["turnup"]))
    return dataclasses.replace(spec, rows=rows)


def _fe_body(mesh, tire: TireModel, spec: MeshSpec):
    """Body with regions ``<region>/<ply>`` for the host row of each ply; the record's cards."""
    section = tire.section
    sm = mesh.section
    n_rows = len(sm.node_sets["centre_plane"]) - 1
    first_row = np.cumsum([0] + [spec.rows[b] for b in BANDS])
    half = sm.n_cells // 2
    row_in_band = (np.arange(sm.n_cells) % half) % n_rows - first_row[sm.cell_band]
    labels = np.array([REGIONS[r] for r in mesh.cell_region], dtype=object)
    plies = []
    for layer, hosts in zip(section.rebar, mesh.rebar):
        n = spec.rows[layer.band]
        row = min(int(layer.offset * n), n - 1)
        sel = row_in_band[mesh.cell_section[hosts.cells]] == row
        cells, dirs = hosts.cells[sel], hosts.directions[sel]
        if (labels[cells] != np.array([REGIONS[r] for r in mesh.cell_region[cells]])).any():
            raise NotBuiltError(f"two plies in one element row of band '{layer.band}'")
        for r in np.unique(mesh.cell_region[cells]):
            mine = mesh.cell_region[cells] == r
            labels[cells[mine]] = f"{REGIONS[r]}/{layer.name}"
            plies.append((f"{REGIONS[r]}/{layer.name}", layer, dirs[mine]))
    names, region = np.unique(labels.astype(str), return_inverse=True)
    names = tuple(str(n) for n in names)
    fe_mesh = HexMesh(mesh.nodes_m, mesh.cells, region, names, dict(mesh.node_sets))
    materials = {n: tire.cards[n.split("/")[0]] for n in names}
    rebar = tuple(RebarPly(label, tire.cord_card, layer.thickness_m / spec.rows[layer.band], d)
                  for label, layer, d in plies)
    return Body(fe_mesh, materials, rebar)


def tire_mesh(tire: TireModel, kind: str = "wedge", mesh_overrides: dict | None = None):
    """(mesh spec, RevolvedMesh) of :func:`build_tire`, without the FE model."""
    if kind not in ("wedge", "3d"):
        raise InputError(f"kind must be 'wedge' or '3d', got '{kind}'")
    spec = _ply_spec(tire.mesh_spec, mesh_overrides)
    smesh = section_mesh(tire.section, spec)
    mesh = wedge_mesh(smesh, spec) if kind == "wedge" else revolve(smesh, ring_angles(spec), closed=True)
    return spec, mesh


def build_tire(tire: TireModel, kind: str = "wedge", mesh_overrides: dict | None = None,
               engine: str = "kernel") -> TireFE:
    """The FE tire of the record ``tire``: ``kind`` "wedge" (axisymmetric) or "3d" (revolved
    ring); ``mesh_overrides`` replace MeshSpec fields (e.g. a coarser ring for sweeps);
    ``engine`` "kernel" or "sfepy"."""
    if engine not in ENGINES:
        raise InputError(f"engine must be one of {', '.join(ENGINES)}, got '{engine}'")
    spec, mesh = tire_mesh(tire, kind, mesh_overrides)
    return TireFE(tire, kind, spec, mesh, FEModel(_fe_body(mesh, tire, spec), engine=engine))


def rim_bcs(fe: TireFE) -> list:
    """The bead nodes tied to the rigid, fixed rim: all three components held at zero."""
    return [Dirichlet(fe.rim_nodes, c) for c in range(3)]


def ties(fe: TireFE):
    """The wedge's hoop-DOF elimination (axisymmetry); none for the 3D ring."""
    if fe.kind != "wedge":
        return ()
    fixed = (3 * fe.rim_nodes[:, None] + np.arange(3)).ravel()
    return wedge_ties(fe.mesh.nodes_m, fe.mesh.node_sets["wedge_face_0"],
                      fe.mesh.node_sets["wedge_face_1"], fixed)


def pressure_load(fe: TireFE, n_dofs: int):
    """Follower pressure on the inner surface, on a state vector of ``n_dofs``."""
    return FollowerPressure(fe.mesh.nodes_m, fe.mesh.face_sets["inner_surface"], n_dofs)


def advance(path, lam: float, step_name: str, describe) -> None:
    """``path.advance(lam)``; a failure names the step and ``describe(lam)``."""
    try:
        path.advance(lam)
    except SolverError as exc:
        raise SolverError(f"{step_name}: no convergence at {describe(lam)}: {exc}") from None


def inflated_path(fe: TireFE, pressure_Pa: float, steps: int, options=None):
    """Newton path of step 1 (inflation in ``steps`` equal load steps), converged: its ``.x``
    is the inflated state (displacements, then the rubber cells' pressures)."""
    if pressure_Pa <= 0:
        raise InputError(f"inflation pressure must be positive, got {pressure_Pa} Pa")
    pressure = pressure_load(fe, fe.model.n_dofs).extra(pressure_Pa, fixed_nodes=fe.rim_nodes)
    path = LoadPath(fe.model, rim_bcs(fe), extra=pressure,
                    n_u=fe.model.n_u, ties=ties(fe), volume_m3=float(fe.mesh.volumes_m3().sum()),
                    options=options or NewtonOptions())
    for lam in np.linspace(1 / steps, 1, steps):
        advance(path, lam, "inflate", lambda lam: f"pressure {lam * pressure_Pa:.5g} Pa")
    return path


def road_contact(fe: TireFE, x_inflated: np.ndarray):
    """Penalty contact of the tread surface with the road plane Z = Z_touch (SAE: Z down),
    Z_touch the lowest inflated tread node: d = 0 is first touch."""
    nodes = fe.mesh.node_sets["tread_surface"]
    areas = tributary_areas_m2(fe.mesh.nodes_m, fe.mesh.face_sets["tread_surface"], fe.mesh.n_nodes)[nodes]
    z = fe.mesh.nodes_m[nodes, 2] + np.asarray(x_inflated[: fe.model.n_u]).reshape(-1, 3)[nodes, 2]
    return PlaneContact(fe.mesh.nodes_m, nodes, areas, np.array([0.0, 0.0, z.max()]),
                        np.array([0.0, 0.0, -1.0]), CONTACT_PENALTY_PA_PER_M, CONTACT_SMOOTHING_M)


def loose_steps(path, phase: str) -> list[dict]:
    """The steps of ``path`` Newton accepted above its tolerance (SolveLog.loose_steps), each
    with its residual, its ratio to rtol and the phase of the virtual test it belongs to."""
    return [dict(s.to_dict(), ratio=s.ratio, phase=phase) for s in path.solve_log().loose_steps]


def iterations_per_step(path) -> list[int]:
    """Newton iterations of the converged attempt of each load step of a LoadPath."""
    counts = {}
    for it in path.log:
        counts[it.step] = it.iteration
    return list(counts.values())
