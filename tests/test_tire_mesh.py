"""Section, wedge and 3D meshes of the Hoosier LC0: quality, volumes, node and face sets, rebar
directions, ring structure, VTU and the FE body of the builder."""

from pathlib import Path

import meshio
import numpy as np
import pytest

from workbench.tire.mesh import read_mesh_spec, ring_angles, section_mesh, tire_mesh_3d, wedge_mesh
from workbench.tire.section import REGIONS, load_section

MODEL = Path(__file__).resolve().parents[1] / "fe_models" / "hoosier_lc0"


@pytest.fixture(scope="module")
def meshes():
    section = load_section(MODEL)
    spec = read_mesh_spec(MODEL)
    sm = section_mesh(section, spec)
    return section, spec, sm, wedge_mesh(sm, spec), tire_mesh_3d(sm, spec)


def test_positive_jacobians_everywhere(meshes):
    _, _, sm, wedge, m3 = meshes
    for m in (sm, wedge, m3):
        j = m.corner_jacobians()
        assert j.min() > 0
        assert (j.min(axis=1) / j.mean(axis=1)).min() > 0.1


def test_section_regions_and_symmetry(meshes):
    _, _, sm, _, _ = meshes
    assert set(np.unique(sm.cell_region)) == set(range(len(REGIONS)))
    z = sm.nodes_m[:, 1]
    assert np.allclose(z[sm.node_sets["centre_plane"]], 0.0)
    # mirror image: the node cloud is symmetric in z
    key = lambda p: np.lexsort((p[:, 1], p[:, 0]))           # noqa: E731
    a = sm.nodes_m[key(sm.nodes_m)]
    mirrored = sm.nodes_m * [1, -1]
    assert np.allclose(a, mirrored[key(mirrored)], atol=1e-12)


def test_revolved_volume_converges_to_the_exact_section_volume(meshes):
    _, spec, sm, wedge, m3 = meshes
    exact = sm.revolved_volumes_m3().sum()
    # a section swept with straight chords over an angle d has volume sin(d) * integral r dA
    th = m3.theta_rad
    steps = np.diff(np.concatenate([th, [th[0] + 2 * np.pi]]))
    assert m3.volumes_m3().sum() == pytest.approx(exact / (2 * np.pi) * np.sin(steps).sum(), rel=1e-9)
    assert m3.volumes_m3().sum() == pytest.approx(exact, rel=1e-2)
    w = spec.wedge_angle_rad
    assert wedge.volumes_m3().sum() == pytest.approx(exact / (2 * np.pi) * np.sin(w), rel=1e-9)


def test_faces_point_out_of_the_body(meshes):
    _, _, sm, _, m3 = meshes
    x = m3.nodes_m[m3.face_sets["inner_surface"]]
    normal = np.cross(x[:, 2] - x[:, 0], x[:, 3] - x[:, 1])
    centre = x.mean(axis=1)
    radial = centre * [1, 0, 1]
    crown = np.abs(centre[:, 1]) < 0.03                     # inner surface near the crown faces the axle
    assert np.all(np.einsum("ki,ki->k", normal[crown], radial[crown]) < 0)
    e = sm.nodes_m[sm.face_sets["outer_surface"]]
    t = e[:, 1] - e[:, 0]
    n2 = np.column_stack([t[:, 1], -t[:, 0]])
    mid = e.mean(axis=1)
    top = np.abs(mid[:, 1]) < 0.03
    assert np.all(n2[top, 0] > 0)                             # tread faces outward (+r)


def test_node_sets(meshes):
    section, spec, sm, wedge, m3 = meshes
    r, z = sm.nodes_m[:, 0], sm.nodes_m[:, 1]
    tread = sm.node_sets["tread_surface"]
    assert np.abs(z[tread]).max() <= section.estimates.tread_width_m / 2 + 1e-9
    tie = sm.node_sets["bead_tie"]
    assert r[tie].max() <= r[sm.node_sets["bead_base"]].min() + spec.rim_flange_height_m + 1e-9
    assert np.all(np.isin(sm.node_sets["bead_base"], tie))
    w = spec.wedge_angle_rad
    for name, sign in (("wedge_face_0", -1), ("wedge_face_1", 1)):
        p = wedge.nodes_m[wedge.node_sets[name]]
        ang = np.arctan2(p[:, 0], p[:, 2])
        assert np.allclose(ang, sign * w / 2)


