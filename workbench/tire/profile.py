"""Tire profile: piecewise cubic Lagrange curves (eqs 4.1-4.2), the PHB netting contour (eqs
5.1-5.2) and profile sample points generated from the tire's dimensions.

Coordinates of a cross-section (section 4.2, figure 4.4): ``r`` is the radial distance from the
axle (the study's x, in the centre plane), ``z`` the axial distance from the centre plane (the
study's y). Only the half section z >= 0 is described; the other half is its mirror image.

*Profile curves.* The outer and the inner profile are each a chain of cubic Lagrange pieces
(eqs 4.1-4.2) with control points at xi = -1, -1/3, 1/3, 1; adjacent pieces share a control
point, so n pieces use 3 n + 1. Both chains run from the centre plane (first control point with
z = 0, section 4.2) to the bead tip, where they share their last control point. By the
workbench's convention the last outer piece is the bead base (heel to toe, the seat on the rim).

*Profile CSV* (points as measured on a cut section, ordered from the centre plane to the bead;
``#`` lines are comments, and one that says "synthetic" labels the points as not measured)::

    profile,piece,r_mm,z_mm
    outer,1,228.6,0.0
    ...
    inner,3,127.0,80.2

*From a photo* (:func:`samples_from_photo`): the outline of a photographed half section (OpenCV
contour, a scale and the centre-plane column) gives the same sample points.

*PHB contour.* The carcass of a bias tire under inflation as an inextensible cord network
(section 5.1): cord angle law sin(beta)/r = sin(beta_c)/r_c (beta from the meridian) and the
first integral of eq. 5.1, cos(theta) = f(r) = (r^2 - r_w^2) cos(beta(r)) / ((r_c^2 - r_w^2)
cos(beta_c)), theta the angle of the meridian tangent to the axle (ROLLING.md). Eq. 5.2's
integrand is singular at r_w, where the contour is vertical; here the contour is the solution of
the regular arc-length system dr/ds = -sin(theta), dz/ds = cos(theta), dtheta/ds = f'(r)
(curvature f'(r)), integrated from the crown (r_c, 0, 0) to the bead radius.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq
from threadpoolctl import threadpool_limits

from ..errors import InputError
from ..io.columns import split_unit
from ..records import Provenance, Record, write_atomic
from ..units import to_si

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
class ProfileSamples(Record):
    """Sample points of a cut section, grouped in pieces: lists of (m, 2) arrays (r_m, z_m)."""

    outer: tuple[np.ndarray, ...]
    inner: tuple[np.ndarray, ...]
    synthetic: bool = False
    source: str = ""


@dataclasses.dataclass(frozen=True)
class Profile(Record):
    """Outer and inner profile of the half section, fitted to sample points (section 4.2)."""

    outer: LagrangeCurve
    inner: LagrangeCurve
    rms_residual_m: float
    max_residual_m: float
    provenance: Provenance = dataclasses.field(default_factory=Provenance)


def read_profile_csv(path: str | Path) -> ProfileSamples:
    """Read ``profile,piece,r_<unit>,z_<unit>`` rows (see the module docstring)."""
    path = Path(path)
    try:
        text = path.read_text().splitlines()
    except FileNotFoundError:
        raise InputError("profile file not found", path=path) from None
    lines = [(n, ln) for n, ln in enumerate(text, start=1) if ln.strip() and not ln.startswith("#")]
    synthetic = any(ln.startswith("#") and "synthetic" in ln.lower() for ln in text)
    if len(lines) < 2:
        raise InputError("no sample points (expected a header line and rows)", path=path)
    head_line, head = lines[0]
    header = [h.strip() for h in head.split(",")]
    cols = {split_unit(h)[0]: (i, split_unit(h)[1]) for i, h in enumerate(header)}
    for need in ("profile", "piece", "r", "z"):
        if need not in cols:
            raise InputError(f"missing column '{need}' (have {', '.join(header)}; expected "
                             "profile,piece,r_mm,z_mm)", path=path, line=head_line)
    for q in ("r", "z"):
        if cols[q][1] is None:
            raise InputError(f"column '{q}' needs a length unit suffix, e.g. {q}_mm", path=path, line=head_line)
    groups: dict[tuple[str, int], list] = {}
    for n, ln in lines[1:]:
        cells = [c.strip() for c in ln.split(",")]
        if len(cells) < len(header):
            raise InputError(f"expected {len(header)} fields, found {len(cells)}", path=path, line=n)
        which = cells[cols["profile"][0]]
        if which not in ("outer", "inner"):
            raise InputError(f"profile must be 'outer' or 'inner', found '{which}'", path=path, line=n)
        try:
            piece = int(cells[cols["piece"][0]])
            r = to_si(float(cells[cols["r"][0]]), cols["r"][1], "length")
            z = to_si(float(cells[cols["z"][0]]), cols["z"][1], "length")
        except ValueError:
            raise InputError("piece must be an integer and r, z numbers", path=path, line=n) from None
        except InputError as exc:                       # a unit of the wrong dimension
            raise InputError(exc.message, path=path, line=head_line) from None
        groups.setdefault((which, piece), []).append((r, z))
    out = {}
    for which in ("outer", "inner"):
        pieces = sorted(p for w, p in groups if w == which)
        if pieces != list(range(1, len(pieces) + 1)) or not pieces:
            raise InputError(f"{which} pieces must be numbered 1..n, found {pieces}", path=path)
        out[which] = tuple(np.asarray(groups[(which, p)]) for p in pieces)
    return ProfileSamples(outer=out["outer"], inner=out["inner"], source=str(path), synthetic=synthetic)


def write_profile_csv(samples: ProfileSamples, path: str | Path) -> Path:
    rows = ["profile,piece,r_mm,z_mm"]
    for which in ("outer", "inner"):
        for k, pts in enumerate(getattr(samples, which), start=1):
            rows += [f"{which},{k},{r * 1e3:.5f},{z * 1e3:.5f}" for r, z in pts]
    head = "# synthetic: generated from the tire's dimensions\n" if samples.synthetic else ""
    return write_atomic(path, head + "\n".join(rows) + "\n")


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


# ----------------------------------------------------------------------------- PHB contour

def cord_angle(r_m, r_c_m: float, beta_c_rad: float) -> np.ndarray:
    """Bias cord angle from the meridian at radius r: sin(beta)/r = sin(beta_c)/r_c (section 5.1)."""
    s = np.asarray(r_m) * np.sin(beta_c_rad) / r_c_m
    if np.any(np.abs(s) > 1):
        raise InputError("cord angle law sin(beta)/r = sin(beta_c)/r_c has no solution beyond "
                         f"r = {r_c_m / np.sin(beta_c_rad):.4g} m")
    return np.arcsin(s)


def phb_cos_theta(r_m, r_c_m: float, r_w_m: float, beta_c_rad: float) -> np.ndarray:
    """First integral of eq. 5.1: cos(theta) = (r^2 - r_w^2) cos(beta) / ((r_c^2 - r_w^2) cos(beta_c))."""
    r = np.asarray(r_m, dtype=float)
    s2 = np.sin(beta_c_rad) ** 2
    return ((r**2 - r_w_m**2) * np.sqrt(r_c_m**2 - r**2 * s2)
            / (r_c_m * (r_c_m**2 - r_w_m**2) * np.cos(beta_c_rad)))


def phb_curvature(r_m, r_c_m: float, r_w_m: float, beta_c_rad: float) -> np.ndarray:
    """d(cos theta)/dr = dtheta/ds: the meridian curvature of the PHB contour."""
    r = np.asarray(r_m, dtype=float)
    s2 = np.sin(beta_c_rad) ** 2
    q = np.sqrt(r_c_m**2 - r**2 * s2)
    return (2 * r * q - (r**2 - r_w_m**2) * r * s2 / q) / (r_c_m * (r_c_m**2 - r_w_m**2) * np.cos(beta_c_rad))


def phb_ode_residual(r_m, dz_dr, d2z_dr2, r_c_m: float, r_w_m: float, beta_c_rad: float):
    """Residual of eq. 5.1: z'' + z' (1 + z'^2) [r sin^2 b_c / (r_c^2 - r^2 sin^2 b_c) - 2 r / (r^2 - r_w^2)]."""
    r = np.asarray(r_m, dtype=float)
    s2 = np.sin(beta_c_rad) ** 2
    return d2z_dr2 + dz_dr * (1 + dz_dr**2) * (r * s2 / (r_c_m**2 - r**2 * s2) - 2 * r / (r**2 - r_w_m**2))


@dataclasses.dataclass(frozen=True)
class PHBContour(Record):
    """The PHB equilibrium contour from the crown to the bead radius, by arc length s."""

    r_c_m: float
    r_w_m: float
    beta_c_rad: float
    s_m: np.ndarray
    r_m: np.ndarray
    z_m: np.ndarray
    theta_rad: np.ndarray          # meridian tangent angle to the axle (0 at the crown)

    @property
    def max_half_width_m(self) -> float:
        return float(self.z_m.max())

    @property
    def cord_length_m(self) -> float:
        """Length of a cord from the crown to the end: integral of ds / cos(beta)."""
        beta = cord_angle(self.r_m, self.r_c_m, self.beta_c_rad)
        return float(np.trapezoid(1.0 / np.cos(beta), self.s_m))

    def z_at(self, r_m, branch: str = "upper") -> np.ndarray:
        """z(r) on the branch above (``upper``) or below (``lower``) r_w."""
        i = int(np.argmax(self.z_m))
        r, z = (self.r_m[:i + 1], self.z_m[:i + 1]) if branch == "upper" else (self.r_m[i:], self.z_m[i:])
        order = np.argsort(r)
        return np.interp(r_m, r[order], z[order])


def phb_contour(r_c_m: float, r_w_m: float, beta_c_rad: float, r_end_m: float,
                n_points: int = 400) -> PHBContour:
    """Integrate the PHB contour in arc length from the crown (r_c, 0) down to radius ``r_end``.

    Raises InputError when the contour turns back (cos(theta) reaches -1) before r_end: no PHB
    shape with these r_c, r_w, beta_c reaches the bead.
    """
    if not 0 < r_end_m < r_w_m < r_c_m:
        raise InputError(f"PHB needs 0 < r_end < r_w < r_c, got {r_end_m:.4g}, {r_w_m:.4g}, {r_c_m:.4g} m")

    def rhs(_s, y):
        return [-np.sin(y[2]), np.cos(y[2]), phb_curvature(y[0], r_c_m, r_w_m, beta_c_rad)]

    def reached(_s, y):
        return y[0] - r_end_m
    reached.terminal, reached.direction = True, -1

    def turned(_s, y):
        return y[2] - np.pi
    turned.terminal = True

    def above_crown(_s, y):          # r_w too close to r_c: the meridian bends outward
        return y[0] - r_c_m * (1 + 1e-9)
    above_crown.terminal, above_crown.direction = True, 1

    s_max = 4.0 * (r_c_m - r_end_m) + 4.0 * r_c_m
    sol = solve_ivp(rhs, (0.0, s_max), [r_c_m, 0.0, 0.0], events=(reached, turned, above_crown), rtol=1e-11,
                    atol=1e-13, dense_output=True, method="DOP853")
    if not sol.t_events[0].size:
        raise InputError(f"PHB contour with r_w = {r_w_m * 1e3:.2f} mm turns back (or rises above "
                         f"the crown) before r = {r_end_m * 1e3:.1f} mm: no netting shape reaches the bead")
    s = np.linspace(0.0, sol.t_events[0][0], n_points)
    r, z, th = sol.sol(s)
    r[-1] = r_end_m
    return PHBContour(r_c_m=r_c_m, r_w_m=r_w_m, beta_c_rad=beta_c_rad, s_m=s, r_m=r, z_m=z, theta_rad=th)


def solve_r_w(r_c_m: float, beta_c_rad: float, r_end_m: float, *, z_end_m: float | None = None,
              cord_length_m: float | None = None, half_width_m: float | None = None) -> float:
    """r_w of the PHB contour from one condition: the bead point (r_end, z_end), the cord length
    from crown to r_end, or the maximum half width of the carcass line."""
    given = [(n, v) for n, v in (("z_end", z_end_m), ("cord_length", cord_length_m),
                                 ("half_width", half_width_m)) if v is not None]
    if len(given) != 1:
        raise InputError("solve_r_w needs exactly one of z_end, cord_length, half_width")
    name, target = given[0]

    def value(r_w):
        c = phb_contour(r_c_m, r_w, beta_c_rad, r_end_m, n_points=800)
        return {"z_end": c.z_m[-1], "cord_length": c.cord_length_m,
                "half_width": c.max_half_width_m}[name] - target

    lo = r_end_m + 1e-6 * r_c_m
    grid = np.linspace(lo, r_c_m * (1 - 1e-6), 40)
    values = []
    for g in grid:
        try:
            values.append(value(g))
        except InputError:
            values.append(np.nan)
    values = np.asarray(values)
    for i in range(len(grid) - 1):
        if np.isfinite(values[i]) and np.isfinite(values[i + 1]) and values[i] * values[i + 1] <= 0:
            return float(brentq(value, grid[i], grid[i + 1], xtol=1e-12))
    raise InputError(f"no PHB contour (r_c = {r_c_m * 1e3:.1f} mm, beta_c = "
                     f"{np.degrees(beta_c_rad):.1f} deg) reaches {name} = {target:.4g} m")


# ------------------------------------------------------------ profile from the tire's dimensions

@dataclasses.dataclass(frozen=True)
class SectionEstimates(Record):
    """Dimensions and thickness estimates that define a generated profile (all SI)."""

    overall_diameter_m: float
    section_width_m: float
    tread_width_m: float
    rim_diameter_m: float
    rim_width_m: float
    crown_angle_rad: float           # cords to the circumference at the crown (alpha_c)
    carcass_thickness_m: float       # both plies
    turnup_thickness_m: float        # both turn-up layers
    turnup_end_fraction: float       # of the section height above the rim seat
    crown_thickness_m: float         # tread + carcass at the crown
    shoulder_thickness_m: float      # tread + carcass at the tread edge (thicker than the crown)
    sidewall_thickness_m: float      # cover + carcass where there is no turn-up
    shoulder_length_m: float         # meridian length over which the tread thins to the sidewall
    bead_cover_m: float              # rubber outside the turn-up in the bead and root
    coil_width_m: float
    coil_height_m: float
    filler_apex_height_m: float      # bead filler apex above the coil top
    blend_radius_m: float            # below it the carcass line leaves PHB and runs to the bead
    crown_drop_m: float | None = None  # slick crown: the tread's outer surface drops this much
                                       # from the centre to the tread edge (None: generated law)

    @property
    def beta_c_rad(self) -> float:
        return np.pi / 2 - self.crown_angle_rad

    @property
    def section_height_m(self) -> float:
        return (self.overall_diameter_m - self.rim_diameter_m) / 2

    @property
    def turnup_end_radius_m(self) -> float:
        return self.rim_diameter_m / 2 + self.turnup_end_fraction * self.section_height_m

    @property
    def coil_top_radius_m(self) -> float:
        return self.rim_diameter_m / 2 + self.coil_height_m

    @property
    def apex_radius_m(self) -> float:
        return self.coil_top_radius_m + self.filler_apex_height_m


def _smoothstep(x):
    x = np.clip(x, 0.0, 1.0)
    return x * x * (3 - 2 * x)


def total_thickness(s_m, r_m, est: SectionEstimates, s_tread_edge_m: float) -> np.ndarray:
    """Estimated wall thickness along the carcass line (arc length s from the crown, radius r):
    crown to shoulder thickness (quadratic in s) over the tread, tapering to the sidewall over
    ``shoulder_length``, plus the turn-up below its end and the filler wedge below its apex."""
    crown, shoulder, side = est.crown_thickness_m, est.shoulder_thickness_m, est.sidewall_thickness_m
    s = np.asarray(s_m)
    tread = crown + (shoulder - crown) * np.clip(s / s_tread_edge_m, 0.0, 1.0) ** 2
    h = np.where(s <= s_tread_edge_m, tread,
                 shoulder + (side - shoulder) * _smoothstep((s - s_tread_edge_m) / est.shoulder_length_m))
    ramp = 3e-3   # turn-up and filler ends taper over 3 mm
    h = h + est.turnup_thickness_m * _smoothstep((est.turnup_end_radius_m - r_m) / ramp)
    filler_width = est.bead_cover_m + est.coil_width_m + est.carcass_thickness_m - side
    frac = np.clip((est.apex_radius_m - r_m) / est.filler_apex_height_m, 0.0, 1.0)
    return h + max(filler_width, 0.0) * frac


def carcass_line(est: SectionEstimates, n_points: int = 400) -> tuple[np.ndarray, PHBContour]:
    """Carcass mid-line (n, 2) from the crown to the bead seat, and the PHB contour it follows.

    PHB (beta_c from the crown angle) from the crown down to ``blend_radius``, r_w chosen so the
    outer surface has the section width; below, a cubic Hermite blend into a straight radial run
    (the coil height) down to the seat, with the outer surface at the rim
    flange (half the rim width): the generated profile is the mounted shape.
    """
    r_seat = est.rim_diameter_m / 2
    r_c = est.overall_diameter_m / 2 - est.crown_thickness_m + est.carcass_thickness_m / 2
    bead_h = est.carcass_thickness_m + est.coil_width_m + est.turnup_thickness_m + est.bead_cover_m
    z_bead = est.rim_width_m / 2 - bead_h + est.carcass_thickness_m / 2

    def build(r_w):
        phb = phb_contour(r_c, r_w, est.beta_c_rad, min(est.blend_radius_m, r_w * 0.999), n_points)
        p0 = np.array([phb.r_m[-1], phb.z_m[-1]])
        t0 = np.array([-np.sin(phb.theta_rad[-1]), np.cos(phb.theta_rad[-1])])
        straight = est.coil_height_m
        p1 = np.array([r_seat + straight, z_bead])
        t1 = np.array([-1.0, 0.0])
        chord = np.linalg.norm(p1 - p0)
        u = np.linspace(0, 1, n_points // 4)[1:, None]
        h00, h10, h01, h11 = 2 * u**3 - 3 * u**2 + 1, u**3 - 2 * u**2 + u, -2 * u**3 + 3 * u**2, u**3 - u**2
        blend = h00 * p0 + h10 * chord * t0 + h01 * p1 + h11 * chord * t1
        seat = np.column_stack([np.linspace(p1[0], r_seat, n_points // 8)[1:], np.full(n_points // 8 - 1, z_bead)])
        return np.vstack([np.column_stack([phb.r_m, phb.z_m]), blend, seat]), phb

    def outer_half_width(r_w):
        line, _ = build(r_w)
        s, n, h = _offset_frame(line, est)
        return float(np.max(line[:, 1] + (h - est.carcass_thickness_m / 2) * n[:, 1]))

    target = est.section_width_m / 2
    grid = np.linspace(est.blend_radius_m * 1.001, r_c * 0.999, 16)
    vals = []
    for g in grid:
        try:
            vals.append(outer_half_width(g) - target)
        except InputError:
            vals.append(np.nan)
    vals = np.asarray(vals)
    for i in range(len(grid) - 1):
        if np.isfinite(vals[i] * vals[i + 1]) and vals[i] * vals[i + 1] <= 0:
            r_w = brentq(lambda g: outer_half_width(g) - target, grid[i], grid[i + 1], xtol=1e-9)
            return build(r_w)
    raise InputError(f"no PHB carcass line gives a section width of {est.section_width_m * 1e3:.1f} mm "
                     f"with the blend below {est.blend_radius_m * 1e3:.1f} mm")


def _offset_frame(line: np.ndarray, est: SectionEstimates):
    """Arc length, outward unit normal and total thickness along a carcass line."""
    d = np.gradient(line, axis=0)
    t = d / np.linalg.norm(d, axis=1)[:, None]
    n = np.column_stack([t[:, 1], -t[:, 0]])        # right of the direction crown -> bead: outward
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(line, axis=0), axis=1))])
    if est.crown_drop_m is not None:
        return s, n, _slick_thickness(s, line, n, est)
    # tread edge on the outer surface at half the tread width: first pass with the crown thickness
    z_out = line[:, 1] + (est.crown_thickness_m - est.carcass_thickness_m / 2) * n[:, 1]
    s_edge = float(np.interp(est.tread_width_m / 2, z_out[:np.argmax(z_out) + 1],
                             s[:np.argmax(z_out) + 1]))
    return s, n, total_thickness(s, line[:, 0], est, s_edge)


def _slick_thickness(s, line, n, est: SectionEstimates) -> np.ndarray:
    """Wall thickness of the slick crown: over the tread the outer surface is the prescribed
    r = R_0 - drop (z / z_e)^2 (R_0 half the overall diameter, z_e half the tread width), each
    carcass point's thickness h the root of g(h) = r(h) - R_0 + drop (z(h) / z_e)^2 along its
    normal (Newton); the tread edge where that surface reaches z_e, and beyond it the generated
    law's taper to the sidewall from the thickness found there (``shoulder`` is unused)."""
    r0, ze, drop = est.overall_diameter_m / 2, est.tread_width_m / 2, est.crown_drop_m
    off = est.carcass_thickness_m / 2
    tread = line[:, 1] < ze
    h = np.full(len(line), est.crown_thickness_m)
    for _ in range(30):
        p = line + (h - off)[:, None] * n
        g = p[:, 0] - r0 + drop * (p[:, 1] / ze) ** 2
        dg = n[:, 0] + 2 * drop * p[:, 1] * n[:, 1] / ze**2
        h = np.where(tread, h - g / np.where(tread, dg, 1.0), h)
    z_out = line[:, 1] + (h - off) * n[:, 1]
    reach = np.flatnonzero(tread & (z_out >= ze))
    if not reach.size or np.any(h[:reach[0] + 1] <= est.carcass_thickness_m):
        raise InputError(f"the slick crown (drop {drop * 1e3:.2f} mm at the tread edge) does not "
                         "lie outside the carcass line across the tread: check crown_drop and the "
                         "tread width")
    k = reach[0]
    s_edge = float(np.interp(ze, z_out[k - 1:k + 1], s[k - 1:k + 1]))
    shoulder = float(np.interp(s_edge, s[k - 1:k + 1], h[k - 1:k + 1]))
    rest = total_thickness(s, line[:, 0], dataclasses.replace(est, shoulder_thickness_m=shoulder),
                           s_edge)
    return np.where(s <= s_edge, h, rest)


