"""Incompressible isotropic hyperelastic models and their homogeneous-mode stresses.

Each model is a strain energy W per unit reference volume, written as a small pure function
whose keyword names are its parameters (SI: Pa), so the same names serve the fit, the material
card, the FE term and the report. For incompressible deformation (eq. 4.9, lambda1 lambda2
lambda3 = 1) the principal Kirchhoff (= Cauchy) stresses are, up to the pressure p,

    tau_i = lambda_i dW/dlambda_i                                 (eqs. 4.14-4.19)

and with the free surface normal to direction 3 (sigma_3 = 0) the nominal stress in the loading
direction is T_1 = (tau_1 - tau_3) / lambda_1 (eq. 4.15). The homogeneous modes are

    uniaxial     (lambda, lambda^-1/2, lambda^-1/2)   T = 2 (lambda - lambda^-2) (W1 + W2/lambda)
    planar       (lambda, 1, 1/lambda)                T = 2 (lambda - lambda^-3) (W1 + W2)
    equibiaxial  (lambda, lambda, lambda^-2)          T = 2 (lambda - lambda^-5) (W1 + lambda^2 W2)

(eqs. 4.22, 4.24, 4.27 for uniaxial), with I1 = sum lambda_i^2 (eq. 4.5), I2 = sum lambda_i^-2
(eq. 4.6, valid for J = 1), W1 = dW/dI1, W2 = dW/dI2.

Models: neo-Hookean (eq. 4.20), Mooney-Rivlin (eq. 4.23), Yeoh (eq. 4.26), the generalised
polynomial of order 2 (``polynomial2``: C10, C01, C20, C11, C02; initial shear modulus
2 (C10 + C01) like Mooney-Rivlin), Ogden N = 1..3
(Ogden 1972: W = sum mu_p/alpha_p (lambda1^alpha_p + lambda2^alpha_p + lambda3^alpha_p - 3),
initial shear modulus sum mu_p alpha_p / 2), Arruda-Boyce (eight-chain, five-term series as in
Abaqus), Gent (W = -mu Jm/2 ln(1 - (I1 - 3)/Jm)).
"""

from __future__ import annotations

import dataclasses
from typing import Callable

import numpy as np

from ..errors import InputError

MODES = ("uniaxial", "planar", "equibiaxial")


def mode_stretches(mode: str, stretch):
    """Principal stretches (l1, l2, l3) of a homogeneous incompressible mode."""
    lam = np.asarray(stretch, dtype=float)
    if mode == "uniaxial":
        return lam, lam**-0.5, lam**-0.5
    if mode == "planar":
        return lam, np.ones_like(lam), 1.0 / lam
    if mode == "equibiaxial":
        return lam, lam, lam**-2
    raise InputError(f"unknown deformation mode '{mode}' (expected one of {', '.join(MODES)})")


# --- the polynomial family: W(I1, I2) = sum C_ij (I1 - 3)^i (I2 - 3)^j -----------------------
# neo-Hookean (eq. 4.20), Mooney-Rivlin (eq. 4.23), Yeoh (eq. 4.26) and the generalised
# polynomial of order 2 are members: each is its tuple of (parameter, i, j) terms, and that one
# definition gives the fit its W and (W1, W2) and the FE kernel its coefficients C_ij
# (:func:`polynomial_coefficients`; the kernel evaluates W in the isochoric invariants).

POLYNOMIAL_TERMS: dict[str, tuple[tuple[str, int, int], ...]] = {
    "neo_hookean": (("C10", 1, 0),),
    "mooney_rivlin": (("C10", 1, 0), ("C01", 0, 1)),
    "yeoh": (("C10", 1, 0), ("C20", 2, 0), ("C30", 3, 0)),
    "polynomial2": (("C10", 1, 0), ("C01", 0, 1), ("C20", 2, 0), ("C11", 1, 1), ("C02", 0, 2)),
}
POLYNOMIAL_ORDER = 3          # the largest i or j any member uses (the kernel's array size - 1)


def _polynomial_energy(terms):
    def W(I1, I2, **p):
        x1, x2 = I1 - 3.0, I2 - 3.0
        return sum(p[name] * x1**i * x2**j for name, i, j in terms) + 0.0 * x1

    def dW(I1, I2, **p):
        x1, x2 = I1 - 3.0, I2 - 3.0
        W1 = sum(i * p[name] * x1 ** (i - 1) * x2**j for name, i, j in terms if i) + 0.0 * x1
        W2 = sum(j * p[name] * x1**i * x2 ** (j - 1) for name, i, j in terms if j) + 0.0 * x2
        return W1, W2

    return W, dW


