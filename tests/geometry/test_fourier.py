"""Arc-length tables against independent integrals."""

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.special import ellipe

from fcgrasp.geometry.fourier import arc_length_table, evaluate_s, evaluate_u
from fcgrasp.shapes import ellipse


@pytest.mark.parametrize("a,b", [(3.0, 2.0), (10.0, 1.0), (1.0, 1.0)])
def test_perimeter_matches_elliptic_integral(a, b):
    coef = np.array([[a, 0.0, 0.0, b]])
    _, _, _, length = arc_length_table(coef, np.zeros(2))
    m = 1.0 - (min(a, b) / max(a, b)) ** 2
    np.testing.assert_allclose(length, 4 * max(a, b) * ellipe(m), rtol=1e-13)


@pytest.mark.parametrize("nodes,tol", [(2048, 2e-10), (512, 2e-7)])  # measured 4e-11, 5e-8
def test_position_error_of_the_table_on_a_10_to_1_ellipse(nodes, tol):
    """s(p(s)) recomputed by adaptive quadrature from the exact parameter."""
    a, b = 10.0, 1.0
    c = ellipse(a, b, nodes=nodes)
    s = np.random.default_rng(0).uniform(0, c.length, 100)
    p = c.point(s)
    t = np.mod(np.arctan2(p[:, 1] / b, p[:, 0] / a), 2 * np.pi)
    speed = lambda x: np.hypot(a * np.sin(x), b * np.cos(x))  # noqa: E731
    s_exact = np.array([quad(speed, 0, x, epsabs=1e-13, epsrel=1e-13, limit=400)[0] for x in t])
    err = np.abs(np.mod(s_exact - s + c.length / 2, c.length) - c.length / 2) / c.length
    assert err.max() < tol, f"relative position error {err.max():.2e} >= {tol}"


def test_evaluate_u_derivatives_against_finite_differences():
    rng = np.random.default_rng(1)
    coef = rng.normal(size=(6, 4)) / np.arange(1, 7)[:, None] ** 2
    u = rng.uniform(0, 1, 50)
    h = 1e-5
    f = evaluate_u(coef, np.zeros(2), u)
    fp = evaluate_u(coef, np.zeros(2), u + h)
    fm = evaluate_u(coef, np.zeros(2), u - h)
    np.testing.assert_allclose(f[:, 2:4], (fp[:, :2] - fm[:, :2]) / (2 * h), atol=1e-7)
    np.testing.assert_allclose(f[:, 4:6], (fp[:, 2:4] - fm[:, 2:4]) / (2 * h), atol=1e-5)


def test_tangent_is_the_arc_length_derivative_of_the_point():
    c = ellipse(3.0, 1.0, angle=0.4)
    s = np.linspace(0, c.length, 37, endpoint=False)
    h = 1e-5 * c.scale
    fd = (c.point(s + h) - c.point(s - h)) / (2 * h)
    np.testing.assert_allclose(evaluate_s(c.curve, s)[:, 2:4], fd, atol=1e-8)
    np.testing.assert_allclose(np.linalg.norm(fd, axis=1), 1.0, atol=1e-8)


def test_table_starts_at_zero_and_wraps():
    c = ellipse(2.0, 1.0)
    np.testing.assert_allclose(c.point([0.0])[0], [2.0, 0.0], atol=1e-14)
    np.testing.assert_allclose(c.point([c.length])[0], [2.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(c.point([-0.25 * c.length]), c.point([0.75 * c.length]),
                               atol=1e-12)
