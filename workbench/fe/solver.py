"""Newton driver of our own on an assembled residual and tangent, and the sparse solver.

The system is anything with ``residual(x)``, ``tangent(x)`` (CSR, evaluated after the residual
at the same x) and ``n_dofs``: an :class:`~workbench.fe.model.FEModel`, possibly plus a hook
adding nodal forces and stiffness (contact, friction, follower loads) - see :class:`Extra`.

Load path: Dirichlet values ``u_c(lambda) = lambda * u_c_final`` (:class:`Dirichlet`). Each step
to a requested load factor

1. predicts with the last tangent: ``dx_f = -K_ff^-1 (K_fc du_c + dr/dlambda dlambda)`` (the
   linearised response to the boundary increment, and to the load factor's change of the
   residual at fixed x when the path is given its rate ``rate(x, lambda) = dr/dlambda``;
   writing the new boundary values alone would invert the elements next to it), with
   ``K_fc du_c`` from the stored full tangent;
2. iterates Newton ``K_ff dx_f = -r_f`` with a backtracking line search, halving the step when
   it inverts an element or multiplies ||r_f|| by more than ``growth`` (a strict decrease
   stalls Newton near the coupons' snap-through of the scissoring plies). Once the residual is
   within ``reuse_below`` x rtol (``math.inf``: after every fresh tangent), the factored
   tangent is tried again (modified Newton: a residual and a back-substitution, a tenth of a
   full iteration on the coupons) and kept for as long as each such iteration at least halves
   the residual; one that does not is discarded and the tangent refreshed. (Keeping it
   through iterations that merely reduce the residual was measured to fail: the cords' stress
   stiffness changes the tangent too much within a step.) :meth:`LoadPath.refresh_tangent`
   re-evaluates the tangent at the converged state when the last iteration reused an old one
   (for sensitivities; :meth:`LoadPath.linear_response` uses the last factorisation);
3. on divergence (no convergence in ``max_iterations``, or ``give_up_after`` fresh iterations
   in a row without a new lowest residual, or inverted elements) goes back to the
   last converged state, re-evaluates its tangent and halves the increment, down to
   ``min_increment``; then raises :class:`~workbench.errors.SolverError` naming the
   step, the load factor and the residual.

Convergence: ||r_u,free|| <= rtol * max(||r_u,fixed||, force_floor_N) and, for the pressure
equations, ||r_p|| <= rtol * V (V: the model volume); or, below ``loose_factor`` (100) x rtol,
when an iteration on a fresh tangent no longer halves the residual (the round-off floor of stiff
cords in soft rubber). Such a step is *loose*: accepted above rtol. Every loose step is flagged
(:attr:`IterationLog.loose` on its accepting iteration, :attr:`SolveLog.loose_steps` with its
residual, ``loose_steps`` in :meth:`SolveLog.summary`) so a result can say so; with
``loose_factor = 1`` none is accepted and the step is cut back instead.
Linear multi-point constraints (:class:`Tie`) are eliminated: x_free = T z.
Linear solves: the element pressures condensed out (:class:`CondensedSolver`), then MKL pardiso:
real symmetric indefinite when the system says its tangent is symmetric (``system.symmetric``,
e.g. FEModel) and every Extra hook does too (a follower pressure closed by fixed nodes),
otherwise real non-symmetric (follower pressure on an open surface,
friction); symbolic analysis done once per sparsity pattern and reused over all iterations and
steps.
"""

from __future__ import annotations

import dataclasses
import time
from typing import Callable, Sequence

import numpy as np
import scipy.sparse as sp

from ..errors import SolverError
from ..records import Record
from .kernel import InvertedElementError
from .linear import CondensedSolver, GrowingPattern, Submatrix


@dataclasses.dataclass(frozen=True)
class Dirichlet:
    """Prescribed displacement of one component at ``nodes``: ``load_factor * value_m``."""

    nodes: np.ndarray
    component: int
    value_m: float | np.ndarray = 0.0


@dataclasses.dataclass(frozen=True)
class Tie:
    """Linear multi-point constraint ``x[dofs] = coefficients * x[master]`` (full-vector dof
    indices; the master must be free): homogeneous-strain patches, symmetry and cyclic faces."""

    dofs: np.ndarray
    master: int
    coefficients: np.ndarray


@dataclasses.dataclass(frozen=True)
class Extra:
    """Extra nodal forces and stiffness added to the residual and tangent at each iteration:
    ``fn(x, load_factor) -> (r_extra (n,), K_extra (n, n) sparse or None)``; ``symmetric``:
    K_extra is always symmetric on the free DOFs of the path (a follower load's is not, unless
    fixed nodes close its surface: :meth:`~workbench.fe.pressure.FollowerPressure.extra`)."""

    fn: Callable
    symmetric: bool = False


