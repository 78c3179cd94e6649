"""Steps accepted above the tolerance ("loose" steps) are flagged in the solve log, its JSON
summary and SolveLog.loose_steps, with their residuals; loose_factor = 1 accepts none.

The system: DOF 0 pulled to x0 (fixed), DOF 1 tied to it and to the ground by springs k, so
x1 = x0 / 2 and the reaction is k x0 / 2. Its tangent overstates K_11 by OVERSTATE (a tangent
that misses a softening term): Newton converges linearly, each iteration multiplying the
residual by 1 - 1 / OVERSTATE = 0.545 > 1/2, so no fresh tangent ever halves it and the first
iteration below loose_factor x rtol is accepted loose."""

import json

import numpy as np
import pytest
import scipy.sparse as sp

from workbench.fe.solver import Dirichlet, LoadPath, NewtonOptions
from workbench.records import to_plain

K = 1000.0
OVERSTATE = 2.2
RATE = 1 - 1 / OVERSTATE
RTOL = 1e-6


class InexactTangent:
    n_dofs = 2

    def residual(self, x):
        return np.array([K * (x[0] - x[1]), K * (2 * x[1] - x[0])])

    def tangent(self, x):
        return sp.csr_matrix(np.array([[K, -K], [-K, 2 * K * OVERSTATE]]))


def _solve(loose_factor):
    path = LoadPath(InexactTangent(), [Dirichlet(np.array([0]), 0, 1.0)],
                    options=NewtonOptions(rtol=RTOL, max_iterations=40, loose_factor=loose_factor))
    for lam in (0.5, 1.0):
        path.advance(lam)
    return path


def test_every_loose_step_is_flagged_with_its_residual():
    path = _solve(loose_factor=100.0)
    log = path.solve_log()
    assert [s.load_factor for s in log.loose_steps] == [0.5, 1.0]
    for s in log.loose_steps:
        # accepted at the first iteration below 100 rtol: between RATE x 100 rtol and 100 rtol
        assert RATE * 100 * RTOL * 0.999 <= s.residual_rel <= 100 * RTOL
        assert 100 * RATE * 0.999 <= s.ratio <= 100
        flagged = [i for i in log.iterations if i.loose and i.step == s.step]
        assert len(flagged) == 1 and flagged[0].residual_rel == s.residual_rel and flagged[0].tangent
    assert sum(i.loose for i in log.iterations) == 2
    summary = json.loads(json.dumps(to_plain(log.summary()), allow_nan=False))
    assert [s["load_factor"] for s in summary["loose_steps"]] == [0.5, 1.0]
    assert summary["loose_steps"][1]["residual_rel"] == log.loose_steps[1].residual_rel
    assert summary["loose_steps"][1]["ratio"] == pytest.approx(log.loose_steps[1].ratio)
    # the state carries the loose residual: x1 off x0/2 by about residual x reaction / (2k)
    off = abs(path.x[1] - 0.5)
    assert off == pytest.approx(log.loose_steps[1].residual_rel * (K / 2) / (2 * K), rel=1e-3)


def test_loose_factor_one_accepts_no_step_above_rtol():
    path = _solve(loose_factor=1.0)
    log = path.solve_log()
    assert log.loose_steps == () and log.summary()["loose_steps"] == []
    last = {i.step: i.residual_rel for i in log.iterations}   # each step's final iteration
    assert all(r <= RTOL for r in last.values())
    assert abs(path.x[1] - 0.5) <= RTOL * (K / 2) / (2 * K)
