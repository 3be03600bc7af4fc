"""Force-closure errors and Jacobians against independent computations."""

import math

import numpy as np
import pytest

from fcgrasp import Contour
from fcgrasp.closure import (appendix_jacobians, contact_errors, error_jacobian,
                             friction_half_angle, is_force_closure, lyapunov_gradient, quality,
                             signed_errors)
from fcgrasp.shapes import ellipse, phone_outline
from common import MU, exact_shapes, exact_theta, fd_gradient as _fd

FD_RTOL = 1e-6  # 4th-order central differences through the arc-length table


def _step(contour):
    """FD step: 1e-3 of the smaller of R and the smallest radius of curvature."""
    kmax = np.abs(contour.curvature(np.linspace(0, contour.length, 2000))).max()
    return 1e-3 * min(contour.scale, 1.0 / kmax)


def _random_pairs(contour, n, rng, *, margin=0.05):
    """Random pairs away from theta = 0 and pi (where theta is not differentiable)."""
    s = rng.uniform(0, contour.length, (4 * n, 2))
    th = contact_errors(contour, s)
    d = np.linalg.norm(contour.point(s[:, 0]) - contour.point(s[:, 1]), axis=1)
    ok = (th.min(axis=1) > margin) & (th.max(axis=1) < math.pi - margin) & (d > 0.05 * contour.scale)
    return s[ok][:n]


def _shapes():
    shapes = exact_shapes()
    shapes["phone_efd32"] = Contour.from_points(phone_outline(), harmonics=32)
    return shapes


@pytest.mark.parametrize("name,contour", list(_shapes().items()))
def test_error_jacobian_matches_finite_differences(name, contour):
    s = _random_pairs(contour, 200, np.random.default_rng(7))
    h = _step(contour)
    fd = _fd(lambda x: signed_errors(contour, x), s, h)
    jac = error_jacobian(contour, s)
    scale = np.max(np.abs(jac), axis=(1, 2), keepdims=True)
    np.testing.assert_allclose(jac / scale, fd / scale, atol=FD_RTOL, err_msg=name)


@pytest.mark.parametrize("name,contour", list(_shapes().items()))
def test_appendix_jacobians_against_finite_differences_and_the_compiled_gradient(name, contour):
    s = _random_pairs(contour, 200, np.random.default_rng(3))
    a1, a2 = appendix_jacobians(contour, s)
    h = _step(contour)
    fd = _fd(lambda x: contact_errors(contour, x), s, h)  # d theta_i / d s_j
    scale = np.maximum(np.abs(fd).max(axis=(1, 2)), 1.0)[:, None]
    np.testing.assert_allclose(a1 / scale, fd[:, 0, :] / scale, atol=FD_RTOL, err_msg=name)
    np.testing.assert_allclose(a2 / scale, fd[:, 1, :] / scale, atol=FD_RTOL, err_msg=name)
    th = contact_errors(contour, s)
    paper = a1 * th[:, :1] + a2 * th[:, 1:]  # A1^T e1 + A2^T e2 of eq. (8)
    ours = lyapunov_gradient(contour, s)
    np.testing.assert_allclose(ours, paper, rtol=1e-9, atol=1e-12 * np.abs(paper).max())


def test_gradient_is_exact_at_and_near_the_goal():
    """At a perfect grasp the Appendix formula is 0 * inf; J^T phi stays exact."""
    a, b = 3.0, 2.0
    c = ellipse(a, b)
    goal = np.array([0.0, 0.5 * c.length])  # the two ends of the major axis
    th0 = contact_errors(c, goal)
    assert th0.max() < 1e-12
    a1, _ = appendix_jacobians(c, goal)
    assert not np.all(np.isfinite(a1)), "the paper's k = -1/sqrt(1 - x^2) is singular here"
    g0 = lyapunov_gradient(c, goal)
    assert np.all(np.isfinite(g0)) and np.abs(g0).max() < 1e-12
    # near the goal V is quadratic: grad V = J^T J ds to second order in ds
    jac = error_jacobian(c, goal)
    hess = jac.T @ jac
    v = np.array([0.6, -0.8])
    for eps in [1e-3, 1e-6, 1e-9, 1e-12]:
        g = lyapunov_gradient(c, goal + eps * v)
        np.testing.assert_allclose(g, hess @ (eps * v), rtol=1e-2, atol=1e-14,
                                   err_msg=f"eps={eps}")


def test_theta_is_the_arccos_of_eq_5_and_6():
    c = exact_shapes()["star5"]
    s = np.random.default_rng(2).uniform(0, c.length, (300, 2))
    f1, f2 = c.evaluate(s[:, 0]), c.evaluate(s[:, 1])
    ref = np.array([exact_theta(np.stack([p1, p2]), np.stack([n1, n2]))
                    for p1, p2, n1, n2 in zip(f1.points, f2.points, f1.normals, f2.normals)])
    np.testing.assert_allclose(contact_errors(c, s), ref, atol=1e-7)


def test_known_grasps_on_an_ellipse():
    c = ellipse(3.0, 2.0)
    L = c.length
    for pair in ([0.0, L / 2], [L / 4, 3 * L / 4]):
        np.testing.assert_allclose(contact_errors(c, pair), [0, 0], atol=1e-12)
        assert is_force_closure(contact_errors(c, pair), MU)
        assert quality(contact_errors(c, pair), MU) == pytest.approx(1.0)
    # two points on the same side are far from force closure
    th = contact_errors(c, [0.05 * L, 0.2 * L])
    assert not is_force_closure(th, MU) and quality(th, MU) < 0


def test_quality_and_force_closure_definitions():
    alpha = math.atan(0.5)
    th = np.array([[0.0, 0.0], [alpha, 0.1], [alpha * 1.01, 0.0], [0.5 * alpha, 0.25 * alpha]])
    np.testing.assert_allclose(quality(th, 0.5), [1.0, 0.0, -0.01, 0.5])
    np.testing.assert_array_equal(is_force_closure(th, 0.5), [True, True, False, True])
    assert friction_half_angle(0.364) == pytest.approx(math.radians(20.0), abs=1e-4)


@pytest.mark.parametrize("mu", [0, -1, float("nan"), float("inf"), "abc", None, True])
def test_bad_mu(mu):
    with pytest.raises(ValueError, match="mu: expected a positive"):
        friction_half_angle(mu)


def test_bad_pairs():
    c = ellipse(2.0, 1.0)
    with pytest.raises(ValueError, match=r"s: wrong shape"):
        contact_errors(c, [1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="s: contains NaN"):
        contact_errors(c, [np.nan, 1.0])
