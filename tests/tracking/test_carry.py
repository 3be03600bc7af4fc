"""Carrying contacts by world position: the nearest point of a contour, against brute force."""

import numpy as np
import pytest

from fcgrasp import Contour
from fcgrasp.geometry.fourier import evaluate_u
from fcgrasp.shapes import ellipse, phone_outline, star, superellipse
from fcgrasp.tracking import nearest_arc_length
from common import blob_points

#: Brute-force resolution: the densely sampled distance is never below the
#: true one, so ours may not exceed it (one-sided), whatever the resolution;
#: a wrong arc would be farther by much more than the sampling error.
DENSE = 20_000
#: The Newton polish ends at machine precision (relative to R).
EXACT = 1e-11


def shapes():
    return {
        "ellipse": ellipse(3.0, 2.0, center=(1.0, -2.0), angle=0.3),
        "thin_ellipse": ellipse(4.0, 0.5, angle=0.7),
        "superellipse": superellipse(2.0, 1.0, exponent=4.0),
        "star": star(amplitude=0.2, lobes=5),
        "phone_efd": Contour.from_points(phone_outline(), harmonics=32, nodes=512),
        "blob_efd": Contour.from_points(blob_points(300)),
    }


def _brute(contour, q):
    s = np.arange(DENSE) * (contour.length / DENSE)
    p = contour.point(s)
    d = np.linalg.norm(p[None, :, :] - q[:, None, :], axis=2)
    return d.min(axis=1)


@pytest.mark.parametrize("name", list(shapes()))
def test_nearest_point_matches_brute_force(name):
    contour = shapes()[name]
    rng = np.random.default_rng(5)
    s0 = rng.uniform(0, contour.length, 200)
    f = contour.evaluate(s0)
    # points a contact reaches between frames: off the curve by up to 5 % of R
    q = f.points + f.normals * rng.uniform(-0.05, 0.05, (200, 1)) * contour.scale
    s = nearest_arc_length(contour, q)
    assert s.shape == (200,) and np.all((s >= 0) & (s < contour.length))
    dist = np.linalg.norm(contour.point(s) - q, axis=1)
    excess = (dist - _brute(contour, q)) / contour.scale
    assert excess.max() <= EXACT, f"{name}: {excess.max():.3g} R farther than the nearest point"
    # the nearest point is where the offset started (the offset is below the radius of curvature)
    ok = np.abs(f.curvature) * np.abs(dist) < 0.5
    gap = np.abs((s - s0 + 0.5 * contour.length) % contour.length - 0.5 * contour.length)
    assert np.all(gap[ok] < 1e-6 * contour.length)


def test_points_on_the_contour_map_to_themselves():
    contour = ellipse(3.0, 2.0, angle=0.4)
    s0 = np.linspace(0, contour.length, 37, endpoint=False)
    s = nearest_arc_length(contour, contour.point(s0))
    gap = np.abs((s - s0 + 0.5 * contour.length) % contour.length - 0.5 * contour.length)
    np.testing.assert_array_less(gap, 1e-9 * contour.length)


def test_single_point_and_bad_input():
    contour = ellipse(3.0, 2.0)
    s = nearest_arc_length(contour, [3.5, 0.0])
    assert isinstance(s, float) and abs(s) < 1e-12
    with pytest.raises(ValueError, match="points"):
        nearest_arc_length(contour, np.zeros((3, 3)))
    with pytest.raises(ValueError, match="points"):
        nearest_arc_length(contour, [np.nan, 0.0])
    with pytest.raises(ValueError, match="samples"):
        nearest_arc_length(contour, [1.0, 0.0], samples=50)


@pytest.mark.parametrize("samples", [16, 32, 128, 256])
def test_sample_counts_agree(samples):
    contour = shapes()["phone_efd"]
    rng = np.random.default_rng(2)
    f = contour.evaluate(rng.uniform(0, contour.length, 50))
    q = f.points + 0.02 * contour.scale * f.normals
    ref = nearest_arc_length(contour, q)
    s = nearest_arc_length(contour, q, samples=samples)
    np.testing.assert_allclose(contour.point(s), contour.point(ref), atol=1e-9 * contour.scale)


@pytest.mark.parametrize("harmonics", [1, 13, 64, 300])
def test_coarse_fft_equals_the_direct_sum(harmonics):
    """The coarse pass folds the harmonics into one FFT beyond a few: same samples."""
    from fcgrasp._kernels.nearest import coarse_direct, coarse_fft

    rng = np.random.default_rng(harmonics)
    coef = rng.normal(size=(harmonics, 4)) / np.arange(1, harmonics + 1)[:, None] ** 2
    coef[0] = (3.0, 0.0, 0.0, 2.0)  # dominated by a counter-clockwise ellipse
    contour = Contour(coef, (1.0, -1.0), nodes=64)
    for n in (16, 64, 256):
        a = coarse_direct(contour.curve, n)
        b = coarse_fft(contour.curve, n)
        np.testing.assert_allclose(b, a, atol=1e-12, err_msg=f"n = {n}")
        exact = evaluate_u(contour.coefficients, contour.center, np.arange(n) / n)[:, :2]
        np.testing.assert_allclose(np.column_stack(a), exact, atol=1e-12)
