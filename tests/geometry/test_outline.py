"""The input outline's own queries (issue 11): noise level, nearest points, normals, resampling.

Every expectation is computed here from the geometry (brute-force point-to-segment search,
exact curves), not from fcgrasp.
"""

import math

import numpy as np
import pytest

from fcgrasp.geometry.outline import Outline, edge_sagitta, noise_level, resample, vertex_distance
from common import (RadialCurve, brute_nearest, edge_sampled, polygon_edge_normals,
                    segment_distances, star_polygon, uneven_phases)

#: The difference-based estimator's spread over 2000 samples is a few %; allow 20 %.
NOISE_RTOL = 0.2
#: ... and a clean, well-sampled smooth curve reads as (almost) noise-free.
CLEAN_NOISE_R = 2e-5

CURVES = {
    "limacon": RadialCurve([0.25], [0.0], size=2.0),
    "three_harmonics": RadialCurve([0.1, 0.0, 0.05], [0.0, 0.08, 0.0], size=5.0,
                                   center=(3.0, -1.0), angle=0.4),
    "five_lobes": RadialCurve([0, 0, 0, 0, 0.1], [0, 0, 0, 0, 0.0], size=1e-2),
}


def _uniform(n):
    return 2 * math.pi * np.arange(n) / n


@pytest.mark.parametrize("name", list(CURVES))
@pytest.mark.parametrize("n", [400, 2000])
@pytest.mark.parametrize("sigma_r", [1e-4, 3e-4, 1e-3, 3e-3])
def test_noise_level_recovers_white_normal_noise(name, n, sigma_r):
    curve = CURVES[name]
    sigma = sigma_r * curve.scale
    rng = np.random.default_rng(int(sigma_r * 1e5) + n)
    est = noise_level(curve.sample(_uniform(n), sigma, rng))
    assert est == pytest.approx(sigma, rel=NOISE_RTOL)


def test_noise_level_recovers_noise_above_the_spacing():
    """Noise above the sample spacing (3e-3 R against 1.3e-3 R) tilts the neighbours' chord
    (the lag-1 estimate is 0.66 of the noise): the chords of farther vertices are used."""
    curve = CURVES["limacon"]
    sigma = 3e-3 * curve.scale
    est = noise_level(curve.sample(_uniform(5000), sigma, np.random.default_rng(1)))
    assert est == pytest.approx(sigma, rel=NOISE_RTOL)


@pytest.mark.parametrize("name", list(CURVES))
@pytest.mark.parametrize("n", [400, 2000, 5000])
def test_noise_level_of_clean_samples_is_about_zero(name, n):
    curve = CURVES[name]
    assert noise_level(curve.sample(_uniform(n))) < CLEAN_NOISE_R * curve.scale
    # a clean polygon (corners, flat sides) too
    v = star_polygon(np.random.default_rng(n), 12) * curve.size
    assert noise_level(edge_sampled(v, 25)) < 1e-9 * curve.scale


def test_noise_level_of_few_clean_samples_is_small():
    """30 clean samples of a five-lobed curve: the differences read the curvature's variation
    between far-apart samples as noise (8e-3 R), the top of the spectrum does not."""
    curve = CURVES["five_lobes"]
    assert noise_level(curve.sample(_uniform(30))) < 1e-3 * curve.scale


@pytest.mark.parametrize("ratio", [10, 100, 1000])
def test_noise_level_of_few_clean_uneven_samples_is_small(ratio):
    curve = CURVES["three_harmonics"]
    for seed in range(5):
        phi = uneven_phases(np.random.default_rng(seed), 31, ratio)
        assert noise_level(curve.sample(phi)) < 2e-3 * curve.scale


@pytest.mark.parametrize("sigma_r", [3e-4, 1e-3])
def test_noise_level_recovers_noise_on_uneven_samples(sigma_r):
    """Gaps log-uniform over a ratio of 100: each difference is scaled by its own noise."""
    curve = CURVES["three_harmonics"]
    for seed in range(5):
        rng = np.random.default_rng(seed)
        phi = uneven_phases(rng, 400, 100)
        est = noise_level(curve.sample(phi, sigma_r * curve.scale, rng))
        assert est == pytest.approx(sigma_r * curve.scale, rel=NOISE_RTOL)


def _random_polygons():
    rng = np.random.default_rng(7)
    out = []
    for k in range(6):
        v = star_polygon(rng, int(rng.integers(5, 30)))
        per = rng.integers(1, 40, v.shape[0])  # some edges not subdivided at all: long ones
        out.append(edge_sampled(v, per) * 10.0 ** rng.uniform(-3, 3))
    return out


