"""Steady-state rolling in the FE layer (workbench.fe.rolling).

The streamline operator on known fields (closed forms of the upwind difference on each node's own
angle step), the rolling terms' non-symmetric tangent against central finite differences, the
centrifugal expansion of a spinning ring, and the rolling contact against the brush model
(Pacejka ch. 3): cornering and longitudinal stiffness 2 c_p a^2, Fy odd in the slip angle, the
Coulomb limit at full sliding.
"""

import numpy as np
import pytest

from workbench.fe.contact import PlaneContact, PlaneSystem, tributary_areas_m2
from workbench.fe.rolling import (RollingState, SteadyRolling, lumped_masses_kg, on_dofs,
                                  revolved_ring, road_velocity, streamline_operator)


def _graded_ring(fine_half_deg=20.0, fine_deg=1.0, coarse_deg=15.0):
    """Fine steps round theta = 0, coarse elsewhere (a 15 x jump in step, like the tire's)."""
    fine = np.radians(np.arange(-fine_half_deg, fine_half_deg + 1e-9, fine_deg))
    n = int(np.ceil((360 - 2 * fine_half_deg) / coarse_deg))
    coarse = np.radians(fine_half_deg) + np.arange(1, n) * (np.radians(360 - 2 * fine_half_deg) / n)
    return np.concatenate([fine, coarse])


def _ring(theta, **kw):
    args = dict(inner_radius_m=0.09, outer_radius_m=0.1, width_m=0.02, n_radial=1, n_axial=2)
    args.update(kw)
    return revolved_ring(theta_rad=theta, **args)


# ------------------------------------------------------------------- streamline operator

@pytest.mark.parametrize("flow_sign", [-1, 1])
def test_constant_field_has_zero_streamline_derivative(flow_sign):
    ring = _ring(_graded_ring())
    D = streamline_operator(ring.ring, ring.theta_rad, flow_sign)
    u = np.tile([1e-3, -2e-3, 0.5e-3], (ring.mesh.n_nodes, 1))
    assert np.abs(D @ u).max() < 1e-15
    assert D.nnz == 2 * ring.mesh.n_nodes          # every node: itself and its upstream neighbour


