"""The profile curves of a half section: chains of cubic Lagrange pieces (eqs 4.1-4.2) and their
least-squares fit to sample points (section 4.2).

The outer and the inner profile are each a chain of cubic Lagrange pieces (eqs 4.1-4.2) with
control points at xi = -1, -1/3, 1/3, 1; adjacent pieces share a control point, so n pieces use
3 n + 1. Both chains run from the centre plane (first control point with z = 0, section 4.2) to
the bead tip, where they share their last control point. By the workbench's convention the last
outer piece is the bead base (heel to toe, the seat on the rim). Coordinates (r, z) as in
:mod:`workbench.tire.samples`.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from threadpoolctl import threadpool_limits

from ..errors import InputError
from ..records import Provenance, Record
from .samples import ProfileSamples

XI_NODES = np.array([-1.0, -1.0 / 3.0, 1.0 / 3.0, 1.0])


def lagrange_shape(xi) -> np.ndarray:
    """Cubic Lagrange shape functions N_1..N_4 at ``xi`` (eqs 4.1-4.2, figure 4.5): (len(xi), 4)."""
    xi = np.atleast_1d(np.asarray(xi, dtype=float))
    n = np.empty((len(xi), 4))
    for i, a in enumerate(XI_NODES):
        others = [b for b in XI_NODES if b != a]
        n[:, i] = np.prod([(xi - b) / (a - b) for b in others], axis=0)
    return n


def lagrange_shape_derivative(xi) -> np.ndarray:
    """dN_i/dxi at ``xi``: (len(xi), 4)."""
    xi = np.atleast_1d(np.asarray(xi, dtype=float))
    d = np.zeros((len(xi), 4))
    for i, a in enumerate(XI_NODES):
        others = [b for b in XI_NODES if b != a]
        denom = np.prod([a - b for b in others])
        for j in range(3):
            d[:, i] += np.prod([xi - others[k] for k in range(3) if k != j], axis=0)
        d[:, i] /= denom
    return d


@dataclasses.dataclass(frozen=True)
class LagrangeCurve(Record):
    """A chain of cubic Lagrange pieces: control points (3 n + 1, 2) as (r_m, z_m)."""

    control_points_m: np.ndarray

    def __post_init__(self):
        cp = np.asarray(self.control_points_m, dtype=float).reshape(-1, 2)
        if (len(cp) - 1) % 3 or len(cp) < 4:
            raise InputError(f"a Lagrange chain needs 3 n + 1 control points, got {len(cp)}")
        object.__setattr__(self, "control_points_m", cp)

    @property
    def n_pieces(self) -> int:
        return (len(self.control_points_m) - 1) // 3

    def piece(self, k: int) -> np.ndarray:
        """Control points (4, 2) of piece ``k`` (0-based)."""
        return self.control_points_m[3 * k:3 * k + 4]

    def evaluate(self, tau) -> np.ndarray:
        """Points (len(tau), 2) at chain parameter tau in [0, n_pieces] (piece k on [k, k + 1])."""
        k, xi = self._split(tau)
        n = lagrange_shape(xi)
        cp = self.control_points_m
        idx = 3 * k[:, None] + np.arange(4)
        return np.einsum("ni,nic->nc", n, cp[idx])

    def _split(self, tau):
        tau = np.clip(np.atleast_1d(np.asarray(tau, dtype=float)), 0.0, self.n_pieces)
        k = np.minimum(np.floor(tau).astype(int), self.n_pieces - 1)
        return k, 2.0 * (tau - k) - 1.0

    def polyline(self, n_per_piece: int = 40) -> np.ndarray:
        tau = np.linspace(0.0, self.n_pieces, self.n_pieces * n_per_piece + 1)
        return self.evaluate(tau)

    def arc_length_parameter(self, s_fraction, tau_range: tuple[float, float] | None = None,
                             n_per_piece: int = 200) -> np.ndarray:
        """Chain parameters at fractions ``s_fraction`` of the arc length over ``tau_range``."""
        a, b = tau_range or (0.0, float(self.n_pieces))
        tau = np.linspace(a, b, max(int((b - a) * n_per_piece), 2) + 1)
        p = self.evaluate(tau)
        s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
        return np.interp(np.asarray(s_fraction) * s[-1], s, tau)


@dataclasses.dataclass(frozen=True)
class Profile(Record):
    """Outer and inner profile of the half section, fitted to sample points (section 4.2)."""

    outer: LagrangeCurve
    inner: LagrangeCurve
    rms_residual_m: float
    max_residual_m: float
    provenance: Provenance = dataclasses.field(default_factory=Provenance)


def _chord_parameters(pts: np.ndarray) -> np.ndarray:
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
    if s[-1] <= 0:
        raise InputError("a profile piece has coincident sample points only")
    return 2.0 * s / s[-1] - 1.0


def fit_profile(samples: ProfileSamples) -> Profile:
    """Least-squares fit of the profile chains (see :func:`_fit_profile`), on one BLAS thread:
    the matrices are small, and threaded BLAS on a shared 2-core machine is 50x slower here."""
    with threadpool_limits(limits=1, user_api="blas"):
        return _fit_profile(samples)


def _fit_profile(samples: ProfileSamples) -> Profile:
    """Least-squares control points of the outer and inner chains (section 4.2).

    Unknowns are the control points; the constraints are built into the unknowns, so they hold
    exactly: the first control point of each chain has z = 0 (centre plane), and the last
    control point is one shared unknown (the bead tip). Each sample's xi starts at its
    normalised chord length in its piece (a linear least-squares problem for the control
    points); then control points and the xi of every sample but a piece's first and last (kept
    at -1 and 1) are refined together (Gauss-Newton, Levenberg-Marquardt damping where it
    stalls), the xi eliminated per sample:
    each step solves for the control-point change that minimises the residuals' components
    normal to the curve, then moves each xi along the tangent (tangent-distance minimisation).
    Exact cubic data are reproduced to round-off.
    """
    chains = (samples.outer, samples.inner)
    for name, chain in zip(("outer", "inner"), chains):
        for k, pts in enumerate(chain):
            if len(pts) < 4:
                raise InputError(f"{name} piece {k + 1} has {len(pts)} sample points, needs >= 4")
    n_out = 3 * len(samples.outer) + 1
    n_in = 3 * len(samples.inner) + 1
    # global unknown index of each chain's control points; the inner tip is the outer tip
    index = (np.arange(n_out), np.concatenate([n_out + np.arange(n_in - 1), [n_out - 1]]))
    n_cp = n_out + n_in - 1
    pieces = [(idx[3 * k:3 * k + 4], pts) for chain, idx in zip(chains, index) for k, pts in enumerate(chain)]
    cp_index = np.vstack([np.tile(ix, (len(p), 1)) for ix, p in pieces])       # (n, 4)
    pts = np.vstack([p for _, p in pieces])
    xi = np.concatenate([_chord_parameters(p) for _, p in pieces])
    z_free = np.setdiff1d(np.arange(n_cp), [index[0][0], index[1][0]])        # z = 0 on centre
    n = len(pts)
    rows = np.arange(n)
    ends = np.cumsum([0] + [len(p) for _, p in pieces])
    moving = np.ones(n, dtype=bool)
    moving[np.concatenate([ends[:-1], ends[1:] - 1])] = False                   # piece ends fixed

    def design(xi):
        a = np.zeros((n, n_cp))
        np.add.at(a, (rows[:, None], cp_index), lagrange_shape(xi))
        return a

    a = design(xi)
    cp = np.zeros((n_cp, 2))
    cp[:, 0] = np.linalg.lstsq(a, pts[:, 0], rcond=None)[0]
    cp[z_free, 1] = np.linalg.lstsq(a[:, z_free], pts[:, 1], rcond=None)[0]

    def residual(cp, xi):
        return np.einsum("ni,nic->nc", lagrange_shape(xi), cp[cp_index]) - pts

    r = residual(cp, xi)
    for _ in range(60):
        a = design(xi)
        t = np.einsum("ni,nic->nc", lagrange_shape_derivative(xi), cp[cp_index])
        t2 = np.einsum("nc,nc->n", t, t)
        nu = np.column_stack([-t[:, 1], t[:, 0]]) / np.sqrt(t2)[:, None]
        nu[~moving] = 0.0                                     # fixed-xi samples: full residual
        fixed = ~moving
        m = np.vstack([np.hstack([nu[:, :1] * a, nu[:, 1:] * a[:, z_free]]),
                       np.hstack([a[fixed], np.zeros((fixed.sum(), len(z_free)))]),
                       np.hstack([np.zeros((fixed.sum(), n_cp)), a[fixed][:, z_free]])])
        rhs = np.concatenate([-np.einsum("nc,nc->n", nu, r), -r[fixed, 0], -r[fixed, 1]])
        cost = np.sum(r**2)
        scale = np.mean(m**2) * len(m)
        # one SVD serves every trial: the damped least-squares step [m; sqrt(lambda) I] delta =
        # [rhs; 0] is V diag(s / (s^2 + lambda)) U^T rhs, the undamped one lstsq's minimum norm
        u_svd, sv, vt = np.linalg.svd(m, full_matrices=False)
        u_rhs = u_svd.T @ rhs
        kept = sv > np.finfo(float).eps * max(m.shape) * sv[0]

        def trial(damping, step):
            gain = np.where(kept, sv / np.where(kept, sv**2 + damping * scale, 1.0), 0.0)
            delta = vt.T @ (gain * u_rhs) * step
            d_cp = np.zeros((n_cp, 2))
            d_cp[:, 0] = delta[:n_cp]
            d_cp[z_free, 1] = delta[n_cp:]
            moved = r + np.einsum("ni,nic->nc", lagrange_shape(xi), d_cp[cp_index])
            xi_new = xi + np.where(moving, -np.einsum("nc,nc->n", t, moved) / t2, 0.0)
            return cp + d_cp, xi_new, residual(cp + d_cp, xi_new)

        # Gauss-Newton with step halving, then Levenberg-Marquardt damping when that stalls
        tries = [(0.0, 0.5**k) for k in range(6)] + [(10.0**k, 1.0) for k in range(-8, 3)]
        for damping, step in tries:
            cp_new, xi_new, r_new = trial(damping, step)
            if np.sum(r_new**2) < cost:
                break
        else:
            break                                             # no descent left: converged
        cp, xi, r = cp_new, xi_new, r_new
        if cost - np.sum(r**2) <= 1e-10 * cost:
            break
    # the tangent-distance steps let a piece fold: loop past its end and back while staying
    # near its samples (seen on the wall's step at a turn-up end). Where a piece is longer than
    # its samples' polyline, its interior control points are refitted to its samples at their
    # chord parameters (linear, no fold) and the samples re-projected
    probe = lagrange_shape(np.linspace(-1.0, 1.0, 81))
    for k, (idx4, samples_k) in enumerate(pieces):
        length = np.sum(np.linalg.norm(np.diff(probe @ cp[idx4], axis=0), axis=1))
        if length <= 1.05 * np.sum(np.linalg.norm(np.diff(samples_k, axis=0), axis=1)):
            continue
        own = slice(ends[k], ends[k + 1])
        xi[own] = _chord_parameters(samples_k)
        shape = lagrange_shape(xi[own])
        rhs = samples_k - shape[:, [0, 3]] @ cp[idx4[[0, 3]]]
        cp[idx4[1:3]] = np.linalg.lstsq(shape[:, 1:3], rhs, rcond=None)[0]
        mine = np.zeros(n, dtype=bool)
        mine[own] = True
        mine &= moving
        for _ in range(8):
            t = np.einsum("ni,nic->nc", lagrange_shape_derivative(xi), cp[cp_index])
            step = np.einsum("nc,nc->n", t, residual(cp, xi)) / np.einsum("nc,nc->n", t, t)
            xi = np.where(mine, np.clip(xi - step, -1.0, 1.0), xi)
    r = residual(cp, xi)
    res = np.linalg.norm(r, axis=1)
    return Profile(outer=LagrangeCurve(cp[index[0]]), inner=LagrangeCurve(cp[index[1]]),
                   rms_residual_m=float(np.sqrt(np.mean(res**2))), max_residual_m=float(res.max()),
                   provenance=Provenance(parameters={"source": samples.source,
                                                     "pieces_outer": len(samples.outer),
                                                     "pieces_inner": len(samples.inner)},
                                         synthetic=samples.synthetic))
