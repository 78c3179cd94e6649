"""Tire model build: time to read and fit the section, mesh it, revolve it, hand it to the FE
layer and write VTU; mesh sizes and DOFs; the mass check. Prints its figures."""

import tempfile
import time
from pathlib import Path

from workbench.tire.mass import tire_mass
from workbench.tire.mesh import quality, section_mesh, tire_mesh_3d, wedge_mesh
from workbench.tire.model import build_tire, read_tire_model

MODEL = Path(__file__).resolve().parents[1] / "fe_models" / "hoosier_lc0"


def timed(label, f, *args):
    t = time.perf_counter()
    out = f(*args)
    print(f"{label:<38s} {time.perf_counter() - t:8.3f} s")
    return out


def main():
    tire = timed("read_tire_model (generate + fit profile)", read_tire_model, MODEL)
    section, spec = tire.section, tire.mesh_spec
    sm = timed("section mesh", section_mesh, section, spec)
    wedge = timed("wedge mesh", wedge_mesh, sm, spec)
    m3 = timed("3D mesh (revolve)", tire_mesh_3d, sm, spec)
    timed("3D FE tire (ply rows, body, kernel)", build_tire, tire, "3d")
    with tempfile.TemporaryDirectory() as tmp:
        timed("3D mesh VTU write", m3.write_vtu, Path(tmp) / "m.vtu")
    mass = tire_mass(tire, sm)
    for name, m in (("section", sm), ("wedge", wedge), ("3D", m3)):
        q = quality(m)
        dofs = f", {3 * q['nodes']} displacement DOFs" if name != "section" else ""
        print(f"{name:<8s} {q['nodes']:7d} nodes {q['cells']:7d} cells{dofs}, "
              f"min relative Jacobian {q['min_relative_jacobian']:.3f}")
    print(f"3D ring: {len(m3.theta_rad)} positions, profile fit rms {section.profile.rms_residual_m * 1e3:.3f} mm")
    print(f"mass {mass.mass_kg:.3f} kg (rubber {mass.rubber_kg:.3f}, bead steel {mass.bead_steel_kg:.3f}) "
          f"vs weighed {mass.weighed_kg:.3f} kg: {mass.relative_difference:+.1%}")


if __name__ == "__main__":
    main()