@pytest.mark.parametrize("k", range(6))
def test_nearest_is_the_brute_force_nearest_point(k):
    pts = _random_polygons()[k]
    outline = Outline(pts)
    r = outline.length / (2 * math.pi)
    rng = np.random.default_rng(k)
    centre = pts.mean(axis=0)
    q = np.vstack([
        centre + rng.uniform(-1.5, 1.5, (300, 2)) * r,                  # inside and around
        pts[rng.integers(pts.shape[0], size=100)] + rng.normal(0, 1e-3 * r, (100, 2)),  # close
        centre + rng.normal(0, 20.0, (50, 2)) * r,                      # far away
    ])
    dist, foot, arc = outline.nearest(q)
    bd, bf = brute_nearest(pts, q)
    np.testing.assert_allclose(dist, bd, rtol=0, atol=1e-12 * r + 1e-9 * bd.max())
    # the point itself wherever the nearest point is unique (a vertex is the foot of both its
    # edges: feet that coincide are one point; two far-apart feet within 1e-7 R are a tie)
    unique = np.ones(q.shape[0], dtype=bool)
    for i, qi in enumerate(q):
        d, f, _ = segment_distances(pts, qi)
        tied = d <= d.min() + 1e-7 * r
        unique[i] = np.linalg.norm(f[tied] - bf[i], axis=1).max() < 1e-9 * r
    assert unique.mean() > 0.9
    # its arc length is where that point is along the polygon
    cum = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(np.vstack([pts, pts[:1]]),
                                                                  axis=0), axis=1))])
    for i in np.nonzero(unique)[0][:50]:
        d, f, t = segment_distances(pts, q[i])
        j = int(np.argmin(d))
        s = (cum[j] + t[j] * (cum[j + 1] - cum[j])) % outline.length
        gap = abs(arc[i] - s)
        assert min(gap, outline.length - gap) < 1e-9 * outline.length


@pytest.mark.parametrize("k", range(6))
def test_vertex_distance_is_the_brute_force_distance_to_the_nearest_point(k):
    pts = _random_polygons()[k]
    rng = np.random.default_rng(10 + k)
    r = np.ptp(pts, axis=0).max()
    q = np.vstack([pts.mean(axis=0) + rng.uniform(-1.5, 1.5, (300, 2)) * r,
                   pts[rng.integers(pts.shape[0], size=100)] + rng.normal(0, 1e-3 * r, (100, 2)),
                   pts.mean(axis=0) + rng.normal(0, 20.0, (50, 2)) * r])
    d = q[:, None, :] - pts[None, :, :]
    brute = np.sqrt(np.min(d[..., 0] * d[..., 0] + d[..., 1] * d[..., 1], axis=1))
    np.testing.assert_array_equal(vertex_distance(pts, q), brute)
    np.testing.assert_array_equal(vertex_distance(pts, pts), np.zeros(pts.shape[0]))


def _edge_queries(v, per, margin):
    """Arc lengths on each edge's interior at least ``margin`` from its corners, and the
    edges' inward normals."""
    pts = edge_sampled(v, per)
    lens = np.linalg.norm(np.roll(v, -1, axis=0) - v, axis=1)
    start = np.concatenate([[0.0], np.cumsum(lens)[:-1]])
    arcs, normals = [], []
    n_v = polygon_edge_normals(v)
    for k in range(v.shape[0]):
        if lens[k] > 2 * margin:
            arcs.append(start[k] + np.linspace(margin, lens[k] - margin, 7))
            normals.append(np.repeat(n_v[k][None], 7, axis=0))
    return pts, np.concatenate(arcs), np.vstack(normals)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_normals_on_an_edge_interior_are_the_edge_normal(seed):
    v = star_polygon(np.random.default_rng(seed), 10)
    outline = Outline(edge_sampled(v, 30))
    r = outline.length / (2 * math.pi)
    w = outline.window(r)
    # queries off the corners by the window (a clean polygon has none: then just off them)
    pts, arcs, normals = _edge_queries(v, 30, 1.01 * w + 1e-6 * outline.length)
    got = outline.normals(arcs, half_width=w)
    np.testing.assert_allclose(got, normals, atol=1e-9)


def test_normals_near_a_corner_are_the_edge_normal():
    v = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]])
    outline = Outline(edge_sampled(v, 20))  # spacing 0.1; clean: no window
    w = outline.window(outline.length / (2 * math.pi))
    # on the bottom edge, half a sample spacing from its corners (inside the old window)
    arcs = np.array([0.05, 2.0 - 0.05])
    got = outline.normals(arcs, half_width=w)
    np.testing.assert_allclose(got, [[0.0, 1.0], [0.0, 1.0]], atol=1e-6)