@dataclasses.dataclass(frozen=True)
class NewtonOptions:
    rtol: float = 1e-6
    force_floor_N: float = 1e-6
    max_iterations: int = 12
    line_search_steps: int = 5
    min_increment: float = 1.0 / 1024
    first_increment: float = 1.0            # first trial increment as a fraction of a step
    growth: float = 4.0                     # line search: accept ||r|| up to growth x before
    reuse_below: float | None = 100.0       # keep the factored tangent once ||r|| <= this x rtol
    loose_factor: float = 100.0             # accept a stalled fresh-tangent step below this x rtol
    give_up_after: int | None = None        # fail a step after this many fresh iterations in a
                                            # row that do not lower its best residual


@dataclasses.dataclass(frozen=True)
class IterationLog(Record):
    step: int
    load_factor: float
    iteration: int
    residual_rel: float
    line_search: float
    assembly_s: float
    solve_s: float                          # factorisation and back-substitution
    tangent: bool = True                    # a fresh tangent was evaluated and factored
    loose: bool = False                     # this iteration accepted its step above rtol
    factor_s: float = 0.0                   # of solve_s: the factorisation (condensation included)


@dataclasses.dataclass(frozen=True)
class LooseStep(Record):
    """A step accepted above the tolerance: its residual no longer halved on a fresh tangent
    and was below ``loose_factor`` x rtol (see the module docstring)."""

    step: int
    load_factor: float
    residual_rel: float
    rtol: float

    @property
    def ratio(self) -> float:
        """residual_rel / rtol: how far above the tolerance the step was accepted (1..100)."""
        return self.residual_rel / self.rtol


@dataclasses.dataclass(frozen=True)
class SolveLog(Record):
    """What the solve did: every Newton iteration, the cut-backs, the time split, and the steps
    accepted above the tolerance (``loose_steps``)."""

    n_dofs: int
    iterations: tuple[IterationLog, ...] = ()
    cutbacks: int = 0
    loose_steps: tuple[LooseStep, ...] = ()

    @property
    def n_iterations(self) -> int:
        return len(self.iterations)

    @property
    def assembly_s(self) -> float:
        return float(sum(i.assembly_s for i in self.iterations))

    @property
    def solve_s(self) -> float:
        return float(sum(i.solve_s for i in self.iterations))

    def summary(self) -> dict:
        n = max(self.n_iterations, 1)
        return {"n_dofs": self.n_dofs, "newton_iterations": self.n_iterations,
                "tangents": int(sum(i.tangent for i in self.iterations)),
                "cutbacks": self.cutbacks, "assembly_s_per_iteration": self.assembly_s / n,
                "solve_s_per_iteration": self.solve_s / n,
                "loose_steps": [dict(s.to_dict(), ratio=s.ratio) for s in self.loose_steps]}


def _is_inverted(exc: Exception) -> bool:
    """An inverted element: ours (InvertedElementError) or SfePy's "warp" ValueError."""
    return isinstance(exc, InvertedElementError) or (isinstance(exc, ValueError)
                                                      and "warp" in str(exc))


