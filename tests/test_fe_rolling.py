"""Steady-state rolling in the FE layer (workbench.fe.streamline, workbench.fe.rolling).

The streamline operator on known fields (closed forms of the upwind difference on each node's own
angle step), the rolling terms' non-symmetric tangent against central finite differences, the
centrifugal expansion of a spinning ring, and the rolling contact against the brush model
(Pacejka ch. 3): cornering and longitudinal stiffness 2 c_p a^2, Fy odd in the slip angle, the
Coulomb limit at full sliding.
"""

import numpy as np
import pytest

from workbench.fe.contact import PlaneContact, PlaneSystem, tributary_areas_m2
from workbench.fe.rolling import RollingState, SteadyRolling, lumped_masses_kg, road_velocity
from workbench.fe.streamline import on_dofs, revolved_ring, streamline_operator


def _graded_ring(fine_half_deg=20.0, fine_deg=1.0, coarse_deg=15.0, growth=None):
    """Node angles: fine steps round theta = 0, coarse elsewhere; without ``growth`` the step
    jumps 15 x at the sector's edge (the tire's worst case), with it the steps grow
    geometrically by ``growth`` up to the coarse one."""
    h, df, dc = np.radians([fine_half_deg, fine_deg, coarse_deg])
    n = int(round(2 * h / df))
    fine = np.linspace(-h, h, n + 1)
    grow, st = [], 2 * h / n
    while growth is not None and st * growth < dc:
        st *= growth
        grow.append(st)
    rest = 2 * np.pi - 2 * h - 2 * sum(grow)
    n_mid = int(np.ceil(rest / dc))
    steps = grow + [rest / n_mid] * n_mid + grow[::-1]
    return np.concatenate([fine, h + np.cumsum(steps)[:-1]])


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
                          plane_advance_m=0.4e-3, radius_m=0.1, inertia=inertia)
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
    state = RollingState(-100.0, road_velocity(10.0, np.radians(slip_angle_deg)), 1.2, 5e-3)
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


# ------------------------------------------------------------------ brush-model check

