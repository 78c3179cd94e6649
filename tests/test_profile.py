"""Profile curves: cubic Lagrange shape functions, least-squares fit with the section 4.2
constraints, profile CSV, and the profile generated from the tire's dimensions."""

import numpy as np
import pytest

from workbench.errors import InputError
from workbench.tire.generated import lower_sidewall_envelope
from workbench.tire.lagrange import (XI_NODES, LagrangeCurve, fit_profile, lagrange_shape,
                                     lagrange_shape_derivative)
from workbench.tire.samples import ProfileSamples, read_profile_csv, write_profile_csv


def test_shape_functions_interpolate_and_sum_to_one():
    n = lagrange_shape(XI_NODES)
    assert np.allclose(n, np.eye(4), atol=1e-14)
    xi = np.linspace(-1, 1, 17)
    assert np.allclose(lagrange_shape(xi).sum(axis=1), 1.0, atol=1e-14)
    assert np.allclose(lagrange_shape_derivative(xi).sum(axis=1), 0.0, atol=1e-13)
    h = 1e-6   # derivative against central differences
    fd = (lagrange_shape(xi + h) - lagrange_shape(xi - h)) / (2 * h)
    assert np.allclose(lagrange_shape_derivative(xi), fd, atol=1e-8)


def _known_chains():
    """Outer: 2 pieces, inner: 1 piece; centre points at z = 0, tips shared (m)."""
    outer = np.array([[0.23, 0.0], [0.229, 0.03], [0.225, 0.06], [0.215, 0.085],
                      [0.20, 0.10], [0.17, 0.105], [0.15, 0.095]])
    inner = np.array([[0.225, 0.0], [0.215, 0.05], [0.19, 0.09], [0.15, 0.095]])
    return LagrangeCurve(outer), LagrangeCurve(inner)


def _samples(curve, n, rng=None, noise=0.0):
    pieces = []
    for k in range(curve.n_pieces):
        tau = k + np.sort(np.concatenate([[0, 1], (rng or np.random.default_rng(1)).uniform(0, 1, n - 2)]))
        p = curve.evaluate(tau)
        if noise:
            p = p + rng.normal(0, noise, p.shape)
        pieces.append(p)
    return tuple(pieces)


def test_fit_reproduces_known_cubic_chain_exactly():
    outer, inner = _known_chains()
    samples = ProfileSamples(outer=_samples(outer, 12), inner=_samples(inner, 15))
    prof = fit_profile(samples)
    assert prof.max_residual_m < 1e-9
    assert np.allclose(prof.outer.control_points_m, outer.control_points_m, atol=1e-8)
    assert np.allclose(prof.inner.control_points_m, inner.control_points_m, atol=1e-8)


def test_fit_constraints_hold_exactly_and_noisy_points_recover_control_points():
    rng = np.random.default_rng(42)
    outer, inner = _known_chains()
    samples = ProfileSamples(outer=_samples(outer, 60, rng, 2e-5), inner=_samples(inner, 60, rng, 2e-5))
    prof = fit_profile(samples)
    assert prof.outer.control_points_m[0, 1] == 0.0          # centre plane: z = 0
    assert prof.inner.control_points_m[0, 1] == 0.0
    assert np.array_equal(prof.outer.control_points_m[-1], prof.inner.control_points_m[-1])  # bead tip
    assert 1e-5 < prof.rms_residual_m < 3e-5                    # the noise, not a misfit
    # piece ends (junctions, bead tip) are recovered; interior control points may slide along the
    # curve (a reparametrisation), so the shape is checked: true curve to fitted curve distance
    for fit, true in ((prof.outer, outer), (prof.inner, inner)):
        ends = slice(None, None, 3)
        assert np.abs(fit.control_points_m[ends] - true.control_points_m[ends]).max() < 4e-5
        dense = fit.polyline(20000)
        gap = np.min(np.linalg.norm(true.polyline(50)[:, None] - dense[None], axis=2), axis=1)
        assert gap.max() < 4e-5 and np.median(gap) < 1e-5


