"""Rebar cords and St. Venant-Kirchhoff: the laws, and as SfePy terms (total Lagrangian).

Voigt storage as SfePy's: ``[11, 22, 33, 12, 13, 23]``; the Green strain is stored as tensor
components and the tangent modulus D acts on engineering strains (shear 2 E_12), so that
``dS = D dgamma``.

Rebar (the rebar-layer concept of eq. 4.29, Helnwein et al.): cords of modulus E, cross-section
A_c and spacing s embedded in a ply of thickness t add, per unit volume of their host elements,

    W = (1/2) k E_aa^2,   k = E A_c / (s t),   E_aa = a0 . E . a0
      = sum_i a_i^2 E_ii + 2 sum_{i<j} a_i a_j E_ij                    (factor 2 on shear!)
    S = k E_aa a0 (x) a0,  D = k omega omega^T,  omega = Voigt(a0 (x) a0)

with a0 the cord direction (unit, reference configuration) at each quadrature point; the
tension-only option sets S = 0 and D = 0 where E_aa < 0. (SfePy's own fibre terms drop the 2 on
the shear components, which is wrong for off-axis cords.)

St. Venant-Kirchhoff (linear elastic regions under large rotation):
``S = lambda tr(E) I + 2 mu E``.
"""

from __future__ import annotations

import numpy as np

_REGISTERED = False


def voigt_outer(direction: np.ndarray) -> np.ndarray:
    """omega = Voigt(a (x) a) = (a1^2, a2^2, a3^2, a1 a2, a1 a3, a2 a3) for a (..., 3)."""
    a = np.asarray(direction, float)
    return np.stack([a[..., 0] ** 2, a[..., 1] ** 2, a[..., 2] ** 2,
                     a[..., 0] * a[..., 1], a[..., 0] * a[..., 2], a[..., 1] * a[..., 2]], axis=-1)


def cord_strain(green_voigt: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """E_aa = a0 . E . a0 from the tensor-component Voigt Green strain (shear counted twice)."""
    w = np.array([1.0, 1.0, 1.0, 2.0, 2.0, 2.0])
    return np.sum(green_voigt * omega * w, axis=-1)


def rebar_stress(green_voigt, omega, stiffness_Pa, tension_only):
    """S = k E_aa omega (Voigt), zero for E_aa < 0 when tension-only."""
    eaa = cord_strain(green_voigt, omega)
    active = np.where(tension_only > 0.5, eaa > 0.0, True)
    return (stiffness_Pa * eaa * active)[..., None] * omega


def rebar_tangent(green_voigt, omega, stiffness_Pa, tension_only):
    """D = k omega omega^T (on engineering strains), zero for E_aa < 0 when tension-only."""
    eaa = cord_strain(green_voigt, omega)
    active = np.where(tension_only > 0.5, eaa > 0.0, True)
    return (stiffness_Pa * active)[..., None, None] * omega[..., :, None] * omega[..., None, :]


def svk_stress(green_voigt, lam_Pa, mu_Pa):
    """S = lambda tr(E) I + 2 mu E (Voigt, tensor shear components)."""
    tr = green_voigt[..., :3].sum(axis=-1)
    out = 2.0 * mu_Pa[..., None] * green_voigt
    out[..., :3] += (lam_Pa * tr)[..., None]
    return out


def svk_tangent(lam_Pa, mu_Pa):
    """D: lambda + 2 mu on the normal diagonal, lambda off it, mu on the shear diagonal."""
    shape = np.broadcast_shapes(np.shape(lam_Pa), np.shape(mu_Pa))
    D = np.zeros(shape + (6, 6))
    D[..., :3, :3] = np.asarray(lam_Pa)[..., None, None]
    for i in range(3):
        D[..., i, i] += 2.0 * mu_Pa
        D[..., 3 + i, 3 + i] = mu_Pa
    return D


def _qp(mat, n_el, n_qp):
    """A material array (n_el or 1, n_qp or 1, r, c) -> (n_el, n_qp, r*c)."""
    mat = np.asarray(mat)
    return np.broadcast_to(mat, (n_el, n_qp) + mat.shape[2:]).reshape(n_el, n_qp, -1)


def register() -> None:
    """Define and register ``dw_tl_rebar`` and ``dw_tl_he_svk`` (once)."""
    global _REGISTERED
    if _REGISTERED:
        return
    from sfepy.terms import register_term  # heavy (SfePy, seconds): only for the reference engine
    from sfepy.terms.terms_hyperelastic_tl import HyperElasticTLBase

    class RebarTLTerm(HyperElasticTLBase):
        r"""Rebar cords: S = k (a0.E.a0) a0 (x) a0 (module docstring).

        :Arguments: material_1 k [Pa], material_2 a0 (D, 1), material_3 tension-only flag.
        """

        name = "dw_tl_rebar"
        arg_types = ("material_1", "material_2", "material_3", "virtual", "state")
        arg_shapes = {"material_1": "1, 1", "material_2": "D, 1", "material_3": "1, 1",
                      "virtual": ("D", "state"), "state": "D"}
        family_data_names = ["green_strain"]
        geometries = ["3_8", "3_4"]

        def get_fargs(self, k, a0, flag, virtual, state, mode=None, term_mode=None,
                      diff_var=None, **kwargs):
            n_el, n_qp, _, _, _ = self.get_data_shape(state)
            a = _qp(a0, n_el, n_qp)
            pars = (_qp(k, n_el, n_qp)[..., 0], voigt_outer(a), _qp(flag, n_el, n_qp)[..., 0])
            return HyperElasticTLBase.get_fargs(self, pars, virtual, state, mode, term_mode,
                                                diff_var, **kwargs)

        @staticmethod
        def stress_function(out, pars, green_strain):
            k, omega, flag = pars
            out[...] = rebar_stress(green_strain[..., 0], omega, k, flag)[..., None]

        @staticmethod
        def tan_mod_function(out, pars, green_strain):
            k, omega, flag = pars
            out[...] = rebar_tangent(green_strain[..., 0], omega, k, flag)

    class SVKTLTerm(HyperElasticTLBase):
        r"""St. Venant-Kirchhoff: S = lambda tr(E) I + 2 mu E.

        :Arguments: material_1 lambda [Pa], material_2 mu [Pa].
        """

        name = "dw_tl_he_svk"
        arg_types = ("material_1", "material_2", "virtual", "state")
        arg_shapes = {"material_1": "1, 1", "material_2": "1, 1",
                      "virtual": ("D", "state"), "state": "D"}
        family_data_names = ["green_strain"]
        geometries = ["3_8", "3_4"]

        def get_fargs(self, lam, mu, virtual, state, mode=None, term_mode=None,
                      diff_var=None, **kwargs):
            n_el, n_qp, _, _, _ = self.get_data_shape(state)
            pars = (_qp(lam, n_el, n_qp)[..., 0], _qp(mu, n_el, n_qp)[..., 0])
            return HyperElasticTLBase.get_fargs(self, pars, virtual, state, mode, term_mode,
                                                diff_var, **kwargs)

        @staticmethod
        def stress_function(out, pars, green_strain):
            out[...] = svk_stress(green_strain[..., 0], *pars)[..., None]

        @staticmethod
        def tan_mod_function(out, pars, green_strain):
            out[...] = svk_tangent(*pars)

    register_term(RebarTLTerm)
    register_term(SVKTLTerm)
    _REGISTERED = True