@pytest.mark.parametrize("n", [512, 4096])
def test_normals_on_a_finely_sampled_circle_are_radial(n):
    radius, centre = 3.0, np.array([1.0, -2.0])
    t = 2 * math.pi * np.arange(n) / n
    outline = Outline(centre + radius * np.column_stack([np.cos(t), np.sin(t)]))
    w = outline.window(radius)
    arcs = np.random.default_rng(n).uniform(0, outline.length, 200)
    got = outline.normals(arcs, half_width=w)
    # the point at that arc length along the polygon, and the radial direction there
    cum = np.concatenate([[0.0], np.cumsum(np.linalg.norm(
        np.diff(np.vstack([outline.points, outline.points[:1]]), axis=0), axis=1))])
    k = np.searchsorted(cum, arcs, side="right") - 1
    frac = (arcs - cum[k]) / (cum[k + 1] - cum[k])
    p = outline.points[k] + frac[:, None] * (outline.points[(k + 1) % n] - outline.points[k])
    radial = (centre - p) / np.linalg.norm(centre - p, axis=1)[:, None]
    err = np.arccos(np.clip(np.sum(got * radial, axis=1), -1, 1))
    # the polygon itself turns by 2 pi / n per edge: the normal is good to one edge's turn
    assert err.max() <= 2 * math.pi / n


@pytest.mark.parametrize("m", [7, 100, 1024, 5000])
def test_resample_keeps_the_first_point_and_is_uniform_in_arc_length(m):
    rng = np.random.default_rng(m)
    v = star_polygon(rng, 9) * 50.0
    pts = edge_sampled(v, rng.integers(1, 30, 9))
    pts = np.roll(pts, -5, axis=0)
    out = resample(pts, m)
    assert out.shape == (m, 2)
    np.testing.assert_array_equal(out[0], pts[0])
    # every point on the polygon, at arc lengths k L / m from the first point
    closed = np.vstack([pts, pts[:1]])
    cum = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(closed, axis=0), axis=1))])
    length = cum[-1]
    s = []
    for q in out:
        d, _, t = segment_distances(pts, q)
        j = int(np.argmin(d))
        assert d[j] < 1e-9 * length
        s.append(cum[j] + t[j] * (cum[j + 1] - cum[j]))
    s = np.array(s)
    s[np.isclose(s, length, rtol=0, atol=1e-9 * length)] = 0.0
    np.testing.assert_allclose(np.sort(s), np.arange(m) * length / m, rtol=0, atol=1e-9 * length)


@pytest.mark.parametrize("seed", range(4))
def test_corners_of_a_polygon_sampled_along_its_sides_are_its_vertices(seed):
    rng = np.random.default_rng(seed)
    v = star_polygon(rng, int(rng.integers(3, 40)))  # counter-clockwise
    size = 10.0 ** rng.uniform(-3, 3)
    c, s = math.cos(seed), math.sin(seed)
    v = (v @ np.array([[c, -s], [s, c]]).T) * size + rng.uniform(-500, 500, 2) * size
    pts = edge_sampled(v, rng.integers(2, 30, v.shape[0]))
    corners = Outline(np.roll(pts, 7, axis=0)).corners()
    assert corners is not None and corners.shape == v.shape
    k = int(np.argmin(np.linalg.norm(v - corners[0], axis=1)))
    np.testing.assert_array_equal(corners, np.roll(v, -k, axis=0))


def test_corners_only_for_straight_sides():
    v = star_polygon(np.random.default_rng(3), 12)
    assert Outline(v).corners() is None  # its vertices alone: nothing says the sides are straight
    noisy = edge_sampled(v, 20) + np.random.default_rng(0).normal(0, 1e-6, (240, 2))
    assert Outline(noisy).corners() is None
    curve = CURVES["limacon"]
    assert Outline(curve.sample(_uniform(300))).corners() is None


def test_edge_sagitta_of_a_sampled_circle_and_of_straight_sides():
    for n, r in [(12, 1.0), (40, 3.0), (400, 0.01)]:
        t = 2 * math.pi * np.arange(n) / n
        pts = np.column_stack([r * np.cos(t), r * np.sin(t)])
        exact = r * (1 - math.cos(math.pi / n))  # the arc's distance from its chord
        np.testing.assert_allclose(edge_sagitta(pts), exact, rtol=0.05)
    # uneven samples: each edge's own sagitta l**2 / (8 r)
    t = np.sort(np.random.default_rng(0).uniform(0, 2 * math.pi, 60))
    pts = np.column_stack([np.cos(t), np.sin(t)])
    chord = np.linalg.norm(np.roll(pts, -1, axis=0) - pts, axis=1)
    np.testing.assert_allclose(edge_sagitta(pts), chord ** 2 / 8, rtol=0.1)
    # a polygon sampled along its sides: its sides are their own curve
    v = star_polygon(np.random.default_rng(2), 9)
    assert np.all(edge_sagitta(edge_sampled(v, 6)) == 0.0)
    # turns the noise could make imply no curvature
    line = np.column_stack([np.linspace(0, 1, 50), np.random.default_rng(1).normal(0, 1e-4, 50)])
    closed = np.vstack([line, [[1.0, 1.0], [0.0, 1.0]]])
    assert edge_sagitta(closed, 1e-4)[5:45].max() == 0.0