def lower_sidewall_envelope(outer: np.ndarray) -> np.ndarray:
    """The outer surface (n, 2) from its widest point to the heel made monotone: z and r
    non-increasing towards the heel.

    The filler wedge makes the wall about 10 mm thick where the carcass line bends into the bead
    seat with a radius of a few mm, on the concave side of the bend: the offset folds there
    (a swallowtail, with points inside the rim line z = rim width / 2 and a notch above the
    heel). The solid's surface is where the lower sidewall's run meets the flange line: each z
    is raised to the largest z still ahead (z_i = max_j>=i z_j) and the points that step back up
    in r are dropped."""
    i0 = int(np.argmax(outer[:, 1]))
    tail = outer[i0:].copy()
    tail[:, 1] = np.maximum.accumulate(tail[::-1, 1])[::-1]
    keep = np.concatenate([[True], np.diff(np.minimum.accumulate(tail[:, 0])) < 0])
    return np.vstack([outer[:i0], tail[keep]])


def generate_profile_samples(est: SectionEstimates, pieces_outer: int = 6, pieces_inner: int = 3,
                             points_per_piece: int = 25) -> ProfileSamples:
    """Outer and inner sample points through the PHB carcass line and the thickness estimates.

    Inner surface = carcass line - t_c / 2 along the outward normal; outer = carcass line +
    (h - t_c / 2), h the estimated total thickness; the outer chain ends with the bead base (a
    straight piece from the heel to the toe, the shared bead tip). Labelled synthetic.
    """
    line, _ = carcass_line(est)
    s, n, h = _offset_frame(line, est)
    inner = line - est.carcass_thickness_m / 2 * n
    outer = lower_sidewall_envelope(line + (h - est.carcass_thickness_m / 2)[:, None] * n)
    inner[0, 1] = outer[0, 1] = 0.0

    base = np.linspace(outer[-1], inner[-1], points_per_piece)
    return ProfileSamples(outer=split_by_arc_length(outer, pieces_outer - 1, points_per_piece) + (base,),
                          inner=split_by_arc_length(inner, pieces_inner, points_per_piece),
                          synthetic=True, source="generated from dimensions and thickness estimates")