def test_ring_structure_and_circumferential_refinement(meshes):
    _, spec, sm, _, m3 = meshes
    th = m3.theta_rad
    steps = np.diff(np.concatenate([th, [th[0] + 2 * np.pi]]))
    assert steps.sum() == pytest.approx(2 * np.pi)
    fine = np.abs(th[:-1] + steps[:-1] / 2) < spec.contact_half_angle_rad
    assert steps[:-1][fine].max() <= spec.contact_element_angle_rad * (1 + 1e-9)
    assert steps.max() <= spec.coarse_element_angle_rad * (1 + 1e-9)
    assert steps.max() / steps.min() > 5
    assert np.all(steps[1:] / steps[:-1] < spec.growth + 1e-9)
    # upstream of a node: same ring, next angle (material flows to decreasing theta), wrapping
    up = m3.upstream_node
    assert np.all(m3.node_ring[up] == m3.node_ring)
    assert np.all((m3.node_position[up] - m3.node_position) % len(th) == 1)
    assert np.allclose(np.linalg.norm(m3.nodes_m[up][:, [0, 2]], axis=1),
                       np.linalg.norm(m3.nodes_m[:, [0, 2]], axis=1))
    assert np.all(m3.upstream(+1)[up] == np.arange(m3.n_nodes))
    assert len(ring_angles(spec)) == len(th)
    wedge = meshes[3]                                   # open sector: no upstream past its face
    assert np.all(wedge.upstream_node[wedge.node_sets["wedge_face_0"]] == wedge.node_sets["wedge_face_1"])
    assert np.all(wedge.upstream_node[wedge.node_sets["wedge_face_1"]] == -1)


def test_rebar_directions_in_3d(meshes):
    section, _, sm, _, m3 = meshes
    ply = m3.rebar[0]
    x = m3.nodes_m[m3.cells[ply.cells]].mean(axis=1)
    rho = np.linalg.norm(x[:, [0, 2]], axis=1)
    hoop = np.column_stack([x[:, 2], np.zeros(len(x)), -x[:, 0]]) / rho[:, None]
    sin_beta = np.abs(np.einsum("ki,ki->k", ply.directions, hoop))
    assert np.allclose(np.linalg.norm(ply.directions, axis=1), 1.0)
    # bias law at the radius of the section cell's centre
    r = sm.nodes_m[sm.cells[m3.cell_section[ply.cells]]].mean(axis=1)[:, 0]
    assert np.allclose(sin_beta / r, np.sin(section.estimates.beta_c_rad) / section.crown_radius_m, rtol=1e-9)
    # plies 1 and 2 cross: opposite hoop components in the same cells
    assert np.array_equal(m3.rebar[0].cells, m3.rebar[1].cells)
    assert np.all(np.einsum("ki,ki->k", m3.rebar[0].directions, hoop) *
                  np.einsum("ki,ki->k", m3.rebar[1].directions, hoop) < 0)


def test_vtu(meshes, tmp_path):
    _, _, sm, wedge, m3 = meshes
    back = meshio.read(wedge.write_vtu(tmp_path / "wedge.vtu"))
    assert back.points.shape == (wedge.n_nodes, 3) and back.cells[0].data.shape == (wedge.n_cells, 8)
    assert np.array_equal(back.cell_data["region"][0], wedge.cell_region)
    back = meshio.read(sm.write_vtu(tmp_path / "section.vtu"))
    assert back.cells[0].type == "quad"


def test_fe_body_of_the_builder():
    """The FE tire's body: the record's cards per region, one ply per host element row."""
    from workbench.tire.model import build_tire, read_tire_model

    fe = build_tire(read_tire_model(MODEL), "wedge")
    body = fe.model.body
    assert set(body.materials) == set(body.mesh.region_names)
    assert body.materials["bead_coil"].parameters["E"] == 2e11
    assert body.materials["tread/ply1"].model == "yeoh"
    ply = body.plies[0]
    # k = E A / (s t): 3415 MPa x 0.2826 mm^2 / (0.838 mm x 0.65 mm), half the 1.3 mm carcass
    # band per ply row
    assert ply.stiffness_Pa == pytest.approx(3415e6 * 0.2826e-6 / (0.838e-3 * 0.65e-3))
    assert all("/" in p.region for p in body.plies)
    hosts = np.concatenate([body.mesh.region_cells(p.region) for p in body.plies])
    assert len(hosts) == len(np.unique(hosts))          # one ply per cell
    assert {p.region.split("/")[1] for p in body.plies} == {"ply1", "ply2", "turnup1", "turnup2"}
