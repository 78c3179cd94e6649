"""Thick-walled cylinder and sphere under internal pressure against closed forms.

Both run as thin sectors with the symmetry ties of ``workbench.fe.axisym`` and the follower
pressure of ``workbench.fe.pressure`` on the inner face:

* cylinder (plane strain): a 4 deg wedge about the axle Y with the hoop DOFs eliminated
  (``wedge_ties``), u_Y = 0;
* sphere: a square sector round Z whose nodes move radially (``radial_ties``).

Closed forms, inner radius A, outer B, pressure p:
small-strain Lame (E, nu), plane-strain cylinder u(r) = (1+nu) p A^2 / (E (B^2-A^2)) ((1-2nu) r + B^2/r),
sphere u(r) = p A^3 / (E (B^3-A^3)) ((1-2nu) r + (1+nu) B^3 / (2 r^2));
incompressible neo-Hookean (mu = 2 C10), deformed radii r, a, b, stretch l = r / R:
cylinder p = mu int_a^b (l^2 - l^-2) dr / r with R^2 = r^2 - (a^2 - A^2),
sphere p = 2 mu int_a^b (l^2 - l^-4) dr / r with R^3 = r^3 - (a^3 - A^3).
"""

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq

from workbench.fe.axisym import radial_ties, wedge_ties
from workbench.fe.body import Body
from workbench.fe.mesh import HexMesh
from workbench.fe.model import FEModel
from workbench.fe.pressure import FollowerPressure
from workbench.fe.solver import Dirichlet, LoadPath, NewtonOptions
from workbench.materials.card import MaterialCard

A, B = 0.010, 0.020
N_R = 8


def _hex_grid(X):
    """Hexahedra of a structured node grid X (ni, nj, nk, 3), oriented with positive volume."""
    ni, nj, nk, _ = X.shape
    idx = np.arange(ni * nj * nk).reshape(ni, nj, nk)
    i, j, k = [a.ravel() for a in np.meshgrid(np.arange(ni - 1), np.arange(nj - 1),
                                               np.arange(nk - 1), indexing="ij")]
    cells = np.column_stack([idx[i, j, k], idx[i + 1, j, k], idx[i + 1, j + 1, k], idx[i, j + 1, k],
                             idx[i, j, k + 1], idx[i + 1, j, k + 1], idx[i + 1, j + 1, k + 1],
                             idx[i, j + 1, k + 1]])
    nodes = X.reshape(-1, 3)
    x = nodes[cells]
    vol = np.einsum("ci,ci->c", x[:, 1] - x[:, 0], np.cross(x[:, 3] - x[:, 0], x[:, 4] - x[:, 0]))
    if np.median(vol) < 0:
        cells = np.concatenate([cells[:, 4:], cells[:, :4]], axis=1)
    return nodes, cells, idx


def _outward(nodes, quads, inside_point):
    """Flip quads whose right-hand normal points towards ``inside_point`` (the body side)."""
    x = nodes[quads]
    n = np.cross(x[:, 2] - x[:, 0], x[:, 3] - x[:, 1])
    flip = np.einsum("ki,ki->k", n, inside_point - x.mean(axis=1)) > 0
    quads = quads.copy()
    quads[flip] = quads[flip][:, ::-1]
    return quads


def _mesh(X, idx, sets):
    nodes, cells, _ = _hex_grid(X)
    return HexMesh(nodes, cells, np.zeros(len(cells), int), ("body",), sets)


def cylinder_wedge(angle_rad=np.radians(4.0), height_m=1e-3):
    R = np.linspace(A, B, N_R + 1)
    th = np.array([-angle_rad / 2, angle_rad / 2])
    y = np.array([0.0, height_m])
    RR, TT, YY = np.meshgrid(R, th, y, indexing="ij")
    X = np.stack([RR * np.sin(TT), YY, RR * np.cos(TT)], axis=-1)
    idx = np.arange(X[..., 0].size).reshape(RR.shape)
    sets = {"face_0": idx[:, 0, :].ravel(), "face_1": idx[:, 1, :].ravel(),
            "inner": idx[0].ravel(), "outer": idx[-1].ravel()}
    mesh = _mesh(X, idx, sets)
    inner = np.array([[idx[0, 0, 0], idx[0, 1, 0], idx[0, 1, 1], idx[0, 0, 1]]])
    centre = mesh.nodes_m[mesh.cells[0]].mean(axis=0)
    return mesh, _outward(mesh.nodes_m, inner, centre)


def sphere_sector(half_angle_rad=np.radians(3.0)):
    R = np.linspace(A, B, N_R + 1)
    t = np.tan(half_angle_rad) * np.array([-1.0, 1.0])
    RR, U, V = np.meshgrid(R, t, t, indexing="ij")
    d = np.stack([U, V, np.ones_like(U)], axis=-1)
    X = RR[..., None] * d / np.linalg.norm(d, axis=-1, keepdims=True)
    idx = np.arange(RR.size).reshape(RR.shape)
    mesh = _mesh(X, idx, {"inner": idx[0].ravel(), "outer": idx[-1].ravel()})
    inner = np.array([[idx[0, 0, 0], idx[0, 1, 0], idx[0, 1, 1], idx[0, 0, 1]]])
    centre = mesh.nodes_m[mesh.cells[0]].mean(axis=0)
    return mesh, _outward(mesh.nodes_m, inner, centre)


