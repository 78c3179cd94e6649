"""Steady-state rolling in a frame that moves with the axle (mixed Lagrangian / Eulerian).

Knows nothing of tires: it takes node arrays, the ring structure (which streamline each node is
on, and its angle) and a :class:`~workbench.fe.contact.PlaneContact`. The formulation is the one
of ``ROLLING.md`` (the study's steady-state transport, section 6.1.1). The kinematics - the
material velocity v = omega (e_a x (X - C) + D u) with D the streamline derivative - are
:mod:`workbench.fe.streamline`'s; here are the terms that use them and the continuation:

*Inertia* (``inertia=True``). The acceleration a = omega^2 d^2(X + u)/dtheta^2, in the weak form
integrated by parts along the closed streamlines, with the lumped nodal mass M
(:func:`lumped_masses_kg`) and d^2 X / dtheta^2 = -X_perp (the part of X - C normal to e_a):

    r_inertia = -omega^2 M X_perp - omega^2 D^T M D u,    K_inertia = -omega^2 D^T M D,

the centrifugal load and the (symmetric, negative semidefinite) softening stiffness; Coriolis
terms vanish in steady state.

*Friction* at the contact candidates (study eq. 3.5, ROLLING.md). With the plane's normal n and
P_T = I - n n^T, the road velocity v_road in the axle frame (a flat track at slip angle alpha:
v_road = -V (cos alpha e_x + sin alpha e_y)), the slip velocity of candidate i and the
regularised Coulomb traction on the body are

    v_s = P_T (omega (e_a x (X_i - C) + (D u)_i) - v_road),
    tau = -mu p v_s / sqrt(|v_s|^2 + g^2),     g = 2 F_f |omega| R,

p the penalty contact pressure of :class:`~workbench.fe.contact.PlaneContact`; below |v_s| ~ g
this is the viscous stick of the steady-state transport, kappa_s = mu p / (2 F_f omega R) (study
eq. 3.5), above it Coulomb. The nodal residual r_i = -A_i tau_i has the non-symmetric tangent

    dr_i/du_i (normal)  = -mu A_i eps_N phi'(h_i) s_i n^T,     s = v_s / sqrt(|v_s|^2 + g^2),
    dr_i/du_j (slip)    = mu A_i p_i G_i omega P_T D_ij,       G = (I - s s^T) / sqrt(|v_s|^2 + g^2),
    dr_i/dd  (plane)    = mu A_i eps_N phi'(h_i) s_i,

added through the Newton driver's :class:`~workbench.fe.solver.Extra` hook (``symmetric=False``).

*Continuation* (:class:`RollingPath`): one Newton path over a growing schedule of rolling states
(omega, road velocity, mu): the load factor lambda in [k, k + 1] interpolates linearly from the
k-th to the (k + 1)-th state, so every new state is a warm start from the last converged one and
the factorisation's analysis is reused (the friction ramp from 0 to mu of the first rolling step,
study section 6.5, is one such segment). Every Dirichlet value must then be zero (the rim); load
the body by load control (:meth:`~workbench.fe.contact.PlaneSystem.load_extra`).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Callable

import numpy as np
import scipy.sparse as sp

from ..errors import SolverError
from .contact import PlaneContact, smoothed_ramp
from .kernel import hex_gauss_gradients
from .solver import Extra, LoadPath, NewtonOptions
from .streamline import on_dofs, streamline_operator

# ---------------------------------------------------------------------------- the terms

def lumped_masses_kg(nodes_m: np.ndarray, cells: np.ndarray, density_kg_per_m3: np.ndarray) -> np.ndarray:
    """Row-sum lumped nodal masses of trilinear hexahedra: rho V_cell / 8 to each corner
    (V_cell by 2 x 2 x 2 Gauss points); ``density_kg_per_m3`` one value per cell."""
    X = np.asarray(nodes_m, float)[cells]
    J = np.einsum("mai,gaj->mgij", X, hex_gauss_gradients())
    volume = np.linalg.det(J).sum(axis=1)
    out = np.zeros(len(nodes_m))
    np.add.at(out, np.asarray(cells).ravel(), np.repeat(np.asarray(density_kg_per_m3) * volume / 8, 8))
    return out


@dataclasses.dataclass(frozen=True)
class RollingState:
    """One steady rolling state: spin omega about e_a (rad/s, signed), the road velocity in the
    axle frame (m/s, (3,)), the friction coefficient mu and the slip tolerance F_f of
    g = 2 F_f |omega| R (a state variable, so that it can be continued downward: the friction
    law's width in displacement, 2 F_f R dtheta between ring neighbours, is far below a Newton
    step's size at F_f <= 5e-4)."""

    omega_rad_s: float
    road_velocity_m_s: tuple[float, float, float]
    mu: float
    slip_tolerance: float = 5e-4

    def blend(self, other: "RollingState", t: float) -> "RollingState":
        """(1 - t) self + t other, componentwise."""
        v = (1 - t) * np.asarray(self.road_velocity_m_s) + t * np.asarray(other.road_velocity_m_s)
        return RollingState((1 - t) * self.omega_rad_s + t * other.omega_rad_s,
                            tuple(float(c) for c in v), (1 - t) * self.mu + t * other.mu,
                            (1 - t) * self.slip_tolerance + t * other.slip_tolerance)


def road_velocity(speed_m_s: float, slip_angle_rad: float = 0.0) -> tuple[float, float, float]:
    """Flat-track road velocity in the axle frame: -V (cos alpha e_x + sin alpha e_y)."""
    return (-speed_m_s * math.cos(slip_angle_rad), -speed_m_s * math.sin(slip_angle_rad), 0.0)


class SteadyRolling:
    """Inertia and friction of a body rolling about the axle (C, e_a) (module docstring).

    ``ring``/``theta_rad`` give D (:func:`~workbench.fe.streamline.streamline_operator`) for the
    flow sign ``flow_sign`` (omega must keep that sign); ``masses_kg`` the lumped nodal masses
    (inertia); ``contact`` the penalty plane whose candidates carry friction, ``plane_dof`` the
    index of its advance d in the state vector (None: d fixed at ``plane_advance_m``);
    ``radius_m`` R of g = 2 F_f |omega| R; ``n_dofs`` the state length (displacements first)."""

    def __init__(self, nodes_m, axle, centre_m, ring, theta_rad, flow_sign: int, n_dofs: int,
                 masses_kg=None, contact: PlaneContact | None = None, plane_dof: int | None = None,
                 plane_advance_m: float = 0.0, radius_m: float = 1.0, inertia: bool = True):
        self.nodes_m = np.asarray(nodes_m, float)
        e = np.asarray(axle, float)
        self.axle = e / np.linalg.norm(e)
        self.centre_m = np.asarray(centre_m, float)
        self.flow_sign = int(flow_sign)
        self.n_dofs = int(n_dofs)
        self.n_u = 3 * len(self.nodes_m)
        self.D = streamline_operator(ring, theta_rad, self.flow_sign)
        rel = self.nodes_m - self.centre_m
        self.transport = np.cross(self.axle, rel)                       # e_a x (X - C)
        self.x_perp = rel - np.outer(rel @ self.axle, self.axle)
        self.inertia = bool(inertia) and masses_kg is not None
        self.masses_kg = None if masses_kg is None else np.asarray(masses_kg, float)
        if self.inertia:
            M = sp.diags(self.masses_kg)
            self._DtMD = on_dofs((self.D.T @ M @ self.D).tocsr(), self.n_dofs)
        self.contact = contact
        self.plane_dof = plane_dof
        self.plane_advance_m = float(plane_advance_m)
        self.radius_m = float(radius_m)
        if contact is not None:
            c = np.asarray(contact.nodes, int)
            self._Dc = self.D[c].tocsr()                                  # rows of the candidates
            n = np.asarray(contact.normal, float)
            self._PT = np.eye(3) - np.outer(n, n)

    # -- kinematics ----------------------------------------------------------------------
    def _u(self, x):
        return np.asarray(x[: self.n_u]).reshape(-1, 3)

    def _d(self, x):
        return float(x[self.plane_dof]) if self.plane_dof is not None else self.plane_advance_m

    def _check(self, state: RollingState):
        if state.omega_rad_s * self.flow_sign < 0:
            raise ValueError(f"omega {state.omega_rad_s:g} rad/s against the flow sign {self.flow_sign} "
                             "of the streamline operator")

    def material_velocity_m_s(self, x, state: RollingState) -> np.ndarray:
        """v = omega (e_a x (X - C) + D u) at every node (n, 3)."""
        return state.omega_rad_s * (self.transport + self.D @ self._u(x))

    def slip_tolerance_m_s(self, state: RollingState) -> float:
        """g = 2 F_f |omega| R."""
        return 2 * state.slip_tolerance * abs(state.omega_rad_s) * self.radius_m

    def slip_velocity_m_s(self, x, state: RollingState) -> np.ndarray:
        """v_s = P_T (omega (e_a x (X - C) + D u) - v_road) at the candidates (k, 3)."""
        c = self.contact.nodes
        v = state.omega_rad_s * (self.transport[c] + self._Dc @ self._u(x))
        return (v - np.asarray(state.road_velocity_m_s)) @ self._PT.T

    # -- residual and tangent ------------------------------------------------------------
    def residual(self, x, state: RollingState) -> np.ndarray:
        self._check(state)
        r = np.zeros(self.n_dofs)
        w2 = state.omega_rad_s ** 2
        if self.inertia and w2 > 0:
            r[: self.n_u] -= w2 * (self.masses_kg[:, None] * self.x_perp).ravel()
            r -= w2 * (self._DtMD @ x)
        if self.contact is not None and state.mu > 0:
            f = self._friction_parts(x, state)[0]
            dofs = 3 * self.contact.nodes[:, None] + np.arange(3)
            r[dofs.ravel()] += f.ravel()
        return r

    def _friction_parts(self, x, state):
        c = self.contact
        u = self._u(x)
        phi, dphi = smoothed_ramp(c.penetration_m(u, self._d(x)), c.smoothing_m)
        p = c.penalty_Pa_per_m * phi
        vs = self.slip_velocity_m_s(x, state)
        g = self.slip_tolerance_m_s(state)
        norm = np.sqrt(np.einsum("ki,ki->k", vs, vs) + g * g)
        s = vs / norm[:, None]
        a = state.mu * c.areas_m2
        return (a * p)[:, None] * s, a, p, c.penalty_Pa_per_m * dphi, s, norm

    def tangent(self, x, state: RollingState):
        """dr/dx (CSR, n_dofs x n_dofs, non-symmetric)."""
        self._check(state)
        K = sp.csr_matrix((self.n_dofs, self.n_dofs))
        w2 = state.omega_rad_s ** 2
        if self.inertia and w2 > 0:
            K = K - w2 * self._DtMD
        if self.contact is None or state.mu <= 0:
            return K
        _, a, p, kd, s, norm = self._friction_parts(x, state)
        c = np.asarray(self.contact.nodes, int)
        n = np.asarray(self.contact.normal, float)
        rows, cols, vals = [], [], []
        dof_c = 3 * c[:, None] + np.arange(3)                                    # (k, 3)
        # normal: -mu A eps phi' s n^T on the candidate's own dofs
        normal = -(a * kd)[:, None, None] * s[:, :, None] * n[None, None, :]
        rows.append(np.repeat(dof_c, 3, axis=1).ravel())
        cols.append(np.tile(dof_c, (1, 3)).ravel())
        vals.append(normal.ravel())
        # slip: mu A p G omega P_T D_ij, G = (I - s s^T) / norm
        G = (np.eye(3)[None] - s[:, :, None] * s[:, None, :]) / norm[:, None, None]
        B = (a * p)[:, None, None] * state.omega_rad_s * (G @ self._PT)         # (k, 3, 3)
        Dc = self._Dc.tocoo()
        blocks = B[Dc.row] * Dc.data[:, None, None]
        r_dof = 3 * c[Dc.row][:, None] + np.arange(3)
        c_dof = 3 * Dc.col[:, None] + np.arange(3)
        rows.append(np.repeat(r_dof, 3, axis=1).ravel())
        cols.append(np.tile(c_dof, (1, 3)).ravel())
        vals.append(blocks.ravel())
        if self.plane_dof is not None:
            rows.append(dof_c.ravel())
            cols.append(np.full(dof_c.size, self.plane_dof))
            vals.append(((a * kd)[:, None] * s).ravel())
        return K + sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                                 shape=(self.n_dofs, self.n_dofs))

    def extra(self, state_of: Callable[[float], RollingState]) -> Extra:
        """The terms as a Newton-driver hook, at the state ``state_of(load_factor)``."""
        def fn(x, lam):
            state = state_of(lam)
            return self.residual(x, state), self.tangent(x, state)
        return Extra(fn, symmetric=False)

    # -- results ---------------------------------------------------------------------------
    def road_forces_N(self, x, state: RollingState) -> np.ndarray:
        """Force of the road on each candidate (k, 3): the normal penalty force plus friction."""
        c = self.contact
        u = self._u(x)
        normal = (c.areas_m2 * c.pressures_Pa(u, self._d(x)))[:, None] * np.asarray(c.normal)[None]
        if state.mu <= 0:
            return normal
        return normal - self._friction_parts(x, state)[0]

    def resultant(self, x, state: RollingState, about_m) -> tuple[np.ndarray, np.ndarray]:
        """Total road force (3,) on the body and its moment (3,) about the point ``about_m``
        (moment arms on the deformed positions)."""
        c = self.contact
        f = self.road_forces_N(x, state)
        arm = self.nodes_m[c.nodes] + self._u(x)[c.nodes] - np.asarray(about_m, float)
        return f.sum(axis=0), np.cross(arm, f).sum(axis=0)

    def axle_torque_Nm(self, x, state: RollingState) -> float:
        """Moment of the road forces about the axle, along e_a: zero when rolling freely."""
        return float(self.resultant(x, state, self.centre_m)[1] @ self.axle)

    def sticking(self, x, state: RollingState, ratio: float = 0.5) -> np.ndarray:
        """Candidates in contact whose friction is below ``ratio`` x mu p (the stick region of
        the regularised law, figure 6.12's stick/slip map): |v_s| < g ratio / sqrt(1 - ratio^2)."""
        vs = np.linalg.norm(self.slip_velocity_m_s(x, state), axis=1)
        g = self.slip_tolerance_m_s(state)
        p = self.contact.pressures_Pa(self._u(x), self._d(x))
        return (p > 0) & (vs < g * ratio / math.sqrt(1 - ratio ** 2))


