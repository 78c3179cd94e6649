"""Penalty node-to-plane contact: tangent against finite differences, and the patch test.

Patch test: a Yeoh block [0, L]^3 on the rigid plane z = 0 (frictionless; symmetry planes x = 0
and y = 0) is compressed homogeneously, so the contact pressure must be the same at every node
and equal the applied stress, and the nominal stress must be the uniaxial closed form at the
block's stretch. Pressed by the top face (displacement control) or by the plane under a given
load (load control: the plane position an unknown) the two must agree.
"""

import numpy as np
import pytest
import scipy.sparse as sp

from workbench.fe.body import Body
from workbench.fe.contact import PlaneContact, PlaneSystem, smoothed_ramp, tributary_areas_m2
from workbench.fe.mesh import Layer, layered_box
from workbench.fe.model import FEModel
from workbench.fe.solver import Dirichlet, LoadPath
from workbench.materials.card import MaterialCard
from workbench.materials.hyperelastic import get_model

YEOH = dict(C10=0.566e6, C20=-0.422e6, C30=0.229e6)
L = 0.01


class _Springs:
    """A linear stand-in system: r = K0 x, with two trailing non-displacement DOFs."""

    def __init__(self, n_nodes, rng):
        self.n_u = 3 * n_nodes
        self.n_dofs = self.n_u + 2
        a = rng.standard_normal((self.n_dofs, self.n_dofs))
        self.K0 = sp.csr_matrix(a @ a.T)

    def residual(self, x):
        return self.K0 @ x

    def tangent(self, x):
        return self.K0


def test_ramp_is_c1_and_tangent_matches_finite_differences():
    delta = 1e-4
    h = np.array([-1e-4, 0.0, 0.5e-4, delta, 3e-4])
    phi, dphi = smoothed_ramp(h, delta)
    np.testing.assert_allclose(phi, [0, 0, 0.125e-4, 0.5e-4, 2.5e-4], atol=1e-15)
    np.testing.assert_allclose(dphi, [0, 0, 0.5, 1.0, 1.0])
    rng = np.random.default_rng(11)
    nodes = rng.uniform(0, 1e-2, (6, 3))
    contact = PlaneContact(nodes, np.arange(6), np.full(6, 1e-4), np.zeros(3),
                           np.array([0.0, 0.0, 1.0]), 1e9, delta)
    ps = PlaneSystem(_Springs(6, rng), contact)
    # plane advanced so that nodes sit in the smoothing zone and beyond it
    x = ps.state_of(np.zeros(ps.system.n_dofs), d_m=np.sort(nodes[:, 2])[3])
    x[: ps.n_u] += 2e-5 * rng.standard_normal(ps.n_u)
    K = ps.tangent(x).toarray()
    eps = 1e-9
    K_fd = np.column_stack([(ps.residual(x + eps * e) - ps.residual(x - eps * e)) / (2 * eps)
                            for e in np.eye(ps.n_dofs)])
    assert np.abs(K - K_fd).max() < 1e-5 * np.abs(K).max()
    assert K[ps.plane_dof, ps.plane_dof] > 0


def _block_system(nx=3):
    mesh = layered_box(L, L, [Layer("rubber", L, nx)], nx, nx, centred=False)
    mesh.nodes_m[:, 1] += L / 2
    model = FEModel(Body(mesh, {"rubber": MaterialCard(name="r", model="yeoh", parameters=YEOH)}))
    bottom = mesh.nodes("zmin")
    x = mesh.nodes_m
    faces = np.array([q for q in _bottom_quads(mesh)])
    areas = tributary_areas_m2(x, faces, mesh.n_nodes)[bottom]
    contact = PlaneContact(x, bottom, areas, np.zeros(3), np.array([0.0, 0.0, 1.0]), 1e11, 1e-7)
    return mesh, model, PlaneSystem(model, contact)


def _bottom_quads(mesh):
    cells = mesh.cells[np.all(np.isin(mesh.cells[:, :4], mesh.nodes("zmin")), axis=1)]
    return cells[:, :4]


def _uniform(ps, x):
    p = ps.contact.pressures_Pa(ps.body_state(x)[: ps.n_u].reshape(-1, 3), x[ps.plane_dof])
    return p


def test_patch_uniform_contact_pressure_equals_applied_stress():
    mesh, model, ps = _block_system()
    squeeze = 0.2 * L
    sym = [Dirichlet(mesh.nodes("xmin"), 0), Dirichlet(mesh.nodes("ymin"), 1)]
    # displacement control: the top pushed down, the plane held
    path = LoadPath(ps, sym + [Dirichlet(mesh.nodes("zmax"), 2, -squeeze),
                               Dirichlet([ps.plane_node], 0, 0.0)], n_u=ps.n_u + 1, volume_m3=L**3)
    for lam in np.linspace(0.25, 1, 4):
        path.advance(lam)
    r = path.residual_now()
    applied = -r[model.dof(mesh.nodes("zmax"), 2)].sum() / L**2
    p = _uniform(ps, path.x)
    assert p.max() - p.min() < 1e-6 * p.mean()
    assert p.mean() == pytest.approx(applied, rel=1e-6)
    assert r[ps.plane_dof] == pytest.approx(applied * L**2, rel=1e-6)
    u = model.displacement_m(ps.body_state(path.x))
    stretch = 1 + (u[mesh.nodes("zmax"), 2].mean() - u[mesh.nodes("zmin"), 2].mean()) / L
    exact = -get_model("yeoh").nominal_stress("uniaxial", stretch, **YEOH)
    assert applied == pytest.approx(exact, rel=0.005)

    # load control: the top held, the plane advanced (an unknown) until it carries the same load
    _, _, ps2 = _block_system()
    bcs = sym + [Dirichlet(mesh.nodes("zmax"), 2, 0.0)]
    pre = LoadPath(ps2, bcs + [Dirichlet([ps2.plane_node], 0, 0.01 * L)], n_u=ps2.n_u + 1,
                   volume_m3=L**3)
    pre.advance(1.0)
    preload = pre.residual_now()[ps2.plane_dof]
    W = applied * L**2
    lc = LoadPath(ps2, bcs, extra=ps2.load_extra(lambda lam: preload + lam * (W - preload)),
                  n_u=ps2.n_u + 1, volume_m3=L**3)
    lc.x = pre.x.copy()
    for lam in np.linspace(0.25, 1, 4):
        lc.advance(lam)
    assert ps2.contact.force_N(model.displacement_m(ps2.body_state(lc.x)), lc.x[ps2.plane_dof]) \
        == pytest.approx(W, rel=1e-6)
    p2 = _uniform(ps2, lc.x)
    assert p2.mean() == pytest.approx(p.mean(), rel=1e-6)
    # the plane's advance is the squeeze plus the same penetration
    assert lc.x[ps2.plane_dof] == pytest.approx(path.x[ps.plane_dof] + squeeze, rel=1e-5)