def _inflate(mesh, faces, card, pressure_Pa, kind, steps):
    model = FEModel(Body(mesh, {"body": card}))
    if kind == "cylinder":
        bcs = [Dirichlet(np.arange(mesh.n_nodes), 1)]
        fixed = 3 * np.arange(mesh.n_nodes) + 1
        ties = wedge_ties(mesh.nodes_m, mesh.nodes("face_0"), mesh.nodes("face_1"), fixed)
    else:
        bcs = []
        ties = radial_ties(mesh.nodes_m, np.arange(mesh.n_nodes))
    load = FollowerPressure(mesh.nodes_m, faces, model.n_dofs)
    area = np.linalg.norm(load.area_vectors_m2(np.zeros(model.n_dofs)))
    x = mesh.nodes_m[mesh.cells]
    vol = float(np.abs(np.einsum("ci,ci->c", x[:, 1] - x[:, 0], np.cross(x[:, 3] - x[:, 0],
                                                                         x[:, 4] - x[:, 0]))).sum())
    path = LoadPath(model, bcs, extra=load.extra(pressure_Pa), n_u=model.n_u, ties=ties,
                    volume_m3=vol, options=NewtonOptions(force_floor_N=pressure_Pa * area,
                                                         max_iterations=20))
    for lam in np.linspace(1 / steps, 1, steps):
        path.advance(lam)
    u = model.displacement_m(path.x)
    X = mesh.nodes_m
    if kind == "cylinder":
        e = X * [1, 0, 1]
    else:
        e = X.copy()
    e /= np.linalg.norm(e, axis=1, keepdims=True)
    u_r = np.einsum("ni,ni->n", u, e)
    return u_r[mesh.nodes("inner")].mean(), u_r[mesh.nodes("outer")].mean()


def lame_cylinder(r, p, E, nu):
    return (1 + nu) * p * A**2 / (E * (B**2 - A**2)) * ((1 - 2 * nu) * r + B**2 / r)


def lame_sphere(r, p, E, nu):
    return p * A**3 / (E * (B**3 - A**3)) * ((1 - 2 * nu) * r + (1 + nu) * B**3 / (2 * r**2))


def neo_hookean_pressure(a, mu, kind):
    """Inflation pressure of the incompressible neo-Hookean cylinder / sphere at inner radius a."""
    n = 2 if kind == "cylinder" else 3
    c = a**n - A**n
    b = (B**n + c) ** (1 / n)

    def integrand(r):
        lam = r / (r**n - c) ** (1 / n)
        return (lam**2 - lam**-2) / r if n == 2 else 2 * (lam**2 - lam**-4) / r
    return mu * quad(integrand, a, b, epsabs=0, epsrel=1e-12)[0]


@pytest.mark.parametrize("kind,mesh_of,exact", [("cylinder", cylinder_wedge, lame_cylinder),
                                                ("sphere", sphere_sector, lame_sphere)])
def test_small_strain_lame(kind, mesh_of, exact):
    E, nu, p = 10e6, 0.3, 1.0e3
    card = MaterialCard(name="elastic", model="linear_elastic", parameters={"E": E, "nu": nu})
    mesh, faces = mesh_of()
    u_in, u_out = _inflate(mesh, faces, card, p, kind, steps=1)
    assert u_in == pytest.approx(exact(A, p, E, nu), rel=0.01)
    assert u_out == pytest.approx(exact(B, p, E, nu), rel=0.01)


@pytest.mark.parametrize("kind,mesh_of,stretch", [("cylinder", cylinder_wedge, 1.5),
                                                  ("sphere", sphere_sector, 1.3)])
def test_large_strain_neo_hookean(kind, mesh_of, stretch):
    C10 = 0.3e6
    card = MaterialCard(name="rubber", model="neo_hookean", parameters={"C10": C10},
                        bulk_to_shear=1000.0)
    p = neo_hookean_pressure(stretch * A, 2 * C10, kind)
    mesh, faces = mesh_of()
    u_in, u_out = _inflate(mesh, faces, card, p, kind, steps=6)
    a = brentq(lambda a: neo_hookean_pressure(a, 2 * C10, kind) - p, A * 1.0001, A * 3)
    assert a == pytest.approx(stretch * A, rel=1e-9)
    assert (A + u_in) / A == pytest.approx(stretch, rel=0.01)
    n = 2 if kind == "cylinder" else 3
    b = (B**n + a**n - A**n) ** (1 / n)          # incompressibility
    assert (B + u_out) / B == pytest.approx(b / B, rel=0.01)