def combined(*extras: Extra | None) -> Extra:
    """One Extra summing several (None entries skipped)."""
    parts = [e for e in extras if e is not None]

    def fn(x, lam):
        r, K = None, None
        for e in parts:
            r2, K2 = e.fn(x, lam)
            r = r2 if r is None else r + r2
            K = K2 if K is None else (K if K2 is None else K + K2)
        return r, K
    return Extra(fn, symmetric=all(e.symmetric for e in parts))


# ------------------------------------------------------------------------- continuation

class RollingPath:
    """Continuation over rolling states on one :class:`~workbench.fe.solver.LoadPath`
    (module docstring): ``solve(state)`` converges at ``state`` from the last converged one.

    ``system``, ``bcs`` (all zero values), ``x0`` the converged static state, ``rolling`` the
    :class:`SteadyRolling` terms, ``start`` the state at x0 (omega, road velocity; mu usually 0),
    ``other`` the Extra of everything else (pressure, the plane's load control)."""

    def __init__(self, system, bcs, rolling: SteadyRolling, start: RollingState, x0,
                 other: Extra | None = None, options=None, volume_m3: float = 1.0,
                 n_u: int | None = None, ties=()):
        for bc in bcs:
            if np.any(np.asarray(bc.value_m) != 0):
                raise ValueError("rolling continuation needs zero Dirichlet values (the load "
                                 "factor runs over the schedule of states)")
        self.rolling = rolling
        self.states: list[RollingState] = [start]
        # a step that does not converge in 8 iterations stalls on the stick/slip pattern (measured
        # on the tire: converging rolling steps take 2-6): cut it back early
        self.options = options or NewtonOptions(min_increment=1.0 / 64, max_iterations=8)
        # the direct attempt of solve(): no cut-back, given up once it stops making progress
        self.direct_options = dataclasses.replace(self.options, min_increment=1.0, give_up_after=3)
        self.path = LoadPath(system, bcs, extra=combined(other, rolling.extra(self.state_at)),
                             options=self.options, volume_m3=volume_m3, n_u=n_u, ties=ties,
                             rate=self.rate)
        self.path.x = np.asarray(x0, float).copy()
        self.converged = {0: self.path.x.copy()}
        self.last = 0                       # the index of the last converged state

    def state_at(self, lam: float) -> RollingState:
        k = min(int(math.floor(lam + 1e-12)), len(self.states) - 1)
        if k >= len(self.states) - 1:
            return self.states[-1]
        return self.states[k].blend(self.states[k + 1], lam - k)

    def rate(self, x, lam: float, step: float = 1e-4) -> np.ndarray:
        """dr/dlambda at fixed x (the Euler predictor of the LoadPath): the rolling terms'
        change along the schedule, by a one-sided difference toward the next state (``step``
        small enough that the slip velocity moves by far less than g)."""
        r0 = self.rolling.residual(x, self.state_at(lam))
        return (self.rolling.residual(x, self.state_at(lam + step)) - r0) / step

    @property
    def state(self) -> RollingState:
        return self.states[self.last]

    @property
    def x(self) -> np.ndarray:
        return self.path.x

    def solve(self, state: RollingState, restart_from: int | None = None,
              detour_slip_tolerance: float | None = 0.05, detour_ratio: float = 3.0) -> int:
        """Converge at ``state``; returns the Newton iterations it took. ``restart_from``: the
        index of an earlier converged state to start from instead of the last.

        The step is first made directly, on the Euler predictor (:meth:`rate`) and a small
        budget (:attr:`direct_options`: no cut-back, given up after 3 iterations without
        progress): measured on the tire, steps between
        neighbouring slip angles converge so in 5-9 iterations. The regularised friction is
        sharp at F_f <= 5e-4, though: its width in slip velocity, g = 2 F_f |omega| R, is far
        below the change of the rigid slip velocity dv = |d omega| R + |d v_road| of a sweep
        step, and where the stick/slip pattern changes much (the first step away from free
        rolling: 79 iterations with cut-backs, still wandering) Newton does not find it. A step that fails
        its budget takes the detour: at the start state F_f is raised to
        F_w = min(max(dv / (2 |omega| R), ``detour_ratio`` F_f), ``detour_slip_tolerance``)
        (the law as wide as the step), the step is made there, and F_f is continued down to
        its value in steps of at most ``detour_ratio`` (24 iterations for that first step).
        None: no detour (a failure raises SolverError)."""
        n0 = len(self.path.log)
        start = self.last if restart_from is None else restart_from
        try:
            self._advance_to(state, restart_from, self.direct_options)
            return len(self.path.log) - n0
        except SolverError:
            if detour_slip_tolerance is None or state.slip_tolerance * detour_ratio > detour_slip_tolerance:
                raise
        a = self.states[start]
        dv = (abs(state.omega_rad_s - a.omega_rad_s) * self.rolling.radius_m
              + float(np.linalg.norm(np.subtract(state.road_velocity_m_s, a.road_velocity_m_s))))
        scale = 2 * max(abs(state.omega_rad_s), 1e-12) * self.rolling.radius_m
        wide = min(max(dv / scale, detour_ratio * state.slip_tolerance), detour_slip_tolerance)
        self._advance_to(dataclasses.replace(a, slip_tolerance=max(wide, a.slip_tolerance)), restart_from=start)
        n = max(int(np.ceil(np.log(wide / state.slip_tolerance) / np.log(detour_ratio))), 1)
        for f in np.geomspace(wide, state.slip_tolerance, n + 1):
            self._advance_to(dataclasses.replace(state, slip_tolerance=float(f)))
        return len(self.path.log) - n0

    def _advance_to(self, state: RollingState, restart_from: int | None = None, options=None) -> None:
        if restart_from is not None or self.path.load_factor != self.last:
            base = self.last if restart_from is None else restart_from
            self.path.x = self.converged[base].copy()
            self.states.append(self.states[base])
            self.path.load_factor = float(len(self.states) - 1)
            self.path._K = None          # the next predictor's tangent: the restored state's
            self.converged[len(self.states) - 1] = self.path.x.copy()
        self.states.append(state)
        target = float(len(self.states) - 1)
        # LoadPath bounds the cut-backs by min_increment x target: keep them per segment
        options = options or self.options
        self.path.options = dataclasses.replace(options, min_increment=options.min_increment / target)
        self.path.advance(target)
        self.last = len(self.states) - 1
        self.converged[self.last] = self.path.x.copy()


