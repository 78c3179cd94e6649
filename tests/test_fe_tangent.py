"""Analytic tangents of every term combination against central finite differences of the
residual, and the solver's failure report."""

import numpy as np
import pytest

from workbench.errors import SolverError
from workbench.fe.body import Body, RebarPly
from workbench.fe.mesh import Layer, layered_box
from workbench.fe.model import FEModel
from workbench.fe.solver import Dirichlet, LoadPath, NewtonOptions
from workbench.materials.card import MaterialCard

YEOH = MaterialCard(name="tread", model="yeoh",
                    parameters=dict(C10=0.566e6, C20=-0.422e6, C30=0.229e6))
MOONEY = MaterialCard(name="mr", model="mooney_rivlin", parameters=dict(C10=0.5e6, C01=0.09e6))
POLY2 = MaterialCard(name="poly", model="polynomial2",
                     parameters=dict(C10=0.4e6, C01=0.08e6, C20=0.05e6, C11=-0.02e6, C02=0.01e6))
SVK = MaterialCard(name="filler", model="linear_elastic", parameters={"E": 15e6, "nu": 0.45})
CORD = MaterialCard(name="cord", model="rebar",
                    parameters={"E": 3.415e9, "area_m2": 0.2826e-6, "spacing_m": 0.838e-3})


def _mesh():
    return layered_box(0.01, 0.01, [Layer("ply", 0.002, 1), Layer("top", 0.003, 2)], 2, 2)


def _fd_error(model, seed=0, displacement_m=2e-5):
    rng = np.random.default_rng(seed)
    x = np.zeros(model.n_dofs)
    x[: model.n_u] = rng.normal(size=model.n_u) * displacement_m
    x[model.n_u:] = rng.normal(size=model.n_dofs - model.n_u) * 1e4
    direction = rng.normal(size=model.n_dofs)
    direction[model.n_u:] *= 1e9
    model.residual(x)
    K = model.tangent(x)
    h = 1e-7
    fd = (model.residual(x + h * direction) - model.residual(x - h * direction)) / (2 * h)
    return np.linalg.norm(fd - K @ direction) / np.linalg.norm(fd)


@pytest.mark.parametrize("engine", FEModel.ENGINES)
@pytest.mark.parametrize("tension_only", [False, True])
def test_mixed_yeoh_svk_and_off_axis_rebar_tangent_matches_fd(tension_only, engine):
    ply = RebarPly("ply", CORD, 0.002, np.array([np.cos(0.5), np.sin(0.5), 0.1]), tension_only)
    model = FEModel(Body(_mesh(), {"ply": YEOH, "top": SVK}, (ply,)), engine=engine)
    assert _fd_error(model) < 1e-6


@pytest.mark.parametrize("engine", FEModel.ENGINES)
def test_yeoh_only_tangent_matches_fd(engine):
    model = FEModel(Body(_mesh(), {"ply": YEOH, "top": YEOH}), engine=engine)
    assert _fd_error(model, seed=3) < 1e-6


@pytest.mark.parametrize("card", [MOONEY, POLY2], ids=["mooney_rivlin", "polynomial2"])
def test_invariant_i2_laws_tangent_matches_fd(card):
    """The I2bar part of the kernel's polynomial law (W2, W12, W22 and dG2/dC), larger strains
    than the other checks so the second derivatives matter."""
    model = FEModel(Body(_mesh(), {"ply": card, "top": card}))
    assert _fd_error(model, seed=11, displacement_m=3e-4) < 1e-6


@pytest.mark.parametrize("matrix", [YEOH, SVK, MOONEY], ids=["yeoh", "svk", "mooney_rivlin"])
@pytest.mark.parametrize("tension_only", [False, True])
def test_kernel_and_sfepy_terms_agree(matrix, tension_only):
    ply = RebarPly("ply", CORD, 0.002, np.array([np.cos(0.5), np.sin(0.5), 0.1]), tension_only)
    body = Body(_mesh(), {"ply": YEOH, "top": matrix}, (ply,))
    fused, separate = FEModel(body, engine="kernel"), FEModel(body, engine="sfepy")
    x = np.random.default_rng(5).normal(size=fused.n_dofs) * 2e-5
    x[fused.n_u:] *= 1e9
    r1, r2 = fused.residual(x), separate.residual(x)
    assert np.linalg.norm(r1 - r2) < 1e-10 * np.linalg.norm(r2)
    K1, K2 = fused.tangent(x), separate.tangent(x)
    assert abs(K1 - K2).max() < 1e-10 * abs(K2).max()
    cords = fused.residual_of_plies(x)
    assert np.allclose(cords, separate.residual_of_plies(x), rtol=1e-8, atol=1e-12)


def test_rebar_tension_only_carries_no_compression():
    directions = np.array([1.0, 0.0, 0.0])
    body = lambda t: Body(_mesh(), {"ply": SVK, "top": SVK},  # noqa: E731
                          (RebarPly("ply", CORD, 0.002, directions, t),))
    x = np.zeros(FEModel(body(False)).n_dofs)
    x[0::3][: len(x) // 3] = -1e-3 * _mesh().nodes_m[:, 0]   # 0.1 % compression along x
    r_both = FEModel(body(False)).residual(x)
    r_tension = FEModel(body(True)).residual(x)
    r_matrix = FEModel(Body(_mesh(), {"ply": SVK, "top": SVK})).residual(x)
    assert np.allclose(r_tension, r_matrix)
    assert np.linalg.norm(r_both - r_matrix) > np.linalg.norm(r_matrix)


def test_solver_failure_names_step_and_load():
    mesh = _mesh()
    model = FEModel(Body(mesh, {"ply": YEOH, "top": YEOH}))
    bcs = [Dirichlet(mesh.nodes("xmin"), c) for c in range(3)]
    bcs.append(Dirichlet(mesh.nodes("xmax"), 0, 0.05))             # 500 % stretch
    path = LoadPath(model, bcs, n_u=model.n_u, volume_m3=5e-7,
                    options=NewtonOptions(max_iterations=2, min_increment=0.25))
    with pytest.raises(SolverError, match=r"step 1, load factor"):
        path.advance(1.0)


def test_fe_refuses_cards_outside_the_polynomial_family():
    """An Ogden card fits the tensile data but has no FE law here: one line, not a traceback."""
    from workbench.errors import InputError, NotBuiltError

    ogden = MaterialCard(name="og", model="ogden1", parameters={"mu1": 0.8e6, "alpha1": 1.5})
    with pytest.raises(InputError, match="ogden1 card is not usable by the FE"):
        FEModel(Body(_mesh(), {"ply": ogden, "top": YEOH}))
    assert not ogden.fe_usable and YEOH.fe_usable and POLY2.fe_usable
    with pytest.raises(NotBuiltError, match="sfepy engine has no term"):
        FEModel(Body(_mesh(), {"ply": POLY2, "top": YEOH}), engine="sfepy")