def test_profile_csv_round_trip_and_errors(tmp_path):
    outer, inner = _known_chains()
    samples = ProfileSamples(outer=_samples(outer, 8), inner=_samples(inner, 8))
    path = write_profile_csv(samples, tmp_path / "p.csv")
    back = read_profile_csv(path)
    assert len(back.outer) == 2 and len(back.inner) == 1
    assert np.allclose(np.vstack(back.outer), np.vstack(samples.outer), atol=1e-8)
    bad = tmp_path / "bad.csv"
    bad.write_text("profile,piece,r,z_mm\nouter,1,1,2\n")
    with pytest.raises(InputError, match="length unit"):
        read_profile_csv(bad)
    bad.write_text("# a comment\nprofile,piece,r_mm,z_mm\nouter,1,1,2\nmiddle,1,1,2\n")
    with pytest.raises(InputError, match=r"bad.csv:4: profile must be 'outer' or 'inner'"):
        read_profile_csv(bad)
    bad.write_text("profile,piece,r_psi,z_mm\nouter,1,1,2\n")
    with pytest.raises(InputError, match=r"bad.csv:1: unit 'psi' is a pressure, expected a length"):
        read_profile_csv(bad)
    few = ProfileSamples(outer=(np.zeros((3, 2)) + [[0, 0], [1, 1], [2, 2]],), inner=_samples(inner, 8))
    with pytest.raises(InputError, match="needs >= 4"):
        fit_profile(few)


def test_sample_points_from_a_photo_of_a_cut_section(tmp_path):
    import cv2

    from workbench.tire.photo import samples_from_photo

    # a synthetic "photo": two chains with a flat bead base, filled dark on a light background
    outer = LagrangeCurve(np.array([[0.2286, 0.0], [0.228, 0.03], [0.225, 0.06], [0.215, 0.085],
                                    [0.20, 0.10], [0.17, 0.105], [0.135, 0.09],
                                    [0.135, 0.087], [0.135, 0.083], [0.135, 0.079]]))
    inner = LagrangeCurve(np.array([[0.2239, 0.0], [0.215, 0.05], [0.19, 0.09], [0.16, 0.097],
                                    [0.15, 0.09], [0.14, 0.082], [0.135, 0.079]]))
    mm, cx, top = 0.2, 30.0, 20.0
    poly = np.vstack([outer.polyline(300), inner.polyline(300)[::-1]])
    px = np.column_stack([cx + poly[:, 1] * 1e3 / mm, top + (0.2286 - poly[:, 0]) * 1e3 / mm])
    img = np.full((560, 600), 230, np.uint8)
    cv2.fillPoly(img, [np.round(px * 16).astype(np.int32)], 40, lineType=cv2.LINE_AA, shift=4)
    cv2.imwrite(str(tmp_path / "cut.png"), img)
    prof = fit_profile(samples_from_photo(tmp_path / "cut.png", mm, cx, 0.2286, 7, 5))
    for fit, true in ((prof.outer, outer), (prof.inner, inner)):
        dense = fit.polyline(4000)
        gap = np.min(np.linalg.norm(true.polyline(40)[:, None] - dense[None], axis=2), axis=1)
        assert gap.max() < 2.0 * mm * 1e-3                       # within 2 pixels
    assert np.abs(prof.inner.control_points_m[-1] - [0.135, 0.079]).max() < 2 * mm * 1e-3
    (tmp_path / "blank.png").write_bytes(cv2.imencode(".png", np.full((50, 50), 200, np.uint8))[1].tobytes())
    with pytest.raises(InputError):
        samples_from_photo(tmp_path / "blank.png", mm, cx, 0.2286)


def test_the_folded_offset_above_the_heel_becomes_the_flange_corner():
    """An offset that folds (a swallowtail past the rim line z = 88.9 mm, then a notch back
    up in r) keeps the widest point and the run down to the heel, and meets the flange line at a
    corner: z and r non-increasing from the widest point on; the crown side is untouched."""
    crown = np.column_stack([np.linspace(228, 160, 20), np.linspace(0, 108, 20)])
    run = np.column_stack([np.linspace(158, 134, 12), np.linspace(107, 87.5, 12)])     # overshoots
    fold = np.array([[132.5, 87.8], [133.0, 88.9]])                                    # and back up
    heel = np.column_stack([np.linspace(132.8, 127, 6), np.full(6, 88.9)])
    out = lower_sidewall_envelope(np.vstack([crown, run, fold, heel]) * 1e-3) * 1e3
    assert np.allclose(out[:20], crown)
    tail = out[19:]
    assert np.all(np.diff(tail[:, 0]) < 0) and np.all(np.diff(tail[:, 1]) <= 0)
    assert tail[:, 1].min() == pytest.approx(88.9) and tail[-1, 0] == pytest.approx(127)
    assert np.all(tail[tail[:, 0] < 134.5, 1] == pytest.approx(88.9))    # below the corner: the flange
