"""``workbench tire mesh|mass|inflate|deflect MODEL_DIR``: the FE tire model of a model folder."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..units import parse_quantity, parse_quantity_list
from . import add_json_flag, add_sweep_flags, emit, sweep_options, table


def register(sub) -> None:
    p = sub.add_parser("tire", help="tire model: section mesh, 3D mesh, mass, virtual tests")
    s = p.add_subparsers(dest="action", metavar="ACTION", required=True)
    a = s.add_parser("mesh", help="the section, wedge and 3D meshes that inflate and deflect solve; "
                                  "quality and sizes")
    a.add_argument("model", help="model folder with tire.toml (e.g. fe_models/hoosier_lc0)")
    _add_ring_arg(a)
    a.add_argument("--out", help="write the 3D mesh to this VTU file (the section and wedge beside it)")
    add_json_flag(a)
    a.set_defaults(func=_mesh)
    a = s.add_parser("mass", help="mass by region from densities, against the weighed tire")
    _add_model_args(a)
    add_json_flag(a)
    a.set_defaults(func=_mass)
    a = s.add_parser("inflate", help="inflate the wedge (or 3D tire) and compare with the PHB contour")
    _add_model_args(a, engine=True)
    a.add_argument("--pressure", default="10psi", help="inflation pressure with unit")
    a.add_argument("--kind", choices=("wedge", "3d"), default="wedge", help="axisymmetric wedge or 3D mesh")
    a.add_argument("--out", help="folder for the VTU and PNG files")
    add_json_flag(a)
    a.set_defaults(func=_inflate)
    a = s.add_parser("deflect", help="static load-deflection on a rigid plate; spring rates")
    _add_model_args(a, engine=True)
    a.add_argument("--pressure", default="8,10,12,14psi", help="pressures, e.g. 8,10,12,14psi")
    a.add_argument("--load", default="250lbf", help="maximum wheel load with unit")
    a.add_argument("--mode", choices=("load", "displacement"), default="load", help="load or displacement control")
    add_sweep_flags(a)
    _add_ring_arg(a)
    a.add_argument("--out", help="folder for the VTU (contact pressure, strain) and PNG files")
    add_json_flag(a)
    a.set_defaults(func=_deflect)
    from .roll import register as add_roll   # issue 12: its own module
    add_roll(s)
    from .sensitivity import add_parser as add_sensitivity   # issue 15: its own module
    add_sensitivity(s)


def _add_ring_arg(a) -> None:
    a.add_argument("--mesh", choices=("sweep", "full"), default="sweep",
                   help="3D ring of deflect: sweep: 5 deg ring elements over +/-25 deg of the contact, "
                        "30 deg elsewhere (40 k DOFs, default); full: the ring of tire.toml [mesh]")


def _add_model_args(a, engine: bool = False) -> None:
    """The model folder, the card overrides (issue 11) and, for the solves, the FE engine."""
    a.add_argument("model", help="model folder with tire.toml (e.g. fe_models/hoosier_lc0)")
    a.add_argument("--rubber-card", metavar="CARD",
                   help="hyperelastic card TOML (e.g. from `materials fit --out`), or a tensile "
                        "dataset id (hoosier_lc0/tensile: its Yeoh card by the rubber stage's rule), "
                        "for every region whose model-file card is hyperelastic, unless pinned in tire.toml")
    a.add_argument("--cord-card", metavar="CARD",
                   help="rebar card TOML, or a coupon dataset id (hoosier_lc0/coupons: the inverse fit "
                        "of TC0D + TC90D with the coupon models of fe_models/coupons and the rubber card "
                        "given, about a minute), whose cord modulus E replaces the carcass cord card's "
                        "(cord area and spacing stay the model's), unless pinned")
    if engine:
        a.add_argument("--engine", choices=("kernel", "sfepy"), default="kernel",
                       help="FE engine: the compiled kernel (default: 0.05 s per Newton iteration on a 20 k-DOF "
                            "coupon against SfePy's 0.59 s) or SfePy's own terms (the reference, the same "
                            "model: to cross-check a static result)")


def _model(args):
    """The TireModel record of ``args.model`` with the cards of --rubber-card / --cord-card."""
    from ..materials.card import read_card
    from ..tire.model import card_origin, read_tire_model

    tire = read_tire_model(args.model)
    given = {}
    for key in ("rubber", "cord"):
        path = getattr(args, f"{key}_card", None)
        if key == "rubber" and path and not Path(path).exists():
            given[key] = _fitted_rubber_card(path)
        elif key == "cord" and path and not Path(path).exists():
            given[key] = _fitted_cord_card(path, given.get("rubber"))
        elif path:
            card = read_card(path)
            given[key], given[f"{key}_origin"] = card, card_origin(path, card)
    return tire.with_cards(**given) if given else tire


def _fitted_cord_card(dataset_id: str, rubber):
    """The coupon stage's cord card of a coupon dataset (its inverse fit, with ``rubber``, the
    rubber card given, or the coupon models' own)."""
    from ..catalogue import dataset_digest, fe_models_root, find_dataset
    from ..coupon.inverse import fit_cord_modulus, read_curves, read_models
    from ..pipeline import cord_fe_card

    ds = find_dataset(dataset_id)
    models = read_models(fe_models_root() / "coupons")
    if rubber is not None:
        models = {k: m.with_changes(rubber=rubber) for k, m in models.items()}
    fit = fit_cord_modulus(models, read_curves(ds.root), progress=True)
    return cord_fe_card(fit, f"{ds.id.replace('/', '_')}_cord", ds.id, dataset_digest(ds))


