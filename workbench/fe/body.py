"""The body an FE model solves: a mesh, a material card per region, and rebar plies.

:class:`Body` is what the coupon and tire builders hand the FE layer; the coefficient arrays an
engine needs are derived from it here once (:func:`rubber_coefficients`, :func:`ply_arrays`),
so the compiled kernel (:mod:`~workbench.fe.kernel`) and the SfePy reference
(:mod:`~workbench.fe.sfepy_body`) read the same definitions.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..errors import InputError, NotBuiltError
from ..materials.card import MaterialCard
from ..materials.hyperelastic import POLYNOMIAL_TERMS, polynomial_coefficients
from .mesh import HexMesh


@dataclasses.dataclass(frozen=True, eq=False)
class RebarPly:
    """Cords in the host cells of ``region``: a rebar card (E, area_m2, spacing_m), the ply
    thickness t and the unit reference cord direction, one (3,) for all cells or (n_cells, 3)
    in the order of ``mesh.region_cells(region)``."""

    region: str
    card: MaterialCard
    thickness_m: float
    directions: np.ndarray
    tension_only: bool = False

    def __post_init__(self):
        if self.card.model != "rebar":
            raise InputError(f"ply in region '{self.region}': card '{self.card.name}' is "
                             f"{self.card.model}, expected a rebar card")
        if self.thickness_m <= 0:
            raise InputError(f"ply in region '{self.region}': thickness must be positive")

    @property
    def stiffness_Pa(self) -> float:
        """k = E A_c / (s t): cord stiffness per unit host volume (eq. 4.29, rebar layer)."""
        p = self.card.parameters
        return p["E"] * p["area_m2"] / (p["spacing_m"] * self.thickness_m)


@dataclasses.dataclass(frozen=True, eq=False)
class Body:
    mesh: HexMesh
    materials: dict[str, MaterialCard]       # region name -> matrix material
    plies: tuple[RebarPly, ...] = ()

    def __post_init__(self):
        missing = [r for r in self.mesh.region_names if r not in self.materials]
        if missing:
            raise InputError(f"no material for region(s) {', '.join(missing)}")


def rubber_coefficients(card: MaterialCard) -> np.ndarray:
    """C_ij (Pa) of W = sum C_ij (I1bar - 3)^i (I2bar - 3)^j for a card of the polynomial family
    (neo-Hookean, Mooney-Rivlin, Yeoh, polynomial2: :data:`~workbench.materials.hyperelastic.
    POLYNOMIAL_TERMS`, the fit's own definition); any other hyperelastic card is refused."""
    C = polynomial_coefficients(card.model, card.parameters)
    if C is None:
        raise InputError(f"material {card.name}: a {card.model} card is not usable by the FE "
                         f"(it takes {', '.join(POLYNOMIAL_TERMS)}; refit with one of them)")
    return C


def genyeoh_coefficients(card: MaterialCard) -> tuple[list[float], float]:
    """SfePy's terms for a polynomial card: (K1, K2, K3, m, p, q) of ``dw_tl_he_genyeoh`` (the
    I1bar powers) and kappa = 2 C01 of ``dw_tl_he_mooney_rivlin`` (S = kappa dI2bar/dC); cross
    and higher I2bar terms have no SfePy term."""
    C = rubber_coefficients(card)
    rest = C.copy()
    rest[1:4, 0] = rest[0, 1] = 0.0
    if np.any(rest):
        raise NotBuiltError(f"material {card.name}: the sfepy engine has no term for the "
                            f"{card.model} card's I1-I2 cross or higher I2 terms (use the kernel)")
    return [C[1, 0], C[2, 0], C[3, 0], 1.0, 2.0, 3.0], 2.0 * C[0, 1]


def ply_arrays(mesh: HexMesh, cells: np.ndarray, plies) -> tuple[np.ndarray, ...]:
    """Cord stiffness k (Pa), unit reference direction a0 and tension-only flag on ``cells``
    (sorted; k = 0 where no ply). One cord direction per cell: two plies in the same host
    cells are refused, never overwritten."""
    pos = np.searchsorted(cells, np.arange(mesh.n_cells))
    k = np.zeros(len(cells))
    a0 = np.tile([1.0, 0.0, 0.0], (len(cells), 1))
    flag = np.zeros(len(cells), bool)
    for ply in plies:
        host = pos[mesh.region_cells(ply.region)]
        if np.any(k[host] != 0):
            raise NotBuiltError(f"two plies in the host cells of region '{ply.region}' (give "
                                "each ply its own layer of elements)")
        d = np.broadcast_to(np.asarray(ply.directions, float), (len(host), 3))
        a0[host] = d / np.linalg.norm(d, axis=1, keepdims=True)
        k[host] = ply.stiffness_Pa
        flag[host] = ply.tension_only
    return k, a0, flag
