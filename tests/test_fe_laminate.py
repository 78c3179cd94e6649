"""Rebar plies against classical laminate theory at 0.5 % strain.

A wide +/-theta laminate (two plies of the study's carcass: cords 0.2826 mm^2 every 0.838 mm,
E = 3415 MPa, 0.65 mm thick, in the tread rubber) under uniaxial stress: u_x = eps_x x at every
node, u_y = eps_y y with eps_y free (all u_y tied to one master, so the mean sigma_y = 0),
thickness free - the CLT kinematics of an infinitely wide strip without bending or edges.
The FE modulus (N_x(+eps) - N_x(-eps)) / (2 h eps) at eps = 0.5 % must match CLT's
E_x = 1 / (h (A^-1)_11) within 3 %. The central difference removes the term linear in eps:
at +/-30 deg the laminate's Poisson ratio is about 3, the cords rotate visibly and the secant
N_x(eps) / (h eps) is 4.8 % above CLT at 0.5 %, 0.47 % at 0.05 %, 0.05 % at 0.005 % - a
geometric effect that CLT (small strain) does not have.
"""

import numpy as np
import pytest

from workbench.fe.body import Body, RebarPly
from workbench.fe.laminate import laminate_A, ply_stiffness, uniaxial_modulus_Pa
from workbench.fe.mesh import Layer, layered_box
from workbench.fe.model import FEModel
from workbench.fe.solver import Dirichlet, LoadPath, Tie
from workbench.materials.card import MaterialCard

RUBBER = MaterialCard(name="tread", model="yeoh",
                      parameters=dict(C10=0.566e6, C20=-0.422e6, C30=0.229e6))
CORD = MaterialCard(name="cord", model="rebar",
                    parameters={"E": 3.415e9, "area_m2": 0.2826e-6, "spacing_m": 0.838e-3})
T_PLY = 0.65e-3
SIZE = 0.02
STRAIN = 0.005


def _fe_force_per_width(theta_deg: float, strain: float) -> float:
    mesh = layered_box(SIZE, SIZE, [Layer("lower", T_PLY, 1), Layer("upper", T_PLY, 1)], 2, 2)
    th = np.radians(theta_deg)
    plies = (RebarPly("lower", CORD, T_PLY, np.array([np.cos(th), np.sin(th), 0.0])),
             RebarPly("upper", CORD, T_PLY, np.array([np.cos(th), -np.sin(th), 0.0])))
    model = FEModel(Body(mesh, {"lower": RUBBER, "upper": RUBBER}, plies))
    X = mesh.nodes_m
    master = mesh.nodes("ymax")[0]
    others = np.setdiff1d(np.arange(mesh.n_nodes), [master])
    bcs = [Dirichlet(np.arange(mesh.n_nodes), 0, strain * X[:, 0]), Dirichlet(np.array([0]), 2)]
    tie = Tie(model.dof(others, 1), int(model.dof([master], 1)[0]), X[others, 1] / X[master, 1])
    path = LoadPath(model, bcs, n_u=model.n_u, volume_m3=SIZE**2 * 2 * T_PLY, ties=[tie])
    path.advance(1.0)
    return path.residual_now()[model.dof(mesh.nodes("xmax"), 0)].sum() / SIZE


@pytest.mark.parametrize("theta_deg", [0, 30, 45, 60, 90])
def test_rebar_laminate_matches_clt(theta_deg):
    th = np.radians(theta_deg)
    ply = RebarPly("p", CORD, T_PLY, np.array([1.0, 0.0, 0.0]))
    G, K = RUBBER.shear_modulus_Pa, RUBBER.bulk_modulus_Pa
    A_clt = laminate_A([(T_PLY, ply_stiffness(th, ply.stiffness_Pa, G, K)),
                        (T_PLY, ply_stiffness(-th, ply.stiffness_Pa, G, K))])
    E_clt = uniaxial_modulus_Pa(A_clt, 2 * T_PLY)
    E_fe = (_fe_force_per_width(theta_deg, STRAIN) - _fe_force_per_width(theta_deg, -STRAIN)) \
        / (2 * T_PLY * 2 * STRAIN)
    assert E_fe == pytest.approx(E_clt, rel=0.03)
