"""DIC accuracy on synthetic speckle (8-bit, noise SD 1 grey level, 31 px subsets), seeded."""

import numpy as np
import pytest

from workbench.dic.analysis import analyse_pair
from workbench.dic.correlate import correlate
from workbench.dic.interpolation import BSplineImage
from workbench.dic.speckle import AffineMotion, ShearWave, SpecklePattern
from workbench.dic.strain import plane_fit_gradients, strain_tensor
from workbench.dic.subsets import MASKED, OK, TEXTURELESS, CorrelationSettings, make_grid
from workbench.errors import InputError

SIZE = 256
CENTRE = ((SIZE - 1) / 2, (SIZE - 1) / 2)


@pytest.fixture(scope="module")
def pattern():
    return SpecklePattern(SIZE, SIZE, seed=7)


@pytest.fixture(scope="module")
def reference(pattern):
    return pattern.render(noise_sd=1.0, noise_seed=100)


def test_speckle_is_8bit_with_contrast_and_seeded(pattern, reference):
    assert reference.dtype == np.uint8
    assert 35 < reference.std() < 70          # speckle contrast, grey levels
    again = pattern.render(noise_sd=1.0, noise_seed=100)
    assert np.array_equal(again, reference)
    noise = reference.astype(float) - pattern.render(noise_sd=1.0, noise_seed=101)
    assert abs(noise.std() / np.sqrt(2) - 1.04) < 0.05   # SD 1 plus rounding (1/sqrt(12))


def test_bspline_interpolant_exact_at_pixels_and_its_gradient():
    y, x = np.mgrid[0:40, 0:40].astype(float)
    image = 3 + 0.5 * x - 0.25 * y + 0.01 * x * y
    spline = BSplineImage(image)
    inner = (slice(10, 30), slice(10, 30))   # away from the mirrored borders
    assert np.allclose(spline.values(x[inner], y[inner]), image[inner], atol=1e-4)
    gx, gy = spline.gradients()
    assert np.allclose(gx[inner], (0.5 + 0.01 * y)[inner], atol=1e-4)
    assert np.allclose(gy[inner], (-0.25 + 0.01 * x)[inner], atol=1e-4)
    assert abs(spline.values(np.array([10.5]), np.array([20.25]))[0]
               - (3 + 5.25 - 5.0625 + 0.01 * 10.5 * 20.25)) < 2e-4


@pytest.mark.parametrize("shift", [(0.2, -0.1), (0.5, 0.35), (0.8, -0.65)])
def test_subpixel_translation_bias_and_sd(pattern, reference, shift):
    deformed = pattern.render(AffineMotion(translation_px=shift), 1.0, noise_seed=200)
    settings = CorrelationSettings(subset_px=31, step_px=8)
    corr = correlate(reference, deformed, make_grid(reference.shape, settings), settings)
    ok = corr.status == OK
    assert ok.sum() > 700
    for measured, true in ((corr.u_px[ok], shift[0]), (corr.v_px[ok], shift[1])):
        assert abs(measured.mean() - true) <= 0.01
        assert measured.std() <= 0.02
    assert corr.corr[ok].min() > 0.99


@pytest.mark.parametrize("gradient, name", [(((0.01, 0.0), (0.0, 0.0)), "1 % stretch x"),
                                            (((0.0, 0.0), (0.0, 0.01)), "1 % stretch y"),
                                            (((0.0, 0.05), (0.0, 0.0)), "simple shear 0.05")])
def test_homogeneous_strain_errors(pattern, reference, gradient, name):
    motion = AffineMotion(gradient=gradient, centre_px=CENTRE)
    deformed = pattern.render(motion, 1.0, noise_seed=300)
    _, field = analyse_pair(reference, deformed, CorrelationSettings(31, 8), strain_window=15)
    ok = ~field.failed
    assert ok.sum() > 700, name
    for measured, true in zip((field.exx, field.eyy, field.exy), motion.green_lagrange()):
        values = measured[np.isfinite(measured)]
        assert abs(values.mean() - true) <= 100e-6, name     # mean error <= 100 microstrain
        assert values.std() <= 300e-6, name                  # SD <= 300 microstrain