def _fitted_rubber_card(dataset_id: str):
    """The rubber stage's card of a tensile dataset: its Yeoh fit, if Drucker-stable."""
    from ..catalogue import dataset_digest, find_dataset, lab_data_root
    from ..errors import SolverError
    from ..materials.fit import fit_hyperelastic
    from ..pipeline import rubber_curves, rubber_fe_card

    ds = find_dataset(dataset_id)
    large, _ = rubber_curves(ds, lab_data_root())
    card, refused = rubber_fe_card(fit_hyperelastic("yeoh", large, error="relative"),
                                   f"{ds.id.replace('/', '_')}_yeoh", ds.id, dataset_digest(ds))
    if card is None:
        raise SolverError(f"--rubber-card {dataset_id}: {refused}")
    return card


def _cards_text(cards: dict) -> str:
    from ..tire.model import CardOrigin

    return "\n".join(f"  {k}: {CardOrigin.from_dict(c['origin']).describe()}" for k, c in cards.items())


def _build(args):
    from ..tire.mesh import section_mesh

    tire = _model(args)
    return tire, section_mesh(tire.section, tire.mesh_spec)


def _mesh(args) -> int:
    from ..tire.deflect import SWEEP_MESH
    from ..tire.mesh import quality
    from ..tire.model import read_tire_model, tire_mesh

    tire = read_tire_model(args.model)
    section = tire.section
    _, wedge = tire_mesh(tire, "wedge")
    _, mesh3d = tire_mesh(tire, "3d", SWEEP_MESH if args.mesh == "sweep" else None)
    smesh = wedge.section
    hyper = [i for i, n in enumerate(mesh3d.region_names) if tire.cards[n].is_hyperelastic]

    def fe_dofs(m):
        """Displacements and one pressure per rubber cell (deflect adds the plane's DOF)."""
        return 3 * m.n_nodes + int(np.isin(m.cell_region, hyper).sum())

    result = {"model": section.name, "ring": args.mesh, "section": quality(smesh),
              "wedge": dict(quality(wedge), fe_dofs=fe_dofs(wedge)),
              "mesh3d": dict(quality(mesh3d), dofs=3 * mesh3d.n_nodes, fe_dofs=fe_dofs(mesh3d),
                             ring_positions=len(mesh3d.theta_rad)),
              "regions": {n: int((mesh3d.cell_region == i).sum()) for i, n in enumerate(mesh3d.region_names)},
              "node_sets": {k: int(len(v)) for k, v in mesh3d.node_sets.items()},
              "rebar_layers": {h.name: int(len(h.cells)) for h in mesh3d.rebar},
              "profile_rms_residual_m": section.profile.rms_residual_m,
              "synthetic_profile": section.provenance.synthetic, "files": []}
    if args.out:
        out = Path(args.out)
        result["files"] = [str(mesh3d.write_vtu(out)),
                           str(smesh.write_vtu(out.with_name(out.stem + "_section.vtu"))),
                           str(wedge.write_vtu(out.with_name(out.stem + "_wedge.vtu")))]

    def text(r):
        rows = [[k, r[k]["nodes"], r[k]["cells"], f"{r[k]['min_relative_jacobian']:.3f}",
                 "yes" if r[k]["positive"] else "NO"] for k in ("section", "wedge", "mesh3d")]
        lines = [f"{r['model']}: profile fit rms {r['profile_rms_residual_m'] * 1e3:.3f} mm"
                 + (" (generated profile, synthetic)" if r["synthetic_profile"] else ""),
                 table(rows, ["mesh", "nodes", "cells", "min rel. Jacobian", "positive"]),
                 f"3D ({r['ring']} ring): {r['mesh3d']['dofs']} displacement DOFs, {r['mesh3d']['fe_dofs']} "
                 f"FE DOFs with the rubber pressures, {r['mesh3d']['ring_positions']} ring positions; "
                 f"wedge {r['wedge']['fe_dofs']} FE DOFs (the meshes inflate and deflect solve)"]
        lines += [f"wrote {f}" for f in r["files"]]
        return "\n".join(lines)

    return emit(args, result, text)


