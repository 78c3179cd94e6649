"""Linear viscoelasticity as a Prony series (g_i, tau_i), fitted to relaxation or DMA data.

Dimensionless shear relaxation modulus (the form Abaqus and table 7.1 use):

    g_R(t) = G(t) / G0 = 1 - sum_i g_i (1 - exp(-t / tau_i))

and its frequency-domain counterpart for DMA (storage G', loss G''), with G0 the instantaneous
modulus and G_inf = G0 (1 - sum g_i):

    G'(w)  = G0 [1 - sum_i g_i + sum_i g_i w^2 tau_i^2 / (1 + w^2 tau_i^2)]
    G''(w) = G0 sum_i g_i w tau_i / (1 + w^2 tau_i^2)

Constraints: g_i >= 0, sum g_i < 1 (positive long-term modulus), 0 < tau_1 < tau_2 < ...
(ordering by construction: log tau_{i+1} = log tau_i + d_i with d_i > 0).
"""

from __future__ import annotations

import csv
import dataclasses
from pathlib import Path

import lmfit
import numpy as np

from ..errors import InputError
from ..records import Provenance, Record, write_atomic


@dataclasses.dataclass(frozen=True)
class PronySeries(Record):
    g: tuple[float, ...]
    tau_s: tuple[float, ...]
    g_stderr: tuple[float | None, ...] = ()
    tau_stderr_s: tuple[float | None, ...] = ()
    instantaneous_modulus_Pa: float | None = None   # G0, when fitted to DMA data in Pa
    rms_error: float | None = None                  # of the fitted ratio (relaxation) or of G', G'' / G0
    source: str = ""                                # "relaxation" | "dma" | "table"
    provenance: Provenance = dataclasses.field(default_factory=Provenance)

    def __post_init__(self):
        g, tau = np.asarray(self.g, float), np.asarray(self.tau_s, float)
        if len(g) != len(tau) or len(g) == 0:
            raise InputError("a Prony series needs as many g_i as tau_i, at least one")
        if np.any(g < 0) or g.sum() >= 1:
            raise InputError(f"Prony g_i must be >= 0 with sum < 1 (got {list(g)})")
        if np.any(tau <= 0) or np.any(np.diff(tau) <= 0):
            raise InputError(f"Prony tau_i must be positive and increasing (got {list(tau)})")

    def relaxation(self, t_s) -> np.ndarray:
        return prony_relaxation(t_s, self.g, self.tau_s)

    def moduli(self, omega_rad_s, G0: float = 1.0):
        return prony_dma(omega_rad_s, self.g, self.tau_s, G0)


def prony_relaxation(t_s, g, tau_s) -> np.ndarray:
    """g_R(t) = 1 - sum g_i (1 - exp(-t/tau_i))."""
    t = np.asarray(t_s, float)[..., None]
    return 1.0 - np.sum(np.asarray(g) * (1.0 - np.exp(-t / np.asarray(tau_s))), axis=-1)


def prony_dma(omega_rad_s, g, tau_s, G0: float = 1.0):
    """(G'(w), G''(w)) of a Prony series with instantaneous modulus G0."""
    wt = np.asarray(omega_rad_s, float)[..., None] * np.asarray(tau_s)
    g = np.asarray(g)
    storage = G0 * (1.0 - g.sum() + np.sum(g * wt**2 / (1 + wt**2), axis=-1))
    loss = G0 * np.sum(g * wt / (1 + wt**2), axis=-1)
    return storage, loss


def _params(n: int, t_lo: float, t_hi: float):
    p = lmfit.Parameters()
    logs = np.linspace(np.log(t_lo), np.log(t_hi), n + 2)[1:-1]
    for i in range(n):
        p.add(f"g{i + 1}", value=0.5 / n, min=0.0, max=1.0)
    p.add("logtau1", value=logs[0], min=np.log(t_lo) - 5, max=np.log(t_hi) + 5)
    for i in range(1, n):
        p.add(f"d{i + 1}", value=logs[i] - logs[i - 1], min=1e-3, max=30.0)
        p.add(f"logtau{i + 1}", expr=f"logtau{i} + d{i + 1}")
    p.add("gsum", expr=" + ".join(f"g{i + 1}" for i in range(n)), max=0.999)
    return p