def split_by_arc_length(curve: np.ndarray, pieces: int, points_per_piece: int) -> tuple[np.ndarray, ...]:
    """A polyline cut into ``pieces`` of equal arc length, each resampled at ``points_per_piece``
    points (the first of one piece is the last of the one before)."""
    cum = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(curve, axis=0), axis=1))])
    edges = np.linspace(0, cum[-1], pieces + 1)
    return tuple(np.column_stack([np.interp(np.linspace(a, b, points_per_piece), cum, curve[:, j])
                                  for j in (0, 1)]) for a, b in zip(edges[:-1], edges[1:]))


# ------------------------------------------------------------------ sample points from a photo

def samples_from_photo(image_path: str | Path, mm_per_px: float, centre_x_px: float,
                       crown_radius_m: float, pieces_outer: int = 8, pieces_inner: int = 5,
                       points_per_piece: int = 25) -> ProfileSamples:
    """Profile sample points from a photo of a cut half section (the bonus of section 4.2).

    The photo shows the half section z >= 0, dark or light on a contrasting background, the
    crown up, the centre plane at column ``centre_x_px``, at a scale of ``mm_per_px`` (from a
    ruler in the picture). The largest contour of the Otsu-thresholded image is the section's
    boundary; r is set by the outer crown radius ``crown_radius_m`` (measured, e.g. half the
    overall diameter), r = crown_radius - (row - top row) * scale, z = (column - centre) * scale.
    The bead base is the run of boundary points within 1 px of the lowest row; its ends are the
    heel (largest z) and the toe (smallest z, the bead tip). The outer profile runs from the
    crown to the heel plus the base piece heel -> toe, the inner from the centre plane to the toe.
    """
    import cv2

    img = cv2.imread(str(image_path), cv2.IMREAD_GRAYSCALE)
    if img is None:
        raise InputError("not an image OpenCV can read", path=image_path)
    _, mask = cv2.threshold(img, 0, 255, cv2.THRESH_BINARY + cv2.THRESH_OTSU)
    if mask[0, 0] > 0:                                   # make the section white on black
        mask = 255 - mask
    contours, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    if not contours:
        raise InputError("no section outline found in the image", path=image_path)
    c = max(contours, key=cv2.contourArea)[:, 0, :].astype(float)       # (x, y) pixels
    if cv2.contourArea(c.astype(np.float32)) < 0.01 * mask.size:
        raise InputError("the largest outline covers under 1 % of the image: is the section there?",
                         path=image_path)
    scale = mm_per_px * 1e-3
    top = c[:, 1].min()
    pts = np.column_stack([crown_radius_m - (c[:, 1] - top) * scale, (c[:, 0] - centre_x_px) * scale])
    near_centre = np.abs(pts[:, 1]) < 1.5 * scale
    if near_centre.sum() < 2:
        raise InputError(f"the outline does not reach the centre plane at column {centre_x_px}",
                         path=image_path)
    # outer and inner crown points: the largest and smallest r on the centre plane
    i_outer = np.flatnonzero(near_centre)[np.argmax(pts[near_centre, 0])]
    i_inner = np.flatnonzero(near_centre)[np.argmin(pts[near_centre, 0])]
    base = pts[:, 0] < pts[:, 0].min() + 1.01 * scale
    i_heel = np.flatnonzero(base)[np.argmax(pts[base, 1])]
    i_toe = np.flatnonzero(base)[np.argmin(pts[base, 1])]
    n = len(pts)

    def walk(a, b, avoid):
        """Boundary points from index a to b, the way round that does not pass ``avoid``."""
        fwd = (np.arange(a, a + ((b - a) % n) + 1)) % n
        bwd = (a - np.arange(0, ((a - b) % n) + 1)) % n
        return pts[bwd] if avoid in fwd[1:-1] else pts[fwd]

    outer = walk(i_outer, i_heel, i_inner)
    inner = walk(i_inner, i_toe, i_outer)
    base_pts = walk(i_heel, i_toe, i_outer)
    outer[0, 1] = inner[0, 1] = 0.0
    return ProfileSamples(outer=split_by_arc_length(outer, pieces_outer - 1, points_per_piece)
                          + split_by_arc_length(base_pts, 1, points_per_piece),
                          inner=split_by_arc_length(inner, pieces_inner, points_per_piece),
                          source=f"photo {Path(image_path).name} at {mm_per_px} mm/px")
