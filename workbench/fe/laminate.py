"""Classical laminate theory (small strain) of rebar plies in a rubber matrix: the check of the
rebar term.

Ply (plane stress, axes x, y in the ply, cord angle theta from x):

    Q_ply = Q_rubber + k omega omega^T,   omega = (cos^2, sin^2, cos sin),   k = E A_c / (s t)

(the rebar layer of eq. 4.29 linearised: the cords carry stress only along themselves),
Q_rubber the plane-stress reduced stiffness of the isotropic matrix (E, nu from G and K):
Q11 = Q22 = E / (1 - nu^2), Q12 = nu Q11, Q66 = G, on engineering shear strain.
Laminate in-plane stiffness (no bending: A only) ``A = sum_plies t_i Q_i``; the uniaxial-stress
modulus of the laminate along x is ``E_x = 1 / (h (A^-1)_11)``.
"""

from __future__ import annotations

import numpy as np


def rubber_plane_stress(shear_modulus_Pa: float, bulk_modulus_Pa: float) -> np.ndarray:
    G, K = shear_modulus_Pa, bulk_modulus_Pa
    E = 9 * K * G / (3 * K + G)
    nu = (3 * K - 2 * G) / (2 * (3 * K + G))
    q = E / (1 - nu**2)
    return np.array([[q, nu * q, 0.0], [nu * q, q, 0.0], [0.0, 0.0, G]])


def ply_stiffness(theta_rad: float, cord_stiffness_Pa: float, shear_modulus_Pa: float,
                  bulk_modulus_Pa: float) -> np.ndarray:
    """Q of a rebar ply (3 x 3, on (eps_x, eps_y, gamma_xy))."""
    c, s = np.cos(theta_rad), np.sin(theta_rad)
    omega = np.array([c * c, s * s, c * s])
    return rubber_plane_stress(shear_modulus_Pa, bulk_modulus_Pa) + cord_stiffness_Pa * np.outer(omega, omega)


def laminate_A(plies) -> np.ndarray:
    """A = sum t_i Q_i for plies given as (thickness_m, Q) pairs (N/m)."""
    return sum(t * Q for t, Q in plies)


def uniaxial_modulus_Pa(A: np.ndarray, thickness_m: float) -> float:
    """E_x = 1 / (h (A^-1)_11): the laminate's modulus under uniaxial stress along x."""
    return float(1.0 / (thickness_m * np.linalg.inv(A)[0, 0]))