class _BrushRing:
    """A thin SVK tread (0.75 mm, 20 mm wide) bonded to a rigid hub of radius 1 m, pressed on
    the road by 80 um and rolled at 10 m/s (no inertia: the brush model has none). Small slip:
    the brush model's 2 c_p a^2 with a the footprint's half length (where the centre line's
    penetration crosses zero) and c_p the tread's shear stiffness per unit length, measured on
    the same mesh: the reaction to a uniform shear of the outer surface (lateral, or
    circumferential), in the loaded state. The compressed tread is softer in shear (the
    compressive stress acts through the shear tilt: about 1 - 3.5 eps at the compression eps), so
    c_p(delta) is measured at three radial compressions and the brush integral
    F / alpha = int c_p(delta(x)) (a - x) dx taken over the footprint delta(x) = delta (1 - x^2/a^2)."""

    R, T, W, DELTA, V = 1.0, 0.75e-3, 0.02, 0.08e-3, 10.0
    F_F = 5e-4

    def __init__(self, fine_step_deg: float, mu: float = 2.0):
        from workbench.fe.body import Body
        from workbench.fe.model import FEModel
        from workbench.fe.rolling import RollingPath, free_rolling
        from workbench.fe.solver import Dirichlet, LoadPath
        from workbench.materials.card import MaterialCard

        self.mu = mu
        theta = _graded_ring(1.2, fine_step_deg, 20.0, growth=1.5)
        ring = revolved_ring(self.R - self.T, self.R, self.W, theta, 2, 4)
        mesh = self.mesh = ring.mesh
        card = MaterialCard(name="tread", model="linear_elastic", parameters={"E": 3e6, "nu": 0.3},
                            density_kg_per_m3=1122.0)
        self.model = FEModel(Body(mesh, {"ring": card}))
        cand = mesh.node_sets["outer"]
        areas = tributary_areas_m2(mesh.nodes_m, ring.outer_faces, mesh.n_nodes)[cand]
        self.contact = PlaneContact(mesh.nodes_m, cand, areas, np.array([0, 0, self.R]),
                                    np.array([0, 0, -1.0]), 1e11, 1e-6)
        system = self.system = PlaneSystem(self.model, self.contact)
        self.rim = [Dirichlet(mesh.node_sets["inner"], c) for c in range(3)]
        static = LoadPath(system, self.rim + [Dirichlet([system.plane_node], 0, self.DELTA)],
                          n_u=system.n_u + 1)
        static.advance(1.0)
        u = system.body_state(static.x)[: system.n_u].reshape(-1, 3)
        self.Fz = self.contact.force_N(u, self.DELTA)
        self.rolling = SteadyRolling(mesh.nodes_m, [0, 1, 0], [0, 0, 0], ring.ring, ring.theta_rad, -1,
                                     system.n_dofs, contact=self.contact, plane_dof=system.plane_dof,
                                     radius_m=self.R, inertia=False)
        omega = -self.V / self.R
        path = self.path = RollingPath(system, self.rim, self.rolling,
                                       RollingState(omega, road_velocity(self.V), 0.0, 0.05), static.x,
                                       other=system.load_extra(lambda lam: self.Fz), n_u=system.n_u + 1)
        path.solve(RollingState(omega, road_velocity(self.V), mu, 0.05))   # friction ramp
        for f in np.geomspace(0.05, self.F_F, 6)[1:]:                       # F_f continued down
            path.solve(RollingState(omega, road_velocity(self.V), mu, f))
        self.omega0, self.torque0, _ = free_rolling(
            path, lambda w: RollingState(w, road_velocity(self.V), mu, self.F_F), omega,
            omega * 1.0001, 1e-6 * self.Fz * self.R)
        self.free = path.last
        self.a = self._half_length()

    def _half_length(self):
        s = self.system
        x = self.path.converged[self.free]
        u = s.body_state(x)[: s.n_u].reshape(-1, 3)
        c = self.contact.nodes
        h = self.contact.penetration_m(u, x[s.plane_dof])
        mid = np.abs(self.mesh.nodes_m[c, 1]) < 1e-9
        xs = (self.mesh.nodes_m[c] + u[c])[mid, 0]
        o = np.argsort(xs)
        xs, hs = xs[o], h[mid][o]
        on = np.flatnonzero(hs > 0)
        cross = lambda i, j: xs[i] + (xs[j] - xs[i]) * hs[i] / (hs[i] - hs[j])      # noqa: E731
        return 0.5 * (cross(on[-1], on[-1] + 1) - cross(on[0], on[0] - 1))

    def forces(self, omega, slip_angle_deg=0.0, mu=None):
        """(F, M about the contact centre) of the steady state, warm-started at free rolling."""
        st = RollingState(omega, road_velocity(self.V, np.radians(slip_angle_deg)),
                          self.mu if mu is None else mu, self.F_F)
        self.path.solve(st, restart_from=self.free)
        return self.rolling.resultant(self.path.x, self.path.state, [0, 0, self.R])

    def loaded_brush_stiffness(self):
        """(cornering N/rad, longitudinal N) of the brush model with the loaded tread's c_p."""
        from workbench.fe.solver import Dirichlet, LoadPath

        mesh, outer = self.mesh, self.mesh.node_sets["outer"]
        X = mesh.nodes_m[outer]
        e_r = X * [1, 0, 1] / np.linalg.norm(X * [1, 0, 1], axis=1)[:, None]
        v = 1e-6
        lateral = np.tile([0.0, v, 0.0], (len(outer), 1))
        circumferential = v * np.cross([0, 1, 0], X) / self.R

        def reaction(disp):
            path = LoadPath(self.model, self.rim + [Dirichlet(outer, c, disp[:, c]) for c in range(3)],
                            n_u=self.model.n_u)
            path.advance(1.0)
            return path.reactions_N()[: self.model.n_u].reshape(-1, 3)[outer]

        levels = np.array([0.0, 0.5, 1.0]) * self.DELTA
        cp = []
        for dc in levels:
            base = reaction(-dc * e_r)
            Fy = (reaction(-dc * e_r + lateral) - base)[:, 1].sum()
            T = np.cross(X, reaction(-dc * e_r + circumferential) - base)[:, 1].sum()
            cp.append([Fy / (2 * np.pi * self.R) / v, (T / self.R) / (2 * np.pi * self.R) / v])
        cp = np.array(cp)
        x = np.linspace(-self.a, self.a, 2001)
        depth = self.DELTA * (1 - x ** 2 / self.a ** 2)
        return tuple(np.trapezoid(np.polyval(np.polyfit(levels, cp[:, j], 2), depth) * (self.a - x), x)
                     for j in range(2)), cp


@pytest.fixture(scope="module")
def brush_ring():
    return _BrushRing(fine_step_deg=0.0688)


