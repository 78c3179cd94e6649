"""PHB netting contour (eqs 5.1-5.2): the arc-length solution against the ODE, its first
integral, the quadrature of eq. 5.2, and its geometric limits."""

import numpy as np
import pytest
from scipy.integrate import quad

from workbench.errors import InputError
from workbench.tire.phb import cord_angle, phb_contour, phb_cos_theta, phb_ode_residual, solve_r_w

R_C, R_W, BETA_C, R_END = 0.2245, 0.162, np.radians(60.0), 0.127


@pytest.fixture(scope="module")
def contour():
    return phb_contour(R_C, R_W, BETA_C, R_END, n_points=2001)


def test_contour_satisfies_ode_5_1(contour):
    i = int(np.argmax(contour.z_m))
    r, z = contour.r_m[:i][::-1], contour.z_m[:i][::-1]          # upper branch, r increasing
    keep = (r > R_W + 0.01) & (r < R_C - 0.005)
    dz = np.gradient(z, r, edge_order=2)
    d2z = np.gradient(dz, r, edge_order=2)
    res = phb_ode_residual(r, dz, d2z, R_C, R_W, BETA_C)[keep]
    scale = np.abs(d2z[keep]).max()
    assert np.abs(res).max() < 1e-3 * scale
    # the residual is not trivially small: a wrong r_w breaks it
    wrong = phb_ode_residual(r, dz, d2z, R_C, R_W * 1.03, BETA_C)[keep]
    assert np.abs(wrong).max() > 0.1 * scale


def test_first_integral_and_cord_angle_law(contour):
    assert np.allclose(np.cos(contour.theta_rad), phb_cos_theta(contour.r_m, R_C, R_W, BETA_C), atol=1e-9)
    beta = cord_angle(contour.r_m, R_C, BETA_C)
    assert np.allclose(np.sin(beta) / contour.r_m, np.sin(BETA_C) / R_C, rtol=1e-12)


def test_limits_crown_and_maximum_width(contour):
    # through (r_c, 0) with the tangent along the axle
    assert contour.r_m[0] == R_C and contour.z_m[0] == 0.0 and contour.theta_rad[0] == 0.0
    # maximum width exactly at r = r_w, where the tangent is radial (theta = 90 deg)
    i = int(np.argmax(contour.z_m))
    assert abs(contour.r_m[i] - R_W) < 2e-4
    th_at_rw = np.interp(0.0, (contour.r_m - R_W)[::-1], contour.theta_rad[::-1])
    assert abs(th_at_rw - np.pi / 2) < 1e-6
    assert contour.r_m[-1] == R_END


def test_matches_quadrature_of_eq_5_2(contour):
    s2, c = np.sin(BETA_C) ** 2, np.cos(BETA_C)

    def integrand(r):
        num = (r**2 - R_W**2) * np.sqrt(R_C**2 - r**2 * s2)
        den = (R_C**2 - R_W**2) ** 2 * R_C**2 * c**2 - (r**2 - R_W**2) ** 2 * (R_C**2 - r**2 * s2)
        return num / np.sqrt(max(den, 0.0))

    for r in (0.17, 0.19, 0.21):
        z_quad = quad(integrand, r, R_C, limit=200)[0]
        assert contour.z_at(r) == pytest.approx(z_quad, rel=2e-5)


def test_r_w_from_bead_point_and_cord_length(contour):
    z_end = float(contour.z_m[-1])
    assert solve_r_w(R_C, BETA_C, R_END, z_end_m=z_end) == pytest.approx(R_W, rel=1e-7)
    assert solve_r_w(R_C, BETA_C, R_END, cord_length_m=contour.cord_length_m) == pytest.approx(R_W, rel=1e-5)
    with pytest.raises(InputError, match="exactly one"):
        solve_r_w(R_C, BETA_C, R_END)


def test_contour_that_turns_back_is_an_error():
    with pytest.raises(InputError, match="turns back"):
        phb_contour(R_C, 0.19, BETA_C, R_END)
