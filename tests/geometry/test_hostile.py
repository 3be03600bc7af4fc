"""Outlines nobody here wrote: huge, at odd scales, complex, crossing -- answered, never hung."""

import numpy as np
import pytest

import fcgrasp
from fcgrasp import Contour
from fcgrasp._kernels.polygon import self_intersects, self_intersects_pairs
from fcgrasp.geometry.contour import MAX_EXTENT, MIN_EXTENT
from fcgrasp.shapes import phone_outline
from common import MU


def test_grid_self_intersection_agrees_with_all_pairs():
    rng = np.random.default_rng(11)
    for trial in range(1500):
        n = int(rng.integers(4, 30))
        kind = trial % 3
        if kind == 0:
            xy = rng.uniform(-1, 1, (n, 2))  # mostly crossing
        elif kind == 1:
            t = np.sort(rng.uniform(0, 2 * np.pi, n))
            r = rng.uniform(0.5, 1.5, n)
            xy = np.column_stack([r * np.cos(t), r * np.sin(t)])  # simple star polygons
        else:
            xy = rng.integers(0, 4, (n, 2)).astype(float)  # touching and collinear cases
        assert self_intersects(xy) == self_intersects_pairs(xy), xy.tolist()


def test_grid_self_intersection_agrees_on_fuzzed_polygons():
    """Polygons sampled along their edges (near-collinear runs): the grid must prune by
    bounding boxes as the all-pairs test does, or rounding reports collinear edges as
    crossing (found by the fuzz benchmark)."""
    from common import brute_self_intersects, fuzz_case

    rng = np.random.default_rng(0)
    for k in range(400):
        pts = np.ascontiguousarray(fuzz_case(rng, ("jagged", "star_jitter", "triangle",
                                                   "pentagon")[k % 4]).points, dtype=float)
        assert self_intersects(pts) == self_intersects_pairs(pts) == brute_self_intersects(pts)


def test_a_large_outline_is_fitted_not_hung():
    n = 200_000  # the all-pairs test took minutes here; the grid takes well under a second
    t = 2 * np.pi * np.arange(n) / n
    r = 1 + 0.2 * np.cos(5 * t)
    c = Contour.from_points(np.column_stack([r * np.cos(t), r * np.sin(t)]))
    g = fcgrasp.synthesize(c, mu=MU)
    assert g.force_closure and c.n_input_points == n


@pytest.mark.parametrize("k", [1e-70, 1e-15, 1e-3, 1e3, 1e40, 1e70])
def test_grasps_do_not_depend_on_the_units(k):
    base = Contour.from_points(phone_outline())
    ref = fcgrasp.synthesize(base, mu=MU)
    g = fcgrasp.synthesize(Contour.from_points(phone_outline() * k), mu=MU)
    assert g.force_closure and g.quality == pytest.approx(ref.quality, abs=1e-6)
    assert g.opening / k == pytest.approx(ref.opening, rel=1e-6)


@pytest.mark.parametrize("k", [MIN_EXTENT * 1e-3, MAX_EXTENT * 1e3, 1e152, 1e-300])
def test_scales_the_computation_cannot_represent_are_refused_naming_the_input(k):
    with pytest.raises(ValueError, match=r"^xy: the outline spans .* rescale it"):
        Contour.from_points(phone_outline() * k)



def test_one_point_repeated_is_refused_for_its_points_not_its_scale():
    with pytest.raises(ValueError, match="^xy: expected at least 8 distinct points, got 1"):
        Contour.from_points(np.ones((10, 2)))

def test_complex_points_are_refused_not_truncated():
    z = phone_outline() @ np.array([1.0, 1j])
    with pytest.raises(ValueError, match="xy: expected real numbers"):
        Contour.from_points(np.column_stack([z, z]))


@pytest.mark.parametrize("call,match", [
    (lambda: fcgrasp.synthesize(None, mu=MU), "contour: expected Contour, got NoneType"),
    (lambda: fcgrasp.synthesize(Contour.from_points(phone_outline()), mu=MU, constraints=5),
     "constraints"),
    (lambda: fcgrasp.synthesize(Contour.from_points(phone_outline()), mu=MU,
                                max_iter=10**10), "max_iter: at most"),
    (lambda: fcgrasp.brute_force("phone", mu=MU), "contour: expected Contour"),
])
def test_wrong_types_are_value_errors_naming_the_argument(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def test_numpy_scalars_are_numbers():
    c = Contour.from_points(phone_outline(), tolerance=np.float32(1e-3))
    g = fcgrasp.synthesize(c, mu=np.float64(0.364), target_quality=np.float32(0.5),
                           max_iter=np.int64(50), start=(0.1, 0.6))
    assert g.status in ("converged", "stalled", "max_iter", "fails_on_input")