def _unpack(params, n):
    g = np.array([params[f"g{i + 1}"].value for i in range(n)])
    tau = np.exp(np.array([params[f"logtau{i + 1}"].value for i in range(n)]))
    return g, tau


def _result(result, n, source, G0=None, prov=None) -> PronySeries:
    g, tau = _unpack(result.params, n)
    gs = tuple(result.params[f"g{i + 1}"].stderr for i in range(n))
    ts = tuple(None if result.params[f"logtau{i + 1}"].stderr is None
               else float(tau[i] * result.params[f"logtau{i + 1}"].stderr) for i in range(n))
    rms = float(np.sqrt(np.mean(result.residual**2)))
    return PronySeries(tuple(map(float, g)), tuple(map(float, tau)), gs, ts, G0, rms, source,
                       prov or Provenance())


def _check_terms(n: int):
    if not 1 <= n <= 12:
        raise InputError(f"--terms must be 1..12, got {n}")


def fit_relaxation(t_s, ratio, terms: int = 3, provenance: Provenance | None = None) -> PronySeries:
    """Fit g_i, tau_i to relaxation data G(t)/G0 (t > 0)."""
    _check_terms(terms)
    t, y = np.asarray(t_s, float), np.asarray(ratio, float)
    if len(t) < 2 * terms:
        raise InputError(f"{len(t)} relaxation points cannot determine {terms} Prony terms")
    pos = t[t > 0]
    params = _params(terms, pos.min(), pos.max())
    result = lmfit.minimize(lambda p: prony_relaxation(t, *_unpack(p, terms)) - y, params,
                            method="least_squares")
    return _result(result, terms, "relaxation", prov=provenance)


def fit_dma(frequency_Hz, storage_Pa, loss_Pa, terms: int = 3,
            provenance: Provenance | None = None) -> PronySeries:
    """Fit G0, g_i, tau_i to storage and loss moduli against frequency (relative residuals)."""
    _check_terms(terms)
    w = 2 * np.pi * np.asarray(frequency_Hz, float)
    Gs, Gl = np.asarray(storage_Pa, float), np.asarray(loss_Pa, float)
    if len(w) < terms + 1:
        raise InputError(f"{len(w)} DMA points cannot determine {terms} Prony terms")
    params = _params(terms, 1.0 / w.max(), 1.0 / w.min())
    params.add("G0", value=float(Gs.max()) * 1.1, min=float(Gs.max()) * 0.5)

    def residual(p):
        s, l = prony_dma(w, *_unpack(p, terms), p["G0"].value)
        return np.concatenate([(s - Gs) / Gs.max(), (l - Gl) / Gs.max()])

    result = lmfit.minimize(residual, params, method="least_squares")
    return _result(result, terms, "dma", float(result.params["G0"].value), provenance)


TABLE_HEADER = ("term", "g_i", "tau_i_s")


def write_table(series: PronySeries, path: str | Path) -> Path:
    """Table 7.1 form: one row per term i with g_i (dimensionless) and tau_i (s)."""
    lines = [",".join(TABLE_HEADER)] + [f"{i + 1},{g:.6g},{t:.6g}" for i, (g, t)
                                         in enumerate(zip(series.g, series.tau_s))]
    return write_atomic(path, "\n".join(lines) + "\n")


def read_table(path: str | Path) -> PronySeries:
    """Read the table 7.1 form written by :func:`write_table`."""
    path = Path(path)
    try:
        rows = list(csv.reader(path.read_text().splitlines()))
    except FileNotFoundError:
        raise InputError("Prony table not found", path=path) from None
    if not rows or tuple(h.strip() for h in rows[0]) != TABLE_HEADER:
        raise InputError(f"expected header {','.join(TABLE_HEADER)}", path=path, line=1)
    g, tau = [], []
    for n, r in enumerate(rows[1:], start=2):
        try:
            g.append(float(r[1]))
            tau.append(float(r[2]))
        except (ValueError, IndexError):
            raise InputError("expected term,g_i,tau_i_s numbers", path=path, line=n) from None
    try:
        return PronySeries(tuple(g), tuple(tau), source="table",
                           provenance=Provenance.of_files([path]))
    except InputError as exc:
        raise InputError(exc.message, path=path) from None