def polynomial_coefficients(model: str, params: dict) -> np.ndarray | None:
    """C_ij ((order + 1) x (order + 1), Pa) of a member of the polynomial family, else None."""
    terms = POLYNOMIAL_TERMS.get(get_model(model).name)
    if terms is None:
        return None
    C = np.zeros((POLYNOMIAL_ORDER + 1,) * 2)
    for name, i, j in terms:
        C[i, j] = float(params[name])
    return C


_AB_C = (0.5, 1.0 / 20.0, 11.0 / 1050.0, 19.0 / 7000.0, 519.0 / 673750.0)


def arruda_boyce(I1, I2, *, mu, lambda_m):
    """W = mu sum_i C_i / lambda_m^(2i-2) (I1^i - 3^i), i = 1..5 (Arruda & Boyce 1993)."""
    return mu * sum(c / lambda_m ** (2 * i) * (I1 ** (i + 1) - 3.0 ** (i + 1))
                    for i, c in enumerate(_AB_C))


def arruda_boyce_d(I1, I2, *, mu, lambda_m):
    W1 = mu * sum((i + 1) * c / lambda_m ** (2 * i) * I1**i for i, c in enumerate(_AB_C))
    return W1, 0.0 * I1


def gent(I1, I2, *, mu, Jm):
    """W = -(mu Jm / 2) ln(1 - (I1 - 3)/Jm) (Gent 1996); finite only for I1 - 3 < Jm."""
    with np.errstate(invalid="ignore", divide="ignore"):
        return -0.5 * mu * Jm * np.log(1.0 - (I1 - 3.0) / Jm)


def gent_d(I1, I2, *, mu, Jm):
    with np.errstate(invalid="ignore", divide="ignore"):
        arg = 1.0 - (I1 - 3.0) / Jm
        return np.where(arg > 0, 0.5 * mu / arg, np.nan), 0.0 * I1


# --- Ogden: principal-stretch energy --------------------------------------------------------

def ogden(l1, l2, l3, **p):
    """W = sum_p mu_p / alpha_p (l1^a_p + l2^a_p + l3^a_p - 3)  (Ogden 1972)."""
    n = len(p) // 2
    return sum(p[f"mu{k}"] / p[f"alpha{k}"] * (l1 ** p[f"alpha{k}"] + l2 ** p[f"alpha{k}"]
                                               + l3 ** p[f"alpha{k}"] - 3.0) for k in range(1, n + 1))


def ogden_tau(l1, l2, l3, **p):
    """tau_i = lambda_i dW/dlambda_i = sum_p mu_p lambda_i^alpha_p."""
    n = len(p) // 2
    return tuple(sum(p[f"mu{k}"] * li ** p[f"alpha{k}"] for k in range(1, n + 1)) for li in (l1, l2, l3))


@dataclasses.dataclass(frozen=True)
class Model:
    """A hyperelastic model: its parameter names (SI), energy and principal stresses.

    ``energy(l1, l2, l3, **params)`` is W; ``kirchhoff(l1, l2, l3, **params)`` the principal
    Kirchhoff stresses up to the pressure; ``shear_modulus(**params)`` the initial shear modulus.
    ``scales`` gives each parameter's kind ("modulus", "exponent", "stretch", "invariant"), which
    the fit uses for starting values and bounds.
    """

    name: str
    parameters: tuple[str, ...]
    energy: Callable
    kirchhoff: Callable
    shear_modulus: Callable
    scales: dict[str, str]
    invariant_energy: Callable | None = None     # W(I1, I2), for invariant-based models
    invariant_derivatives: Callable | None = None  # (W1, W2)

    def check(self, params: dict) -> dict:
        missing = [n for n in self.parameters if n not in params]
        extra = [n for n in params if n not in self.parameters]
        if missing or extra:
            raise InputError(f"model {self.name} takes parameters {', '.join(self.parameters)}"
                             + (f"; missing {', '.join(missing)}" if missing else "")
                             + (f"; unknown {', '.join(extra)}" if extra else ""))
        return {n: float(params[n]) for n in self.parameters}

    def strain_energy(self, mode: str, stretch, **params):
        return self.energy(*mode_stretches(mode, stretch), **params)

    def nominal_stress(self, mode: str, stretch, **params):
        """T_1 = (tau_1 - tau_3) / lambda_1 in a homogeneous mode (eq. 4.15-4.17)."""
        l1, l2, l3 = mode_stretches(mode, stretch)
        t1, _, t3 = self.kirchhoff(l1, l2, l3, **params)
        return (t1 - t3) / l1

    def log_strain_hessian(self, eps1, eps2, **params):
        """Hessian of W(e^eps1, e^eps2, e^-(eps1+eps2)) in the principal log strains.

        Its first derivatives are the stress differences sigma_a - sigma_3; Drucker stability
        (d sigma : d eps > 0) holds where this 2x2 matrix is positive definite. The derivatives
        of the analytic stresses are taken by central differences (h = 1e-6).
        """
        h = 1e-6

        def stress_diff(e1, e2):
            l1, l2, l3 = np.exp(e1), np.exp(e2), np.exp(-e1 - e2)
            t1, t2, t3 = self.kirchhoff(l1, l2, l3, **params)
            return t1 - t3, t2 - t3

        a1, b1 = stress_diff(eps1 + h, eps2)
        a0, b0 = stress_diff(eps1 - h, eps2)
        c1, d1 = stress_diff(eps1, eps2 + h)
        c0, d0 = stress_diff(eps1, eps2 - h)
        D11, D21 = (a1 - a0) / (2 * h), (b1 - b0) / (2 * h)
        D12, D22 = (c1 - c0) / (2 * h), (d1 - d0) / (2 * h)
        return D11, 0.5 * (D12 + D21), D22