class LoadPath:
    """Displacement-controlled quasi-static path of a system under :class:`Dirichlet` BCs."""

    def __init__(self, system, bcs: Sequence[Dirichlet], extra: Extra | None = None,
                 options: NewtonOptions = NewtonOptions(), volume_m3: float = 1.0,
                 n_u: int | None = None, ties: Sequence[Tie] = (), rate: Callable | None = None):
        self.system = system
        self.extra = extra
        self.rate = rate
        self.options = options
        self.volume_m3 = volume_m3
        n = system.n_dofs
        self.n_u = n if n_u is None else n_u
        fixed, values = [], []
        for bc in bcs:
            idx = 3 * np.asarray(bc.nodes, int) + bc.component
            fixed.append(idx)
            values.append(np.broadcast_to(np.asarray(bc.value_m, float), idx.shape))
        fixed_all = np.concatenate(fixed) if fixed else np.zeros(0, int)
        final = np.concatenate(values) if values else np.zeros(0)
        self.fixed, first = np.unique(fixed_all, return_index=True)
        self.final = final[first]
        mask = np.ones(n, bool)
        mask[self.fixed] = False
        self.free = np.flatnonzero(mask)
        self.T = self._tie_operator(ties)
        kept = self.free if self.T is None else self.free[self._kept]
        self.z_u = np.flatnonzero(kept < self.n_u)
        self.z_p = np.flatnonzero(kept >= self.n_u)
        self.symmetric = bool(getattr(system, "symmetric", False)
                              and (extra is None or extra.symmetric))
        self.linear = CondensedSolver(self.z_p, len(kept), self.symmetric)
        self._Kff = Submatrix(self.free, self.free)
        self._pattern = GrowingPattern()
        self.x = np.zeros(n)
        self.load_factor = 0.0
        self._K = None
        self._stale = False             # the factored tangent predates the converged state
        self.log: list[IterationLog] = []
        self.loose: list[LooseStep] = []
        self.cutbacks = 0
        self.step = 0

    def _tie_operator(self, ties):
        """T (n_free x n_kept): x_free = T z, identity on kept DOFs, ties on dependent ones."""
        if not ties:
            return None

        pos = -np.ones(self.system.n_dofs, int)
        pos[self.free] = np.arange(len(self.free))
        dependent = np.concatenate([np.asarray(t.dofs, int) for t in ties])
        if (pos[dependent] < 0).any() or (pos[[t.master for t in ties]] < 0).any():
            raise ValueError("tied DOFs and their masters must not be fixed")
        self._kept = np.setdiff1d(np.arange(len(self.free)), pos[dependent])
        col = -np.ones(len(self.free), int)
        col[self._kept] = np.arange(len(self._kept))
        rows, cols, vals = list(self._kept), list(col[self._kept]), [1.0] * len(self._kept)
        for t in ties:
            d = pos[np.asarray(t.dofs, int)]
            rows += list(d)
            cols += [col[pos[t.master]]] * len(d)
            vals += list(np.broadcast_to(np.asarray(t.coefficients, float), d.shape))
        return sp.csr_matrix((vals, (rows, cols)), shape=(len(self.free), len(self._kept)))

    def _reduce(self, r_free):
        return r_free if self.T is None else self.T.T @ r_free

    def _reduce_matrix(self, K_ff):
        return K_ff if self.T is None else (self.T.T @ K_ff @ self.T).tocsr()

    def _expand(self, dz):
        return dz if self.T is None else self.T @ dz

    # -- assembled quantities ------------------------------------------------------------
    def _residual(self, x, lam):
        r = self.system.residual(x)
        if self.extra is not None:
            r_extra, _ = self.extra.fn(x, lam)
            r = r + r_extra
        return r

    def _tangent(self, x, lam):
        K = self.system.tangent(x)
        if self.extra is not None:
            _, K_extra = self.extra.fn(x, lam)
            if K_extra is not None:
                K = K + K_extra
        return self._pattern(K)

    def _error(self, r) -> float:
        rz = self._reduce(r[self.free])
        scale = max(np.linalg.norm(r[self.fixed]), self.options.force_floor_N)
        err = np.linalg.norm(rz[self.z_u]) / scale
        if len(self.z_p):
            err = max(err, np.linalg.norm(rz[self.z_p]) / self.volume_m3)
        return float(err)

    def reactions_N(self, r: np.ndarray | None = None) -> np.ndarray:
        """Full-vector nodal reaction forces (zero on free DOFs) at the current state."""
        r = self._residual(self.x, self.load_factor) if r is None else r
        out = np.zeros_like(r)
        out[self.fixed] = r[self.fixed]
        return out

    # -- the path --------------------------------------------------------------------------
    def advance(self, target: float) -> None:
        """Converge at load factor ``target`` (cutting the increment back as needed)."""
        increment = (target - self.load_factor) * self.options.first_increment
        while self.load_factor < target - 1e-12:
            lam = min(self.load_factor + increment, target)
            saved = (self.x.copy(), self.load_factor)
            if self._try_step(lam):
                self.step += 1
                increment = min(2 * increment, target - self.load_factor) or increment
                continue
            self.x, self.load_factor = saved
            self._K = None      # the next predictor starts from the converged state's tangent
            increment /= 2
            self.cutbacks += 1
            if increment < self.options.min_increment * max(target, 1e-12):
                raise SolverError(f"Newton did not converge at step {self.step + 1}, load "
                                  f"factor {lam:.6g} (last relative residual "
                                  f"{self._last_err:.3g}) after {self.cutbacks} cut-backs")

    def _try_step(self, lam: float) -> bool:
        o = self.options
        x = self.x.copy()
        du_c = (lam - self.load_factor) * self.final
        if self._K is None:            # the reference state is the first converged state
            self._factor_converged()
        if len(self.fixed) or self.rate is not None:
            load = np.zeros(len(x))
            if len(self.fixed):
                load += self._K[:, self.fixed] @ du_c
            if self.rate is not None:
                load += self.rate(self.x, self.load_factor) * (lam - self.load_factor)
            x[self.free] -= self._expand(self.linear.solve(self._reduce(load[self.free])))
        x[self.fixed] = lam * self.final
        self._last_err = np.inf
        try:
            r = self._residual(x, lam)
        except ValueError as exc:
            if not _is_inverted(exc):
                raise
            x = self.x.copy()
            x[self.fixed] = lam * self.final
            try:
                r = self._residual(x, lam)
            except ValueError as exc2:
                if _is_inverted(exc2):
                    return False
                raise
        err = self._error(r)
        fresh_iterations = iteration = without_progress = 0
        best = err
        reuse = False
        while fresh_iterations < o.max_iterations:
            iteration += 1
            t0 = time.perf_counter()
            if not reuse:
                K = self._tangent(x, lam)
                Kzz = self._reduce_matrix(self._Kff(K))
            t1 = time.perf_counter()
            if not reuse:
                self.linear.factor(Kzz)
                self._K = K
                fresh_iterations += 1
            t_factor = time.perf_counter()
            dx = self._expand(self.linear.solve(-self._reduce(r[self.free])))
            t2 = time.perf_counter()
            alpha, norm0 = 1.0, np.linalg.norm(self._reduce(r[self.free]))
            for _ in range(1 if reuse else o.line_search_steps):
                trial = x.copy()
                trial[self.free] += alpha * dx
                try:
                    r_trial = self._residual(trial, lam)
                    if np.linalg.norm(self._reduce(r_trial[self.free])) <= o.growth * norm0 \
                            or alpha < 0.1:
                        break
                except ValueError as exc:
                    if not _is_inverted(exc):
                        raise
                    r_trial = None
                alpha /= 2
            t3 = time.perf_counter()
            err_trial = np.inf if r_trial is None else self._error(r_trial)
            self.log.append(IterationLog(step=self.step + 1, load_factor=lam, iteration=iteration,
                                         residual_rel=err_trial, line_search=alpha,
                                         assembly_s=(t1 - t0) + (t3 - t2), solve_s=t2 - t1,
                                         tangent=not reuse, factor_s=t_factor - t1))
            if reuse and not err_trial <= 0.5 * err:
                reuse = False        # the old tangent no longer contracts: discard, refresh
                continue
            if r_trial is None:
                self._last_err = err
                return False
            stalled = not reuse and err_trial <= o.loose_factor * o.rtol and err_trial > 0.5 * err
            x, r, err = trial, r_trial, err_trial
            self._last_err = err
            if err <= o.rtol or stalled:     # stalled: the round-off floor of a fresh tangent
                if err > o.rtol:
                    self.log[-1] = dataclasses.replace(self.log[-1], loose=True)
                    self.loose.append(LooseStep(self.step + 1, lam, err, o.rtol))
                self.x, self.load_factor = x, lam
                self._r = r
                self._stale = reuse
                return True
            if not np.isfinite(err):
                return False
            if not reuse:
                without_progress = 0 if err < best else without_progress + 1
                if o.give_up_after is not None and without_progress >= o.give_up_after:
                    return False
            best = min(best, err)
            reuse = o.reuse_below is not None and err <= o.reuse_below * o.rtol
        return False

    def solve_log(self) -> SolveLog:
        return SolveLog(n_dofs=self.system.n_dofs, iterations=tuple(self.log),
                        cutbacks=self.cutbacks, loose_steps=tuple(self.loose))

    def refresh_tangent(self) -> None:
        """Evaluate and factor the tangent at the converged state if the last iteration reused
        an older one, so that :meth:`linear_response` and :meth:`tangent_now` are exact there
        (parameter sensitivities)."""
        if self._stale:
            self._factor_converged()

    def _factor_converged(self) -> None:
        """Evaluate (the residual first: SfePy's tangent reuses its stresses) and factor the
        tangent at the converged state."""
        self._residual(self.x, self.load_factor)
        self._K = self._tangent(self.x, self.load_factor)
        self.linear.factor(self._reduce_matrix(self._Kff(self._K)))
        self._stale = False

    def linear_response(self, dr: np.ndarray) -> np.ndarray:
        """dx (full vector, zero on fixed DOFs) with K_ff dx_f = -dr_f at the converged state:
        the first-order response to a residual perturbation dr (parameter sensitivities)."""
        dx = np.zeros_like(dr)
        dx[self.free] = -self._expand(self.linear.solve(self._reduce(dr[self.free])))
        return dx

    def tangent_now(self):
        """The full tangent of the last Newton iteration (at, or next to, the converged state)."""
        return self._K

    def residual_now(self) -> np.ndarray:
        """Residual at the last converged state (reactions on the fixed DOFs)."""
        return self._r