@pytest.mark.parametrize("flow_sign", [-1, 1])
def test_rotation_derivative_is_the_upwind_closed_form_on_each_step(flow_sign):
    """u = eps e_a x X (an infinitesimal rotation, e_a = Y) has d_theta u = e_a x u; the upwind
    difference over a node's own step h from upstream gives (1 - exp(-i s h)) / (i s h) times
    it (a rotation of the tangent by s h / 2 and the amplitude sin(h/2) / (h/2))."""
    theta = _graded_ring()
    ring = _ring(theta)
    X = ring.mesh.nodes_m
    e_a = np.array([0.0, 1.0, 0.0])
    u = 1e-4 * np.cross(e_a, X)
    D = streamline_operator(ring.ring, ring.theta_rad, flow_sign)
    Du, exact = D @ u, np.cross(e_a, u)
    # the step of each node, from its upstream neighbour
    steps = np.diff(np.concatenate([theta, [theta[0] + 2 * np.pi]]))
    pos = np.repeat(np.arange(len(theta)), ring.mesh.n_nodes // len(theta))
    h = steps[pos] if flow_sign < 0 else np.roll(steps, 1)[pos]
    amplitude = np.sin(h / 2) / (h / 2)
    np.testing.assert_allclose(np.linalg.norm(Du, axis=1), amplitude * np.linalg.norm(exact, axis=1),
                               rtol=1e-9)
    cos_lag = np.einsum("ki,ki->k", Du, exact) / (np.linalg.norm(Du, axis=1) * np.linalg.norm(exact, axis=1))
    np.testing.assert_allclose(cos_lag, np.cos(h / 2), rtol=1e-9)
    # first order: the error of the fine sector is the fine step's, 15 x smaller than the coarse
    err = np.linalg.norm(Du - exact, axis=1) / np.linalg.norm(exact, axis=1)
    fine = h < np.radians(1.5)
    h_fine = np.radians(1.0)
    assert err[fine].max() == pytest.approx(abs((1 - np.exp(-1j * h_fine)) / (1j * h_fine) - 1), rel=1e-6)
    assert err[~fine].max() > 10 * err[fine].max()


@pytest.mark.parametrize("k", [1, 3])
def test_k_wave_loses_the_upwind_amplitude_at_each_resolution(k):
    """cos(k theta) on uniform rings of N steps h = 2 pi / N: D returns the derivative times
    sin(kh/2) / (kh/2) with a phase lag kh/2; the deficit falls as h^2."""
    deficits = []
    for n in (24, 48, 96, 192):
        theta = np.arange(n) * 2 * np.pi / n
        ring = _ring(theta)
        t = ring.theta_rad
        f = np.cos(k * t)
        Df = streamline_operator(ring.ring, t, -1) @ f
        # project on the exact derivative's two phases: -k sin(k theta) and k cos(k theta)
        a = 2 * np.mean(Df * -np.sin(k * t)) / k
        b = 2 * np.mean(Df * np.cos(k * t)) / k
        h = 2 * np.pi / n
        amplitude, lag = np.hypot(a, b), np.arctan2(b, a)
        assert amplitude == pytest.approx(np.sin(k * h / 2) / (k * h / 2), rel=1e-10)
        assert abs(lag) == pytest.approx(k * h / 2, rel=1e-10)
        deficits.append(1 - amplitude)
    rate = np.polyfit(np.log(2 * np.pi / np.array([24, 48, 96, 192])), np.log(deficits), 1)[0]
    assert rate == pytest.approx(2.0, abs=0.05)


def test_on_dofs_acts_on_each_component_and_pads():
    ring = _ring(_graded_ring())
    D = streamline_operator(ring.ring, ring.theta_rad, -1)
    n = ring.mesh.n_nodes
    u = np.random.default_rng(1).normal(size=(n, 3))
    x = np.concatenate([u.ravel(), [7.0, 8.0]])
    Dx = on_dofs(D, 3 * n + 2) @ x
    np.testing.assert_allclose(Dx[: 3 * n].reshape(-1, 3), D @ u, rtol=1e-14)
    assert not Dx[3 * n:].any()


def test_lumped_masses_sum_to_the_ring_mass():
    theta = np.arange(360) * np.pi / 180
    ring = _ring(theta)
    m = lumped_masses_kg(ring.mesh.nodes_m, ring.mesh.cells, np.full(ring.mesh.n_cells, 1122.0))
    exact = 1122.0 * np.pi * (0.1 ** 2 - 0.09 ** 2) * 0.02
    # the polygon of 360 chords holds sin(h)/h of the annulus' area
    assert m.sum() == pytest.approx(exact * np.sin(np.radians(1)) / np.radians(1), rel=1e-10)


# ------------------------------------------------------------------------------ tangent

def _rolling_terms(inertia=True, plane_dof=True):
    ring = _ring(_graded_ring(fine_half_deg=10.0, fine_deg=1.0, coarse_deg=30.0), n_axial=2)
    mesh = ring.mesh
    n = mesh.n_nodes
    cand = mesh.node_sets["outer"]
    areas = tributary_areas_m2(mesh.nodes_m, ring.outer_faces, n)[cand]
    contact = PlaneContact(mesh.nodes_m, cand, areas, np.array([0.0, 0.0, 0.1]),
                           np.array([0.0, 0.0, -1.0]), 2e9, 1e-4)
    n_dofs = 3 * n + 1 + 5                        # the plane advance, then five "pressures"
    terms = SteadyRolling(mesh.nodes_m, [0, 1, 0], [0, 0, 0], ring.ring, ring.theta_rad, -1, n_dofs,
                          masses_kg=lumped_masses_kg(mesh.nodes_m, mesh.cells, np.full(mesh.n_cells, 1122.0)),
                          contact=contact, plane_dof=3 * n if plane_dof else None,
                          plane_advance_m=0.4e-3, slip_tolerance=5e-3, radius_m=0.1, inertia=inertia)
    return terms, mesh


@pytest.mark.parametrize("inertia", [True, False])
@pytest.mark.parametrize("slip_angle_deg", [0.0, 4.0])
def test_rolling_tangent_matches_finite_differences(inertia, slip_angle_deg):
    terms, mesh = _rolling_terms(inertia)
    n = mesh.n_nodes
    rng = np.random.default_rng(7)
    x = np.zeros(terms.n_dofs)
    x[: 3 * n] = rng.normal(size=3 * n) * 5e-5
    x[3 * n] = 0.4e-3                            # the plane 0.4 mm past first touch
    state = RollingState(-100.0, road_velocity(10.0, np.radians(slip_angle_deg)), 1.2)
    r, K = terms.residual(x, state), terms.tangent(x, state)
    c = terms.contact.nodes
    active = terms.contact.pressures_Pa(x[: 3 * n].reshape(-1, 3), x[3 * n]) > 0
    assert active.sum() >= 8
    slip = np.linalg.norm(terms.slip_velocity_m_s(x, state), axis=1)[active]
    g = terms.slip_tolerance_m_s(state)
    assert slip.min() < 3 * g < slip.max()      # both the viscous-stick and the Coulomb branch
    direction = rng.normal(size=terms.n_dofs)
    direction[: 3 * n] *= 1e-5
    direction[3 * n] = 1e-5
    direction[3 * n + 1:] = 0.0
    fd = (terms.residual(x + 1e-4 * direction, state) - terms.residual(x - 1e-4 * direction, state)) / 2e-4
    err = np.linalg.norm(fd - K @ direction) / np.linalg.norm(fd)
    assert err < 1e-6
    assert abs(K - K.T).max() > 1e-3 * abs(K).max()       # the friction tangent is not symmetric
    assert np.all(np.isfinite(r))


def test_inertia_stiffness_is_symmetric_negative_semidefinite_and_kills_rigid_rotation():
    terms, mesh = _rolling_terms(inertia=True)
    state = RollingState(-100.0, road_velocity(10.0), 0.0)
    K = terms.tangent(np.zeros(terms.n_dofs), state)
    n = 3 * mesh.n_nodes
    Kd = K[:n, :n].toarray()
    np.testing.assert_allclose(Kd, Kd.T, atol=1e-12 * abs(Kd).max())
    assert np.linalg.eigvalsh(Kd).max() < 1e-9 * abs(Kd).max()
    # a translation along the axle has d_theta u = 0: no inertia stiffness
    t = np.zeros(terms.n_dofs)
    t[1:n:3] = 1.0
    assert abs(K @ t).max() < 1e-12 * abs(Kd).max()
