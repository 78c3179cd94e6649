"""Hertz line contact: an elastic cylinder pressed on the rigid plane (the contact term's check).

Closed forms (Hertz 1882; Johnson, *Contact Mechanics*, 1985, sec. 4.2 and 5.2, eqs. 4.43 and
5.10 ff.): an elastic cylinder of radius R on a rigid plane under a load P per unit length has
the contact half-width, peak pressure and elliptical pressure profile

    a = sqrt(4 P R / (pi E*)),   p0 = 2 P / (pi a) = E* a / (2 R),
    p(x) = p0 sqrt(1 - x^2 / a^2)  (|x| <= a),   E* = E / (1 - nu^2).

The model (plane strain, one hexahedron through the thickness T with the out-of-plane
displacement held on both faces; symmetry x = 0, so half the section): the annular sector
R_i <= r <= R, 0 <= theta <= 90 deg of the disc's lower quadrant, its inner arc held rigidly
(u_x = u_z = 0), the plane advanced by load control (``PlaneSystem.load_extra``: the plane's
position an unknown, the contact force equal to P T / 2, one load step from a preload). a(P) and
p(x) are local results of the contact zone: with a << R the body's far shape (sector, inner
radius, how the load reaches it) hardly changes them - moving R_i from 0.1 R to 0.5 R or the
sector's edge from 90 to 57 deg changes p0 and a by < 0.03 %. The mesh is uniform (size
h = a / 10.5, so the Hertz edge lies between two nodes) over 1.5 a in arc length and in depth,
then graded out geometrically (ratio 1.5).

Material: ``linear_elastic`` (our large-rotation St. Venant-Kirchhoff term), E = 210 GPa,
nu = 0.3, a/R = 0.01 so the largest Green strain is 0.4 % (Hertz is a small-strain theory:
p0 / E* = a / (2 R), so strains well below 1 % need a/R of order 0.01, not 0.1). Penalty
eps_N = 200 E* / a: the largest penetration p0 / eps_N is 0.5 % of the gap a^2 / (2 R) that
closes over the contact zone (asserted below 1 %).

Measured on this mesh (the tolerances keep a margin of 2-6 over them): contact force = load to
1e-13; 11 nodes in contact, the last at 0.950 a, the first free one at 1.045 a; the ellipse fitted
to the nodal pressures has a 0.16 % above Hertz; the peak nodal pressure is 0.67 % below p0;
profile error RMS 0.49 % of p0, largest 0.67 %. The nodal pressures
(``PlaneContact.pressures_Pa``) are forces per *reference* tributary area: about a third of the
peak's deficit is the surface's lateral contraction (the Cauchy pressure, over the deformed
area, is 0.28 % higher), about 0.1 % the penalty (eps_N x 5 raises the peak by 0.12 %), the rest
the finite kinematics; the deficit grows in proportion to a/R (1.2 % at a/R = 0.02, 2.7 % at
0.05, 5 % at 0.1) and does not change with mesh refinement (heavy test, h = a / 20.5: a 0.40 %
above Hertz, peak 0.67 % below, RMS 0.51 %). Displacement control at the converged plane
position gives the load to 5e-14.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from workbench.fe.body import Body
from workbench.fe.contact import PlaneContact, PlaneSystem, tributary_areas_m2
from workbench.fe.mesh import HexMesh, Layer, layered_plan
from workbench.fe.model import FEModel
from workbench.fe.solver import Dirichlet, LoadPath
from workbench.materials.card import MaterialCard

E_PA, NU = 210e9, 0.3
RADIUS_M, INNER_RADIUS_M, THICKNESS_M = 0.01, 0.001, 1e-3
A_OVER_R = 0.01
E_STAR_PA = E_PA / (1 - NU**2)


def hertz_line_contact(load_N_per_m: float, radius_m: float, e_star_Pa: float):
    """(a, p0) of a cylinder on a plane: a = sqrt(4 P R / (pi E*)), p0 = 2 P / (pi a)."""
    a = np.sqrt(4 * load_N_per_m * radius_m / (np.pi * e_star_Pa))
    return a, 2 * load_N_per_m / (np.pi * a)


def hertz_pressure_Pa(x_m, a_m: float, p0_Pa: float) -> np.ndarray:
    """p(x) = p0 sqrt(1 - x^2 / a^2) inside the contact, 0 outside."""
    return p0_Pa * np.sqrt(np.clip(1 - (np.asarray(x_m) / a_m) ** 2, 0.0, None))


def _graded(fine_m: float, h_m: float, end_m: float, ratio: float = 1.5) -> np.ndarray:
    """Nodes on [0, end]: spacing h up to ``fine``, then growing by ``ratio`` (the last element
    shortened onto ``end``)."""
    x = list(np.arange(0.0, fine_m + 0.5 * h_m, h_m))
    step = h_m
    while x[-1] + step * ratio < end_m:
        step *= ratio
        x.append(x[-1] + step)
    x[-1] = end_m
    return np.asarray(x)


def disc_sector(radius_m: float, inner_m: float, thickness_m: float, h_m: float,
                fine_m: float) -> HexMesh:
    """Lower quadrant of an annulus, centre (0, 0, R), so it touches z = 0 at x = 0: theta from
    the bottom (xmin: theta = 0, xmax: 90 deg), depth s = R - r through the layers (zmin: the
    outer arc, zmax: the inner arc), y the thickness (ymin, ymax)."""
    theta = _graded(fine_m / radius_m, h_m / radius_m, np.pi / 2)
    depth = _graded(fine_m, h_m, radius_m - inner_m)
    logical = layered_plan(theta, np.array([-1.0, 1.0]),
                           lambda t: np.full_like(t, thickness_m / 2),
                           [Layer("disc", d, 1) for d in np.diff(depth)])
    t, y, s = logical.nodes_m.T
    r = radius_m - s
    nodes = np.column_stack([r * np.sin(t), y, radius_m - r * np.cos(t)])
    return dataclasses.replace(logical, nodes_m=nodes)


@dataclasses.dataclass(frozen=True)
class Pressed:
    """The converged cylinder under load control, and Hertz for its load."""

    x_m: np.ndarray            # deformed x of the outer-arc nodes on the face y = -T/2, sorted
    pressure_Pa: np.ndarray    # their nodal contact pressures
    pressure_back_Pa: np.ndarray   # the same nodes' partners on y = +T/2
    load_N: float              # W = P T / 2 (half section)
    contact_force_N: float
    support_reaction_N: float  # z-reaction of the inner arc
    max_penetration_m: float
    gap_scale_m: float         # a^2 / (2 R)
    max_green_strain: float
    a_m: float
    p0_Pa: float
    plane_m: float             # the plane's converged advance
    solve: object              # (PlaneSystem, boundary conditions) for a displacement-control rerun


def press_cylinder(n_per_half_width: float) -> Pressed:
    """Load control to the P giving a = A_OVER_R R, on a mesh of size a / ``n_per_half_width``
    (module docstring)."""
    a_target = A_OVER_R * RADIUS_M
    load_per_m = np.pi * E_STAR_PA * a_target**2 / (4 * RADIUS_M)
    a, p0 = hertz_line_contact(load_per_m, RADIUS_M, E_STAR_PA)
    h = a / n_per_half_width
    mesh = disc_sector(RADIUS_M, INNER_RADIUS_M, THICKNESS_M, h, 1.5 * a)
    card = MaterialCard(name="steel", model="linear_elastic", parameters={"E": E_PA, "nu": NU})
    model = FEModel(Body(mesh, {"disc": card}))
    outer = mesh.nodes("zmin")
    faces = mesh.cells[np.all(np.isin(mesh.cells[:, :4], outer), axis=1), :4]
    areas = tributary_areas_m2(mesh.nodes_m, faces, mesh.n_nodes)[outer]
    penalty = 200 * E_STAR_PA / a
    contact = PlaneContact(mesh.nodes_m, outer, areas, np.zeros(3), np.array([0.0, 0.0, 1.0]),
                           penalty, 0.01 * p0 / penalty)
    ps = PlaneSystem(model, contact)
    inner = mesh.nodes("zmax")
    bcs = [Dirichlet(mesh.nodes("xmin"), 0), Dirichlet(mesh.nodes("ymin"), 1),
           Dirichlet(mesh.nodes("ymax"), 1), Dirichlet(inner, 0), Dirichlet(inner, 2)]
    gap = a**2 / (2 * RADIUS_M)
    # preload: the plane moved up by 5 % of the gap scale (a few nodes in contact)
    pre = LoadPath(ps, bcs + [Dirichlet([ps.plane_node], 0, 0.05 * gap)], n_u=ps.n_u + 1)
    pre.advance(1.0)
    preload = pre.residual_now()[ps.plane_dof]
    W = load_per_m * THICKNESS_M / 2
    path = LoadPath(ps, bcs, extra=ps.load_extra(lambda lam: preload + lam * (W - preload)),
                    n_u=ps.n_u + 1)
    path.x = pre.x.copy()
    path.advance(1.0)
    xb = ps.body_state(path.x)
    u, d = model.displacement_m(xb), path.x[ps.plane_dof]
    p = contact.pressures_Pa(u, d)
    # the outer arc's nodes on each face in x order, so the two faces' lists pair up
    y = mesh.nodes_m[outer, 1]
    front, back = (np.flatnonzero(side) for side in (y < 0, y > 0))
    front, back = (k[np.argsort(mesh.nodes_m[outer[k], 0])] for k in (front, back))
    return Pressed(
        x_m=mesh.nodes_m[outer[front], 0] + u[outer[front], 0],
        pressure_Pa=p[front], pressure_back_Pa=p[back],
        load_N=W, contact_force_N=contact.force_N(u, d),
        support_reaction_N=float(path.residual_now()[model.dof(inner, 2)].sum()),
        max_penetration_m=float(contact.penetration_m(u, d).max()), gap_scale_m=gap,
        max_green_strain=float(np.abs(model.green_strain(xb)).max()),
        a_m=a, p0_Pa=p0, plane_m=float(d), solve=(ps, bcs))


def fitted_half_width(x_m: np.ndarray, p_Pa: np.ndarray) -> tuple[float, float]:
    """(a, p0) of the ellipse through the nodal pressures: p^2 = p0^2 (1 - x^2/a^2) is linear in
    x^2, fitted by least squares over the nodes above 20 % of the peak."""
    k = p_Pa > 0.2 * p_Pa.max()
    slope, intercept = np.polyfit(x_m[k] ** 2, p_Pa[k] ** 2, 1)
    return float(np.sqrt(-intercept / slope)), float(np.sqrt(intercept))


def test_hertz_closed_forms_carry_the_load():
    """The profile integrates to P, and a, p0 follow from each other (p0 = E* a / (2 R))."""
    a, p0 = hertz_line_contact(2.0e5, 0.01, E_STAR_PA)
    x = np.linspace(-a, a, 200001)
    assert np.trapezoid(hertz_pressure_Pa(x, a, p0), x) == pytest.approx(2.0e5, rel=1e-6)
    assert p0 == pytest.approx(E_STAR_PA * a / (2 * 0.01), rel=1e-12)
    assert hertz_pressure_Pa([1.01 * a], a, p0)[0] == 0.0


@pytest.fixture(scope="module")
def pressed():
    return press_cylinder(10.5)


def test_contact_force_equals_load_and_support(pressed):
    """Load control: the contact force is the applied load, and the support carries it."""
    assert pressed.contact_force_N == pytest.approx(pressed.load_N, rel=1e-6)
    assert abs(pressed.support_reaction_N) == pytest.approx(pressed.load_N, rel=1e-6)


def test_penalty_penetration_and_strains_are_small(pressed):
    assert pressed.max_penetration_m < 0.01 * pressed.gap_scale_m
    assert pressed.max_green_strain < 0.005
    # plane strain: both faces carry the same pressures
    np.testing.assert_allclose(pressed.pressure_back_Pa, pressed.pressure_Pa,
                               rtol=1e-8, atol=1e-8 * pressed.p0_Pa)


def test_contact_half_width_matches_hertz(pressed):
    x, p, a = pressed.x_m, pressed.pressure_Pa, pressed.a_m
    in_contact = p > 0
    # contact is one interval from the centre, its edge between the last node in and the next
    assert np.all(in_contact[: in_contact.sum()])
    assert in_contact.sum() >= 10
    assert x[in_contact].max() < a < x[~in_contact].min()
    a_fit, _ = fitted_half_width(x, p)
    assert a_fit == pytest.approx(a, rel=0.01)


def test_peak_pressure_and_profile_match_hertz(pressed):
    x, p, a, p0 = pressed.x_m, pressed.pressure_Pa, pressed.a_m, pressed.p0_Pa
    assert p[0] == p.max()
    assert p[0] == pytest.approx(p0, rel=0.02)
    assert fitted_half_width(x, p)[1] == pytest.approx(p0, rel=0.02)
    inside = x < a
    error = (p - hertz_pressure_Pa(x, a, p0))[inside] / p0
    assert np.sqrt(np.mean(error**2)) < 0.015
    assert np.abs(error).max() < 0.015


def test_displacement_control_reaction_is_the_load(pressed):
    """The plane held at the load-controlled position: its reaction is the applied load."""
    ps, bcs = pressed.solve
    path = LoadPath(ps, bcs + [Dirichlet([ps.plane_node], 0, pressed.plane_m)], n_u=ps.n_u + 1)
    for lam in (0.5, 1.0):
        path.advance(lam)
    assert path.residual_now()[ps.plane_dof] == pytest.approx(pressed.load_N, rel=1e-6)


@pytest.mark.heavy
def test_refined_mesh_gives_the_same_contact(pressed):
    """Twice finer (h = a / 20.5, 21 nodes in contact): the same a, p0 and profile error (the
    remaining deficit is not the mesh's)."""
    fine = press_cylinder(20.5)
    assert (fine.pressure_Pa > 0).sum() == 21
    a_c, p0_c = fitted_half_width(pressed.x_m, pressed.pressure_Pa)
    a_f, p0_f = fitted_half_width(fine.x_m, fine.pressure_Pa)
    assert a_f == pytest.approx(a_c, rel=0.005)
    assert p0_f == pytest.approx(p0_c, rel=0.005)
    assert fine.pressure_Pa[0] == pytest.approx(pressed.pressure_Pa[0], rel=0.005)
    inside = fine.x_m < fine.a_m
    error = (fine.pressure_Pa - hertz_pressure_Pa(fine.x_m, fine.a_m, fine.p0_Pa))[inside]
    assert np.sqrt(np.mean((error / fine.p0_Pa) ** 2)) < 0.015
