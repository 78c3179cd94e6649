"""Prony series: recovery from relaxation and DMA data, constraints, table 7.1 round trip."""

import numpy as np
import pytest

from workbench.errors import InputError
from workbench.materials.viscoelastic import (PronySeries, fit_dma, fit_relaxation, prony_dma,
                                              prony_relaxation, read_table, write_table)

G = (0.322, 0.125, 0.0893)          # table 7.1
TAU = (1.86e-5, 1.81e-4, 1.60e-3)


def test_relaxation_limits():
    assert prony_relaxation(0.0, G, TAU) == pytest.approx(1.0)
    assert prony_relaxation(1e3, G, TAU) == pytest.approx(1 - sum(G))


def test_dma_limits_and_kramers_kronig_consistency():
    s0, l0 = prony_dma(1e-9, G, TAU, 2e6)
    sinf, linf = prony_dma(1e12, G, TAU, 2e6)
    assert s0 == pytest.approx(2e6 * (1 - sum(G)), rel=1e-6) and sinf == pytest.approx(2e6, rel=1e-6)
    assert l0 < 1e-6 * 2e6 and linf < 1e-6 * 2e6
    # single term: loss peaks at w tau = 1 with value G0 g / 2
    w = np.logspace(2, 7, 2001)
    _, loss = prony_dma(w, (0.3,), (1e-4,), 1.0)
    assert w[np.argmax(loss)] == pytest.approx(1e4, rel=0.02)
    assert loss.max() == pytest.approx(0.15, rel=1e-4)


def test_fit_relaxation_recovers_table_7_1():
    rng = np.random.default_rng(7)
    t = np.logspace(-7, -1, 80)
    y = prony_relaxation(t, G, TAU) + rng.normal(0, 5e-4, t.size)
    s = fit_relaxation(t, y, terms=3)
    np.testing.assert_allclose(s.g, G, rtol=0.05)
    np.testing.assert_allclose(s.tau_s, TAU, rtol=0.1)
    assert all(e is not None for e in s.g_stderr)
    assert np.all(np.diff(s.tau_s) > 0) and sum(s.g) < 1


def test_fit_dma_recovers_G0_and_terms():
    f = np.logspace(0, 5, 40)
    Gs, Gl = prony_dma(2 * np.pi * f, G, TAU, 2.0e6)
    rng = np.random.default_rng(8)
    s = fit_dma(f, Gs * (1 + 0.002 * rng.standard_normal(40)), Gl * (1 + 0.002 * rng.standard_normal(40)))
    assert s.instantaneous_modulus_Pa == pytest.approx(2.0e6, rel=0.01)
    np.testing.assert_allclose(s.g, G, rtol=0.05)
    np.testing.assert_allclose(s.tau_s, TAU, rtol=0.1)


def test_constraints_and_table_round_trip(tmp_path):
    with pytest.raises(InputError, match="sum < 1"):
        PronySeries((0.6, 0.5), (1e-3, 1e-2))
    with pytest.raises(InputError, match="increasing"):
        PronySeries((0.1, 0.1), (1e-2, 1e-3))
    s = PronySeries(G, TAU)
    p = write_table(s, tmp_path / "prony.csv")
    assert p.read_text().splitlines()[0] == "term,g_i,tau_i_s"
    back = read_table(p)
    np.testing.assert_allclose(back.g, G)
    np.testing.assert_allclose(back.tau_s, TAU)
    (tmp_path / "bad.csv").write_text("term,g_i,tau_i_s\n1,0.3,abc\n")
    with pytest.raises(InputError, match=r"bad.csv:2: expected"):
        read_table(tmp_path / "bad.csv")