def _stiffnesses(ring, slip_angle_deg=0.1, kappa=5e-4):
    Fy_p, Mz_p = (lambda F, M: (F[1], M[2]))(*ring.forces(ring.omega0, slip_angle_deg))
    Fy_m, Mz_m = (lambda F, M: (F[1], M[2]))(*ring.forces(ring.omega0, -slip_angle_deg))
    Fx_p = ring.forces(ring.omega0 * (1 + kappa))[0][0]
    Fx_m = ring.forces(ring.omega0 * (1 - kappa))[0][0]
    alpha = np.tan(np.radians(slip_angle_deg))
    return dict(Fy=(Fy_p, Fy_m), Mz=(Mz_p, Mz_m), C_alpha=(Fy_m - Fy_p) / (2 * alpha),
                C_kappa=(Fx_p - Fx_m) / (2 * kappa), trail=(Mz_p - Mz_m) / (Fy_m - Fy_p))


def test_brush_ring_rolls_freely_at_its_effective_radius(brush_ring):
    r = brush_ring
    assert abs(r.torque0) <= 1e-6 * r.Fz * r.R
    # the effective rolling radius is within the deflection of R (measured R + 7.6 um: the
    # bonded, compressed tread stretches its surface along the footprint)
    R_e = r.V / abs(r.omega0)
    assert abs(R_e - r.R) < r.DELTA
    assert r.Fz == pytest.approx(120.0, rel=0.02)
    F, _ = r.rolling.resultant(r.path.converged[r.free], r.path.states[r.free], [0, 0, r.R])
    assert abs(F[0]) < 1e-5 * r.Fz              # elastic: no rolling resistance


def test_brush_model_cornering_longitudinal_stiffness_and_trail(brush_ring):
    """22 nodes along the contact: the FE against the loaded brush model (measured: cornering
    +4.9 %, longitudinal +13.5 %, trail a/3 -2.3 %; 43 nodes: +2.7 %, +7.5 %, +2.3 %, the
    heavy test); Fy and Mz odd in the slip angle."""
    r = brush_ring
    s = _stiffnesses(r)
    (ref_alpha, ref_kappa), cp = r.loaded_brush_stiffness()
    G = 3e6 / 2.6
    assert cp[0, 0] == pytest.approx(G * r.W / r.T, rel=0.02)       # unloaded: G w / t
    assert cp[-1, 0] < 0.75 * cp[0, 0]                               # the loaded tread is softer
    assert s["C_alpha"] / ref_alpha == pytest.approx(1.0, abs=0.07)
    assert s["C_kappa"] / ref_kappa == pytest.approx(1.0, abs=0.16)
    assert s["trail"] == pytest.approx(r.a / 3, rel=0.05)
    assert s["Fy"][0] < 0                                          # SAE: Fy opposes the slip angle
    assert s["Fy"][0] == pytest.approx(-s["Fy"][1], rel=1e-6)
    assert s["Mz"][0] == pytest.approx(-s["Mz"][1], rel=1e-6)


def test_coulomb_limit_at_full_sliding(brush_ring):
    """Far past full sliding (brush: tan alpha_sl = 3 mu Fz / (2 c_p a^2), 5.5 deg here) the
    tangential force is mu Fz along the rigid slip velocity V (cos alpha - 1, sin alpha) at the
    free-rolling spin, i.e. |Fy| = mu Fz cos(alpha / 2)."""
    r = brush_ring
    free = r.free
    try:
        for sa in (2.0, 6.0, 12.0):
            F, _ = r.forces(r.omega0, sa)
            r.free = r.path.last            # continue in slip angle
    finally:
        r.free = free
    ratio_t = np.hypot(F[0], F[1]) / -F[2]
    assert ratio_t == pytest.approx(r.mu, rel=1e-3)            # measured 1.99997 (mu = 2)
    assert -F[1] / -F[2] == pytest.approx(r.mu * np.cos(np.radians(6.0)), rel=1e-3)   # 1.98896


@pytest.mark.heavy
def test_brush_model_on_the_refined_footprint():
    """43 nodes along the contact: closer to the loaded brush model than 22 (measured: cornering
    +2.7 %, longitudinal +7.5 %)."""
    r = _BrushRing(fine_step_deg=0.0344)
    s = _stiffnesses(r)
    (ref_alpha, ref_kappa), _ = r.loaded_brush_stiffness()
    assert s["C_alpha"] / ref_alpha == pytest.approx(1.0, abs=0.04)
    assert s["C_kappa"] / ref_kappa == pytest.approx(1.0, abs=0.09)
    assert s["trail"] == pytest.approx(r.a / 3, rel=0.05)