def free_rolling(path: RollingPath, state_of: Callable[[float], RollingState], omega_a: float,
                 omega_b: float, torque_tolerance_Nm: float, max_solves: int = 8):
    """omega_0 of zero axle torque (free rolling, study section 6.1.2) by the secant method from
    the spins ``omega_a``, ``omega_b`` (``state_of(omega)`` the rolling state at a spin), each
    solve a warm start on ``path``. Returns (omega_0, torque at it, Newton iterations per
    solve); raises SolverError if |torque| stays above the tolerance."""
    iterations, pts = [], []
    for omega in (omega_a, omega_b):
        iterations.append(path.solve(state_of(omega)))
        pts.append((omega, path.rolling.axle_torque_Nm(path.x, path.state)))
        if abs(pts[-1][1]) <= torque_tolerance_Nm:
            return omega, pts[-1][1], iterations
    for _ in range(max_solves - 2):
        (w0, t0), (w1, t1) = pts[-2], pts[-1]
        if t1 == t0:
            break
        omega = w1 - t1 * (w1 - w0) / (t1 - t0)
        iterations.append(path.solve(state_of(omega)))
        pts.append((omega, path.rolling.axle_torque_Nm(path.x, path.state)))
        if abs(pts[-1][1]) <= torque_tolerance_Nm:
            return omega, pts[-1][1], iterations
    raise SolverError(f"free rolling: the axle torque did not fall below {torque_tolerance_Nm:.3g} "
                      f"N m in {len(pts)} solves (last {pts[-1][1]:.3g} N m at omega "
                      f"{pts[-1][0]:.6g} rad/s)")
