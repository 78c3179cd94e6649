"""Patch tests of the FE layer: homogeneous uniaxial stretch against closed forms.

Block [0, L]^3 with symmetry planes x = 0, y = 0, z = 0 and the face x = L pulled to stretch
1.5: the state is homogeneous, so every element/term combination must reproduce its closed
form on both engines (mixed u-p Yeoh in our compiled kernel or as SfePy's terms: the rubber
issue's nominal stress; St. Venant-Kirchhoff:
P = lambda E (lambda^2 - 1) / 2; Yeoh + rebar cords along x: P_Yeoh + lambda k (lambda^2 - 1) / 2).
"""

import numpy as np
import pytest

from workbench.fe.body import Body, RebarPly
from workbench.fe.mesh import Layer, layered_box
from workbench.fe.model import FEModel
from workbench.fe.solver import Dirichlet, LoadPath
from workbench.materials.card import MaterialCard
from workbench.materials.hyperelastic import get_model

YEOH = dict(C10=0.566e6, C20=-0.422e6, C30=0.229e6)
L = 0.01
STRETCH = 1.5


def _block(nx=2, regions=("rubber",)):
    layers = [Layer(r, L / len(regions), nx) for r in regions]
    mesh = layered_box(L, L, layers, nx, nx, centred=False)
    mesh.nodes_m[:, 1] += L / 2
    return mesh


def _pull(body: Body, steps=5, engine="kernel"):
    mesh = body.mesh
    model = FEModel(body, engine=engine)
    bcs = [Dirichlet(mesh.nodes("xmin"), 0), Dirichlet(mesh.nodes("ymin"), 1),
           Dirichlet(mesh.nodes("zmin"), 2), Dirichlet(mesh.nodes("xmax"), 0, (STRETCH - 1) * L)]
    path = LoadPath(model, bcs, volume_m3=L**3, n_u=model.n_u)
    for lam in np.linspace(1 / steps, 1, steps):
        path.advance(lam)
    force = path.residual_now()[model.dof(mesh.nodes("xmax"), 0)].sum()
    return force / L**2, path


@pytest.mark.parametrize("engine", FEModel.ENGINES)
def test_yeoh_mixed_up_uniaxial_matches_closed_form(engine):
    card = MaterialCard(name="tread", model="yeoh", parameters=YEOH, bulk_to_shear=1000.0)
    nominal, path = _pull(Body(_block(), {"rubber": card}), engine=engine)
    exact = get_model("yeoh").nominal_stress("uniaxial", STRETCH, **YEOH)
    assert abs(nominal / exact - 1) < 0.005
    # the tangent predictor keeps Newton at about two iterations per step
    assert path.solve_log().n_iterations <= 15


POLYNOMIAL_CARDS = {
    "neo_hookean": dict(C10=0.6e6),
    "mooney_rivlin": dict(C10=0.5e6, C01=0.09e6),
    "yeoh": YEOH,
    "polynomial2": dict(C10=0.4e6, C01=0.08e6, C20=0.05e6, C11=-0.02e6, C02=0.01e6),
}


def _homogeneous(card, mode, stretch=1.4):
    """One homogeneous mode on a single cell: uniaxial (y, z free), planar (y held), equibiaxial
    (x and y pulled alike); nominal stress on the x face."""
    mesh = _block(nx=1)
    model = FEModel(Body(mesh, {"rubber": card}))
    pull = (stretch - 1) * L
    bcs = [Dirichlet(mesh.nodes("xmin"), 0), Dirichlet(mesh.nodes("ymin"), 1),
           Dirichlet(mesh.nodes("zmin"), 2), Dirichlet(mesh.nodes("xmax"), 0, pull)]
    if mode == "planar":
        bcs.append(Dirichlet(mesh.nodes("ymax"), 1))
    if mode == "equibiaxial":
        bcs.append(Dirichlet(mesh.nodes("ymax"), 1, pull))
    path = LoadPath(model, bcs, volume_m3=L**3, n_u=model.n_u)
    for lam in np.linspace(0.2, 1, 5):
        path.advance(lam)
    return path.residual_now()[model.dof(mesh.nodes("xmax"), 0)].sum() / L**2


@pytest.mark.parametrize("mode", ("uniaxial", "planar", "equibiaxial"))
@pytest.mark.parametrize("name", sorted(POLYNOMIAL_CARDS))
def test_polynomial_family_homogeneous_modes_match_the_fit_definition(name, mode):
    """The kernel's law and the fit's (workbench.materials.hyperelastic) are one definition: the
    homogeneous uniaxial / planar / equibiaxial nominal stress of every FE-usable rubber model
    equals the fit's closed form (K/G = 1e4: the compressibility costs < 0.1 %)."""
    params = POLYNOMIAL_CARDS[name]
    card = MaterialCard(name=name, model=name, parameters=params, bulk_to_shear=1e4)
    exact = get_model(name).nominal_stress(mode, 1.4, **params)
    assert _homogeneous(card, mode) == pytest.approx(exact, rel=1e-3)


def test_svk_uniaxial_matches_closed_form():
    E, nu = 15e6, 0.3
    card = MaterialCard(name="filler", model="linear_elastic", parameters={"E": E, "nu": nu})
    nominal, _ = _pull(Body(_block(), {"rubber": card}))
    assert nominal == pytest.approx(STRETCH * E * (STRETCH**2 - 1) / 2, rel=0.005)


@pytest.mark.parametrize("engine", FEModel.ENGINES)
def test_yeoh_with_rebar_along_pull_matches_closed_form(engine):
    rubber = MaterialCard(name="tread", model="yeoh", parameters=YEOH)
    cord = MaterialCard(name="cord", model="rebar",
                        parameters={"E": 1.0e7, "area_m2": 0.2826e-6, "spacing_m": 0.838e-3})
    ply = RebarPly("ply", cord, L / 2, np.array([1.0, 0.0, 0.0]))
    body = Body(_block(regions=("ply", "rubber")), {"ply": rubber, "rubber": rubber}, (ply,))
    nominal, _ = _pull(body, engine=engine)
    # cords in half the volume: the mean nominal stress gains half the cord stress
    cord_stress = STRETCH * ply.stiffness_Pa * (STRETCH**2 - 1) / 2
    exact = get_model("yeoh").nominal_stress("uniaxial", STRETCH, **YEOH) + cord_stress / 2
    assert nominal == pytest.approx(exact, rel=0.005)


def test_two_plies_in_one_host_region_are_refused():
    """One cord direction per quadrature point: a second ply in the same host cells is an error,
    never a silent overwrite of the first."""
    from workbench.errors import NotBuiltError

    rubber = MaterialCard(name="tread", model="yeoh", parameters=YEOH)
    cord = MaterialCard(name="cord", model="rebar",
                        parameters={"E": 1.0e7, "area_m2": 0.2826e-6, "spacing_m": 0.838e-3})
    plies = (RebarPly("ply", cord, L / 4, np.array([1.0, 1.0, 0.0])),
             RebarPly("ply", cord, L / 4, np.array([1.0, -1.0, 0.0])))
    with pytest.raises(NotBuiltError, match="two plies in the host cells of region 'ply'"):
        FEModel(Body(_block(regions=("ply", "rubber")), {"ply": rubber, "rubber": rubber}, plies))
