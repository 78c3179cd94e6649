"""The footprint of a static or rolling state (workbench.tire.footprint) on contact patches
whose extent is known in closed form."""

import numpy as np
import pytest

from workbench.fe.contact import PlaneContact
from workbench.tire.footprint import contact_footprint, footprint_extent, measure_footprint


def _grid(half_m: float, n: int):
    """Nodes (n * n, 3) of a square grid in the plane Z = 0 and its quadrilaterals."""
    x, y = np.meshgrid(np.linspace(-half_m, half_m, n), np.linspace(-half_m, half_m, n))
    node = np.arange(n * n).reshape(n, n)
    faces = np.stack([node[:-1, :-1], node[:-1, 1:], node[1:, 1:], node[1:, :-1]], axis=-1).reshape(-1, 4)
    return np.column_stack([x.ravel(), y.ravel(), np.zeros(n * n)]), faces


def test_footprint_extent_resolves_the_edge_inside_the_elements():
    """A 20 mm x 10 mm grid of quadrilaterals (a 5 deg ring's size) under the penetration field
    g = 1 - (x / a)^2 - (y / b)^2 (a = 47 mm, b = 33 mm: edges inside elements). Nodal sums move
    in whole elements; the bilinear sampling finds the half length and half width within a
    sample spacing, and the area near the ellipse's pi a b (bilinear interpolation of the
    quadratic field cuts the corners)."""
    xs, ys = np.arange(-100, 101, 20) * 1e-3, np.arange(-60, 61, 10) * 1e-3
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    xy = np.column_stack([X.ravel(), Y.ravel()])
    a, b = 47e-3, 33e-3
    g = 1 - (xy[:, 0] / a) ** 2 - (xy[:, 1] / b) ** 2
    ny = len(ys)
    faces = np.array([[i * ny + j, (i + 1) * ny + j, (i + 1) * ny + j + 1, i * ny + j + 1]
                      for i in range(len(xs) - 1) for j in range(ny - 1)])
    area, half_length, half_width = footprint_extent(xy, g, faces, samples=32)
    nodal = np.abs(xy[g > 0]).max(axis=0)
    assert nodal[0] == pytest.approx(40e-3) and nodal[1] == pytest.approx(30e-3)   # whole elements
    assert half_length == pytest.approx(a, abs=2.5e-3) and half_width == pytest.approx(b, abs=1.5e-3)
    assert area == pytest.approx(np.pi * a * b, rel=0.06)                       # measured -4.3 %
    assert footprint_extent(xy, g - 2.0, faces) == (0.0, 0.0, 0.0)


def test_centre_and_shoulder_pressures_are_means_over_the_quarter_windows():
    nodes, faces = _grid(0.06, 25)                        # 5 mm elements, all in contact
    p = 60e3 + 100e3 * (nodes[:, 1] / 0.06) ** 2
    f = measure_footprint(p, nodes, np.full(len(nodes), 1e-4), faces)
    strip = np.abs(nodes[:, 0]) <= f.half_length_m / 4
    centre = strip & (np.abs(nodes[:, 1]) <= f.half_width_m / 4)
    shoulder = strip & (np.abs(nodes[:, 1]) >= 3 * f.half_width_m / 4)
    assert centre.sum() == 25                                  # x, y at 0, +/-5, +/-10 mm
    assert f.centre_pressure_Pa == pytest.approx(p[centre].mean(), rel=1e-12)
    assert f.shoulder_pressure_Pa == pytest.approx(p[shoulder].mean(), rel=1e-12)
    assert f.area_m2 == pytest.approx(0.12**2, rel=1e-12)
    none = measure_footprint(np.zeros(len(nodes)), nodes, np.full(len(nodes), -1e-4), faces)
    assert np.isnan(none.centre_pressure_Pa) and none.area_m2 == 0.0


def test_contact_footprint_of_a_spherical_crown_on_the_plane():
    """A crown Z = -(X^2 + Y^2) / 2 R (SAE: Z down) pressed d into the road plane Z = 0 touches
    it inside the circle of radius sqrt(2 R d): area 2 pi R d, half length = half width; the
    pressures and positions are the contact's own."""
    R, d = 0.25, 2e-3
    nodes, faces = _grid(0.06, 31)
    nodes[:, 2] = -(nodes[:, 0] ** 2 + nodes[:, 1] ** 2) / (2 * R)
    candidates = np.arange(len(nodes))
    contact = PlaneContact(nodes, candidates, np.full(len(nodes), 1e-6), np.zeros(3),
                           np.array([0.0, 0.0, -1.0]), 2e9, 1e-5)
    u = np.zeros_like(nodes)
    p, pos, f = contact_footprint(contact, faces, u, d)
    np.testing.assert_array_equal(p, contact.pressures_Pa(u, d))
    np.testing.assert_array_equal(pos, nodes)
    a = np.sqrt(2 * R * d)
    assert f.area_m2 == pytest.approx(np.pi * a**2, rel=0.02)
    assert f.half_length_m == pytest.approx(a, abs=1e-3) and f.half_width_m == pytest.approx(a, abs=1e-3)
    assert f.centre_pressure_Pa > f.shoulder_pressure_Pa > 0