def test_heterogeneous_shear_wave(pattern, reference):
    """exy = (A k / 2) cos(k y) across the image: the profile, not just a mean.

    Against the same plane fits applied to the exact displacements, the only smoothing left
    is the subset's: a first-order shape function reads the subset mean of the wave,
    sin(k h) / (k h) = 0.978 of it for h = 15 px, k = 2 pi / 256 px.
    """
    wave = ShearWave(amplitude_px=1.0, wavelength_px=256.0)
    deformed = pattern.render(wave, 1.0, noise_seed=500)
    corr, field = analyse_pair(reference, deformed, CorrelationSettings(31, 8), strain_window=7)
    u, v = wave.displacement(corr.x_px, corr.y_px)
    u, v = np.where(corr.failed, np.nan, u), np.where(corr.failed, np.nan, v)
    exact = strain_tensor(plane_fit_gradients(u, v, 8.0, 7))[2].ravel()
    ok = np.isfinite(field.exy) & np.isfinite(exact)
    assert ok.sum() > 600
    gain = (field.exy[ok] @ exact[ok]) / (exact[ok] @ exact[ok])
    kh = 2 * np.pi / 256.0 * 15
    assert abs(gain - np.sin(kh) / kh) < 0.005
    assert np.abs(field.exy[ok] - gain * exact[ok]).max() < 300e-6
    assert abs(field.exx[ok].mean()) < 100e-6


def test_textureless_region_is_flagged_not_guessed(pattern, reference):
    flat_ref = reference.copy()
    flat_ref[:, :96] = 128                                   # a painted-over strip
    deformed = pattern.render(AffineMotion(translation_px=(0.3, 0.2)), 1.0, noise_seed=400)
    deformed[:, :96] = 128
    settings = CorrelationSettings(31, 8)
    corr = correlate(flat_ref, deformed, make_grid(reference.shape, settings), settings)
    flat = corr.x_px + settings.half < 96
    assert (corr.status[flat] == TEXTURELESS).all()
    assert np.isnan(corr.u_px[flat]).all() and (corr.corr[flat] == 0).all()
    textured = corr.x_px - settings.half > 96
    assert (corr.status[textured] == OK).mean() > 0.9
    assert abs(np.nanmean(corr.u_px[textured]) - 0.3) < 0.01


def test_mask_roi_and_bad_inputs(reference):
    settings = CorrelationSettings(31, 8)
    mask = np.zeros(reference.shape, bool)
    mask[40:200, 40:220] = True
    grid = make_grid(reference.shape, settings, roi_px=(20, 20, 236, 236), mask=mask)
    assert grid.x_px[0] == 35 and grid.y_px[0] == 35
    assert not grid.valid[0, 0] and grid.valid[3, 3]
    # a seed on the masked border is skipped for the default ones, not a silent failure
    corr = correlate(reference, reference, grid, settings, seeds_px=[(30.0, 30.0)])
    assert (corr.status[~grid.valid] == MASKED).all()
    assert (corr.status[grid.valid] == OK).all()
    assert np.allclose(corr.u_px[grid.valid], 0, atol=1e-3)
    with pytest.raises(InputError, match="not inside the 256x256 image"):
        make_grid(reference.shape, settings, roi_px=(0, 0, 300, 100))
    with pytest.raises(InputError, match="smaller than one 31 px subset"):
        make_grid(reference.shape, settings, roi_px=(0, 0, 20, 100))
    with pytest.raises(InputError, match="images differ in size"):
        correlate(reference, reference[:200], grid, settings)
    with pytest.raises(InputError, match="odd"):
        CorrelationSettings(subset_px=30)


def test_bspline_by_bilinear_lookups_equals_scipy_spline(reference):
    from scipy import ndimage

    spline = BSplineImage(reference)
    rng = np.random.default_rng(2)
    x, y = rng.uniform(0, 255, 20000), rng.uniform(0, 255, 20000)   # borders included
    scipy_values = ndimage.map_coordinates(spline.coeffs.astype(float), (y, x), order=3,
                                           prefilter=False, mode="mirror")
    assert np.abs(spline.values(x, y) - scipy_values).max() < 0.01      # grey levels