def _invariant_model(name, parameters, W, dW, shear_modulus, scales) -> Model:
    def energy(l1, l2, l3, **p):
        return W(l1**2 + l2**2 + l3**2, l1**-2 + l2**-2 + l3**-2, **p)

    def kirchhoff(l1, l2, l3, **p):
        W1, W2 = dW(l1**2 + l2**2 + l3**2, l1**-2 + l2**-2 + l3**-2, **p)
        return tuple(2.0 * W1 * li**2 - 2.0 * W2 * li**-2 for li in (l1, l2, l3))

    return Model(name, parameters, energy, kirchhoff, shear_modulus, scales, W, dW)


def _ab_shear(mu, lambda_m):
    x = 1.0 / lambda_m**2
    return mu * (1 + 3 / 5 * x + 99 / 175 * x**2 + 513 / 875 * x**3 + 42039 / 67375 * x**4)


def _ogden_model(n: int) -> Model:
    names = tuple(x for k in range(1, n + 1) for x in (f"mu{k}", f"alpha{k}"))
    return Model(
        f"ogden{n}", names, ogden, ogden_tau,
        lambda **p: 0.5 * sum(p[f"mu{k}"] * p[f"alpha{k}"] for k in range(1, n + 1)),
        {x: ("modulus" if x.startswith("mu") else "exponent") for x in names})


MODELS: dict[str, Model] = {
    **{name: _invariant_model(name, tuple(t[0] for t in terms), *_polynomial_energy(terms),
                              lambda **p: 2.0 * (p["C10"] + p.get("C01", 0.0)),
                              {t[0]: "modulus" for t in terms})
       for name, terms in POLYNOMIAL_TERMS.items()},
    "arruda_boyce": _invariant_model("arruda_boyce", ("mu", "lambda_m"), arruda_boyce,
                                     arruda_boyce_d, _ab_shear,
                                     {"mu": "modulus", "lambda_m": "stretch"}),
    "gent": _invariant_model("gent", ("mu", "Jm"), gent, gent_d, lambda mu, Jm: mu,
                             {"mu": "modulus", "Jm": "invariant"}),
    **{f"ogden{n}": _ogden_model(n) for n in (1, 2, 3)},
}

ALIASES = {"neohookean": "neo_hookean", "neo-hookean": "neo_hookean", "mooney-rivlin": "mooney_rivlin",
           "mr": "mooney_rivlin", "polynomial": "polynomial2", "ogden": "ogden3", "arruda-boyce": "arruda_boyce", "ab": "arruda_boyce"}


def get_model(name: str) -> Model:
    key = ALIASES.get(name.lower(), name.lower())
    if key not in MODELS:
        raise InputError(f"unknown hyperelastic model '{name}' (known: {', '.join(MODELS)})")
    return MODELS[key]


def youngs_modulus(model: Model, **params) -> float:
    """E0 = 3 G0 for an incompressible solid; for Yeoh and neo-Hookean E0 = 6 C10 (eq. 7.1)."""
    return 3.0 * model.shear_modulus(**params)
