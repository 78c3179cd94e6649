"""Strain measures, plane fits and image sequences to 30 % stretch."""

import numpy as np
import pytest
from scipy.linalg import logm

from workbench.dic.sequence import track_sequence
from workbench.dic.speckle import AffineMotion, SpecklePattern
from workbench.dic.strain import plane_fit_gradients, principal, strain_tensor
from workbench.errors import InputError


def test_plane_fit_recovers_linear_field_with_gaps():
    yy, xx = np.mgrid[0:20, 0:25].astype(float) * 8.0
    u = 0.3 + 0.02 * xx - 0.01 * yy
    v = -0.1 + 0.004 * xx + 0.03 * yy
    u[5, 7] = v[5, 7] = np.nan                 # a failed point
    g = plane_fit_gradients(u, v, step_px=8.0, window=5)
    assert np.isnan(g.dudx[5, 7])
    ok = np.isfinite(g.dudx)
    assert ok.sum() == u.size - 1              # edges and corners fitted from part-windows
    for got, want in ((g.dudx, 0.02), (g.dudy, -0.01), (g.dvdx, 0.004), (g.dvdy, 0.03)):
        assert np.allclose(got[ok], want, atol=1e-12)
    with pytest.raises(InputError):
        plane_fit_gradients(u, v, 8.0, window=4)


def test_strain_measures_against_matrix_definitions():
    g = plane_fit_gradients(*_linear_uv(0.2, 0.05, -0.03, -0.08), step_px=1.0, window=3)
    f = np.array([[1.2, 0.05], [-0.03, 0.92]])
    c = f.T @ f
    expected = {"green-lagrange": 0.5 * (c - np.eye(2)), "engineering": 0.5 * (f + f.T) - np.eye(2),
                "log": 0.5 * np.real(logm(c))}
    for measure, e in expected.items():
        exx, eyy, exy = strain_tensor(g, measure)
        assert np.allclose([exx[2, 2], eyy[2, 2], exy[2, 2]], [e[0, 0], e[1, 1], e[0, 1]],
                           atol=1e-12), measure
    e = expected["green-lagrange"]
    e1, e2, angle = principal(e[0, 0], e[1, 1], e[0, 1])
    assert np.allclose([e1, e2], np.linalg.eigvalsh(e)[::-1], atol=1e-14)
    n = np.array([np.cos(angle), np.sin(angle)])
    assert np.allclose(e @ n, e1 * n, atol=1e-14)


def _linear_uv(ux, uy, vx, vy):
    yy, xx = np.mgrid[0:5, 0:5].astype(float)
    return ux * xx + uy * yy, vx * xx + vy * yy


def _uniaxial_frames(seed, strains, noise_seed):
    """Uniaxial stretch of an incompressible sheet (lateral stretch lambda^-1/2), 256 px."""
    pattern = SpecklePattern(256, 256, seed=seed)
    return [pattern.render(AffineMotion(gradient=((e, 0.0), (0.0, (1 + e) ** -0.5 - 1)),
                                        centre_px=(127.5, 127.5)), 1.0, noise_seed=noise_seed + k)
            for k, e in enumerate(strains)]


@pytest.fixture(scope="module")
def stretch_frames():
    """To 30 % in 6 frames."""
    strains = np.linspace(0.0, 0.30, 7)
    return strains, _uniaxial_frames(11, strains, 20)


@pytest.mark.parametrize("mode", ["total", "incremental"])
def test_sequence_tracks_30_percent_stretch(stretch_frames, mode):
    strains, frames = stretch_frames
    fields = track_sequence(frames, mode=mode, strain_window=15)
    assert len(fields) == len(frames) - 1
    for e, field in zip(strains[1:], fields):
        lam = 1 + e
        exx_true, eyy_true = 0.5 * (lam ** 2 - 1), 0.5 * (1 / lam - 1)
        ok = np.isfinite(field.exx)
        assert ok.sum() > 300                                 # points still inside the image
        assert abs(field.exx[ok].mean() - exx_true) < 300e-6
        assert abs(field.eyy[ok].mean() - eyy_true) < 300e-6
        assert field.exx[ok].std() < 500e-6
    final = fields[-1]
    # points whose subsets left the field of view are failed, not extrapolated
    assert final.failed.sum() > 100 and np.isnan(final.u_px[final.failed]).all()


def test_sequence_rejects_bad_inputs(stretch_frames):
    _, frames = stretch_frames
    with pytest.raises(InputError, match="reference mode"):
        track_sequence(frames[:2], mode="sideways")
    with pytest.raises(InputError, match="frame 1 is 200x256"):
        track_sequence([frames[0], frames[1][:, :200]])


@pytest.mark.heavy
@pytest.mark.parametrize("mode", ["total", "incremental"])
def test_sequence_tracks_45_percent_stretch(mode):
    """Rubber coupons reach 45 %: nine 5 % steps, both reference modes."""
    frames = _uniaxial_frames(3, np.linspace(0.0, 0.45, 10), 10)
    final = track_sequence(frames, mode=mode)[-1]
    ok = np.isfinite(final.exx)
    assert ok.sum() > 400
    assert abs(final.exx[ok].mean() - 0.5 * (1.45 ** 2 - 1)) < 300e-6
    assert abs(final.eyy[ok].mean() - 0.5 * (1 / 1.45 - 1)) < 300e-6
    assert final.exx[ok].std() < 500e-6