def _mass(args) -> int:
    from ..tire.mass import tire_mass

    tire, smesh = _build(args)
    m = tire_mass(tire, smesh)
    result = {"mass_kg": m.mass_kg, "parts": m.parts, "rubber_kg": m.rubber_kg,
              "bead_steel_kg": m.bead_steel_kg, "weighed_kg": m.weighed_kg,
              "relative_difference": m.relative_difference, "volumes_m3": m.volumes_m3,
              "densities_kg_per_m3": m.densities_kg_per_m3, "cards": tire.card_summary()}

    def text(r):
        rows = [[k, f"{v:.4f}", f"{m.volumes_m3[k] * 1e6:.1f}"] for k, v in r["parts"].items()]
        return "\n".join([table(rows, ["region", "kg", "cm^3"]),
                          f"total {r['mass_kg']:.3f} kg (rubber {r['rubber_kg']:.3f}, bead steel "
                          f"{r['bead_steel_kg']:.3f}); weighed {r['weighed_kg']:.3f} kg: "
                          f"{r['relative_difference']:+.1%} (a calibration input where the model's "
                          "thicknesses were tuned with this check, as tire.toml says: not a validation)",
                          "cards:", _cards_text(r["cards"])])

    return emit(args, result, text)


def _inflate(args) -> int:
    from ..report.tire import inflation_figure
    from ..tire.inflate import inflate

    r = inflate(_model(args), parse_quantity(args.pressure, "pressure"), kind=args.kind, out_dir=args.out,
                engine=args.engine)
    files = [*r.files, str(inflation_figure(r, args.out))] if args.out else []
    summary = dict(r.summary(), files=files)
    return emit(args, summary, lambda s: (
        f"inflated {r.mesh_kind} at {s['pressure_Pa'] / 1e3:.2f} kPa: carcass mid-surface vs PHB "
        f"max relative difference {s['phb_max_rel_diff']:.2%} ({r.n_dofs} DOFs, "
        f"{r.newton_iterations} Newton iterations, {r.time_s:.1f} s, engine {s['engine']})\ncards:\n"
        + _cards_text(s["cards"]) + "".join(f"\nwrote {f}" for f in s["files"])))


def _deflect(args) -> int:
    from ..report.tire import deflection_figures
    from ..tire.deflect import SWEEP_MESH, deflect

    r = deflect(_model(args), parse_quantity_list(args.pressure, "pressure"), parse_quantity(args.load, "force"),
                mode=args.mode, sweep=sweep_options(args), out_dir=args.out,
                mesh_overrides=SWEEP_MESH if args.mesh == "sweep" else None, engine=args.engine)
    files = [*r.files, *map(str, deflection_figures(r, args.out))] if args.out else []
    summary = dict(r.summary(), files=files)

    def text(s):
        rows = [[f"{c['pressure_Pa'] / 6894.757:.3g} psi", c["spring_rate_N_per_m"] / 1e3,
                 c["spring_rate_N_per_m"] / 175.1268, c["r2"], max(c["deflection_m"]) * 1e3] for c in s["cases"]]
        return (table(rows, ["pressure", "rate (N/mm)", "rate (lbf/in)", "R^2", "max deflection (mm)"])
                + f"\nmodel mass {s['mass_kg']:.3f} kg; engine {s['engine']}\ncards:\n" + _cards_text(s["cards"])
                + "".join(f"\nwrote {f}" for f in s["files"]))

    return emit(args, summary, text)
