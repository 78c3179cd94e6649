"""``workbench tire mesh|mass|inflate|deflect MODEL_DIR``: the FE tire model of a model folder."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..report.tire import deflection_figures, inflation_figure
from ..tire.deflect import SWEEP_MESH, deflect
from ..tire.inflate import inflate
from ..tire.mass import tire_mass
from ..tire.mesh import quality, section_mesh
from ..tire.model import read_tire_model, tire_mesh
from ..units import from_si, parse_quantity, parse_quantity_list
from . import add_json_flag, add_sweep_flags, emit, sweep_options, table
from .roll import register as add_roll
from .sensitivity import add_parser as add_sensitivity
from .tire_args import add_model_args, add_ring_arg, cards_text, tire_of_args


def register(sub) -> None:
    p = sub.add_parser("tire", help="tire model: section mesh, 3D mesh, mass, virtual tests")
    s = p.add_subparsers(dest="action", metavar="ACTION", required=True)
    a = s.add_parser("mesh", help="the section, wedge and 3D meshes that inflate and deflect solve; "
                                  "quality and sizes")
    a.add_argument("model", help="model folder with tire.toml (e.g. fe_models/hoosier_lc0)")
    add_ring_arg(a)
    a.add_argument("--out", help="write the 3D mesh to this VTU file (the section and wedge beside it)")
    add_json_flag(a)
    a.set_defaults(func=_mesh)
    a = s.add_parser("mass", help="mass by region from densities, against the weighed tire")
    add_model_args(a)
    add_json_flag(a)
    a.set_defaults(func=_mass)
    a = s.add_parser("inflate", help="inflate the wedge (or 3D tire) and compare with the PHB contour")
    add_model_args(a, engine=True)
    a.add_argument("--pressure", default="10psi", help="inflation pressure with unit")
    a.add_argument("--kind", choices=("wedge", "3d"), default="wedge", help="axisymmetric wedge or 3D mesh")
    a.add_argument("--out", help="folder for the VTU and PNG files")
    add_json_flag(a)
    a.set_defaults(func=_inflate)
    a = s.add_parser("deflect", help="static load-deflection on a rigid plate; spring rates")
    add_model_args(a, engine=True)
    a.add_argument("--pressure", default="8,10,12,14psi", help="pressures, e.g. 8,10,12,14psi")
    a.add_argument("--load", default="250lbf", help="maximum wheel load with unit")
    a.add_argument("--mode", choices=("load", "displacement"), default="load", help="load or displacement control")
    add_sweep_flags(a)
    add_ring_arg(a)
    a.add_argument("--out", help="folder for the VTU (contact pressure, strain) and PNG files")
    add_json_flag(a)
    a.set_defaults(func=_deflect)
    add_roll(s)
    add_sensitivity(s)


def _build(args):
    tire = tire_of_args(args)
    return tire, section_mesh(tire.section, tire.mesh_spec)


def _mesh(args) -> int:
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
                          f"{r['bead_steel_kg']:.3f}); "
                          + ("no weighed tire to check against (tire.toml [tire] weighed)"
                             if r["weighed_kg"] is None else
                             f"weighed {r['weighed_kg']:.3f} kg: {r['relative_difference']:+.1%} (a "
                             "calibration input where the model's thicknesses were tuned with this "
                             "check, as tire.toml says: not a validation)"),
                          "cards:", cards_text(r["cards"])])

    return emit(args, result, text)


def _inflate(args) -> int:
    r = inflate(tire_of_args(args), parse_quantity(args.pressure, "pressure"), kind=args.kind, out_dir=args.out,
                engine=args.engine)
    files = [*r.files, str(inflation_figure(r, args.out))] if args.out else []
    summary = dict(r.summary(), files=files)
    return emit(args, summary, lambda s: (
        f"inflated {r.mesh_kind} at {s['pressure_Pa'] / 1e3:.2f} kPa: carcass mid-surface vs PHB "
        f"max relative difference {s['phb_max_rel_diff']:.2%} ({r.n_dofs} DOFs, "
        f"{r.newton_iterations} Newton iterations, {r.time_s:.1f} s, engine {s['engine']})\ncards:\n"
        + cards_text(s["cards"]) + "".join(f"\nwrote {f}" for f in s["files"])))


def _deflect(args) -> int:
    r = deflect(tire_of_args(args), parse_quantity_list(args.pressure, "pressure"), parse_quantity(args.load, "force"),
                mode=args.mode, sweep=sweep_options(args), out_dir=args.out,
                mesh_overrides=SWEEP_MESH if args.mesh == "sweep" else None, engine=args.engine)
    files = [*r.files, *map(str, deflection_figures(r, args.out))] if args.out else []
    summary = dict(r.summary(), files=files)

    def text(s):
        rows = [[f"{from_si(c['pressure_Pa'], 'psi'):.3g} psi", c["spring_rate_N_per_m"] / 1e3,
                 from_si(c["spring_rate_N_per_m"], "lbf/in"), c["r2"], max(c["deflection_m"]) * 1e3]
                for c in s["cases"]]
        return (table(rows, ["pressure", "rate (N/mm)", "rate (lbf/in)", "R^2", "max deflection (mm)"])
                + f"\nmodel mass {s['mass_kg']:.3f} kg; engine {s['engine']}\ncards:\n" + cards_text(s["cards"])
                + "".join(f"\nwrote {f}" for f in s["files"]))

    return emit(args, summary, text)
