"""Contour: EFD fits against exact curves, orientation, start point, validation."""

import math

import numpy as np
import pytest

from fcgrasp import Contour
from fcgrasp.geometry.contour import HARMONICS_LADDER
from fcgrasp.shapes import ellipse, phone_outline, star
from common import blob_points, ellipse_frame, ellipse_points

NORMAL_TOL_DEG = 0.01  # an independent implementation: 0.003 deg at H = 16 from 256 points
CURVATURE_RTOL = 2e-3  # ... and 0.06 %


def _exact_at(points, a, b):
    t = np.arctan2(points[:, 1] / b, points[:, 0] / a)
    return ellipse_frame(a, b, t)


@pytest.mark.parametrize("reverse", [False, True])
def test_efd_normals_and_curvature_match_an_exact_ellipse(reverse):
    a, b = 3.0, 2.0
    pts = ellipse_points(a, b, 256)
    if reverse:
        pts = pts[::-1]
    c = Contour.from_points(pts, harmonics=16)
    s = np.linspace(0, c.length, 500, endpoint=False)
    f = c.evaluate(s)
    p_ex, n_ex, k_ex = _exact_at(f.points, a, b)
    np.testing.assert_allclose(f.points, p_ex, atol=1e-4 * a)
    ang = np.degrees(np.arccos(np.clip(np.sum(f.normals * n_ex, axis=1), -1, 1)))
    assert ang.max() < NORMAL_TOL_DEG, f"normal error {ang.max():.4f} deg"
    np.testing.assert_allclose(f.curvature, k_ex, rtol=CURVATURE_RTOL)
    np.testing.assert_allclose(f.normal_derivative, -k_ex[:, None] * f.tangents,
                               rtol=CURVATURE_RTOL, atol=1e-12)


def test_normals_point_inward_and_curvature_is_positive_on_a_convex_curve():
    c = Contour.from_points(ellipse_points(3, 1, 300)[::-1])
    f = c.evaluate(np.linspace(0, c.length, 200, endpoint=False))
    inside = f.points + 1e-3 * f.normals
    assert np.all((inside[:, 0] / 3) ** 2 + inside[:, 1] ** 2 < 1)
    assert np.all(f.curvature > 0)
    assert c.area > 0


def test_s_zero_is_the_first_input_point_and_s_grows_counter_clockwise():
    pts = np.roll(ellipse_points(3, 2, 200), -37, axis=0)
    for inp in (pts, np.concatenate([pts[:1], pts[:0:-1]])):
        c = Contour.from_points(inp, harmonics=16)
        np.testing.assert_allclose(c.point([0.0])[0], pts[0], atol=1e-3)
        f = c.evaluate([0.0])
        # counter-clockwise: the tangent turns left of the radius vector
        p, t = f.points[0], f.tangents[0]
        assert p[0] * t[1] - p[1] * t[0] > 0


def test_default_harmonics_follow_the_outline():
    """Round outlines get few harmonics, rectangle-like ones many more."""
    round_c = Contour.from_points(ellipse_points(3, 2, 400))
    phone = Contour.from_points(phone_outline())
    assert round_c.harmonics == HARMONICS_LADDER[0]
    assert phone.harmonics >= 4 * round_c.harmonics
    for c in (round_c, phone):
        assert c.fit_residual <= 5e-4 * c.scale * 1.0001


def test_exact_shapes_behind_the_same_interface():
    e = ellipse(3.0, 2.0)
    np.testing.assert_allclose(e.area, math.pi * 6.0, rtol=1e-13)
    st = star(amplitude=0.2, lobes=5)
    phi = np.linspace(0, 2 * np.pi, 50, endpoint=False)
    f = st.evaluate(np.linspace(0, st.length, 50, endpoint=False))
    r = np.hypot(f.points[:, 0], f.points[:, 1])
    ang = np.arctan2(f.points[:, 1], f.points[:, 0])
    np.testing.assert_allclose(r, 1 + 0.2 * np.cos(5 * ang), atol=1e-13)
    assert phi.shape == r.shape
    # star area: (1/2) int r^2 dphi = pi (1 + e^2 / 2)
    np.testing.assert_allclose(st.area, math.pi * (1 + 0.02), rtol=1e-13)
    assert np.any(st.curvature(np.linspace(0, st.length, 400)) < 0)  # concave


def test_centroid_of_a_shifted_asymmetric_blob():
    pts = blob_points() + [5.0, -3.0]
    c = Contour.from_points(pts, harmonics=12)
    # independent: polygon centroid of a dense sampling
    q = c.sample(20000)
    x, y = q[:, 0], q[:, 1]
    cr = x * np.roll(y, -1) - np.roll(x, -1) * y
    a = cr.sum() / 2
    cen = np.array([((x + np.roll(x, -1)) * cr).sum(), ((y + np.roll(y, -1)) * cr).sum()]) / (6 * a)
    np.testing.assert_allclose(c.centroid, cen, atol=1e-6)
    np.testing.assert_allclose(c.area, a, rtol=1e-6)


@pytest.mark.parametrize("kwargs,match", [
    ({"harmonics": 0}, "harmonics: expected an integer >= 1"),
    ({"harmonics": 2.5}, "harmonics: expected an integer >= 1"),
    ({"harmonics": 500}, "harmonics: 500 is too many"),
    ({"tolerance": -1.0}, "tolerance: expected a positive number"),
])
def test_bad_fit_options(kwargs, match):
    with pytest.raises(ValueError, match=match):
        Contour.from_points(ellipse_points(3, 2, 100), **kwargs)


def test_bad_coefficients():
    with pytest.raises(ValueError, match="coefficients: wrong shape"):
        Contour(np.ones((3, 3)))
    with pytest.raises(ValueError, match="positive area"):
        Contour([[1.0, 0.0, 0.0, -1.0]])  # clockwise circle
    with pytest.raises(ValueError, match="center"):
        Contour([[1.0, 0.0, 0.0, 1.0]], center=(np.nan, 0.0))


def test_evaluate_rejects_bad_s():
    c = ellipse(2.0, 1.0)
    with pytest.raises(ValueError, match="s: contains NaN"):
        c.evaluate([np.nan])
    with pytest.raises(ValueError, match="s: wrong shape"):
        c.evaluate(np.zeros((2, 2)))


def test_the_closest_simple_fit_is_kept_when_none_meets_the_tolerance():
    pts = phone_outline()
    c = Contour.from_points(pts, tolerance=1e-12)  # unreachable: every rung is tried
    assert c.harmonics == HARMONICS_LADDER[-1]
    assert c.fit_residual > 1e-12


def test_the_ladder_fit_is_the_direct_fit_at_the_chosen_harmonics():
    """The ladder slices one set of coefficients; a direct fit at H must agree."""
    t = 2 * np.pi * np.arange(600) / 600
    wavy = np.column_stack([(3 + 0.2 * np.cos(21 * t)) * np.cos(t),
                            (2 + 0.2 * np.cos(21 * t)) * np.sin(t)])  # needs more than 32
    for pts in (phone_outline(), wavy):
        chosen = Contour.from_points(pts)
        direct = Contour.from_points(pts, harmonics=chosen.harmonics)
        assert chosen.harmonics > HARMONICS_LADDER[0]
        np.testing.assert_array_equal(chosen.coefficients, direct.coefficients)
