"""Synthesis: known solutions, reliability over random starts, invariances, bad input."""

import math

import numpy as np
import pytest

from fcgrasp import Contour, brute_force, synthesize
from fcgrasp.synthesis import run_starts, spread_starts
from fcgrasp.shapes import ellipse, phone_outline, star
from common import ALPHA, MU, blob_points, convex_shapes, exact_theta


def _check_grasp_independently(g):
    """theta recomputed by arccos from the reported points and normals (eq. (5)-(6))."""
    th = exact_theta(g.points, g.normals)
    np.testing.assert_allclose(th, g.theta, atol=1e-9)
    assert (np.max(th) <= ALPHA) == g.force_closure or g.status == "collapsed"
    f = g.contour.evaluate(g.s)
    np.testing.assert_allclose(f.points, g.points, atol=1e-12)


def test_ellipse_grasps_are_the_axis_end_points():
    a, b = 3.0, 2.0
    c = ellipse(a, b)
    rng = np.random.default_rng(0)
    r = run_starts(c, mu=MU, starts=rng.uniform(0, 1, (200, 2)), target_quality=0.999999)
    assert r.force_closure.all()
    p = np.stack([c.point(r.s[:, 0]), c.point(r.s[:, 1])], axis=1)  # (B, 2, 2)
    major = np.all(np.isclose(np.abs(p[..., 0]), a, atol=1e-6) & np.isclose(p[..., 1], 0, atol=1e-5), axis=1)
    minor = np.all(np.isclose(p[..., 0], 0, atol=1e-5) & np.isclose(np.abs(p[..., 1]), b, atol=1e-6), axis=1)
    assert np.all(major | minor)
    g = synthesize(c, mu=MU)
    # multi-start: both are perfect; the smaller opening (the minor axis) wins
    np.testing.assert_allclose(sorted(g.points[:, 1]), [-b, b], atol=1e-4)
    assert g.opening == pytest.approx(2 * b, abs=1e-6)
    _check_grasp_independently(g)


@pytest.mark.parametrize("name", list(convex_shapes()))
def test_convex_shapes_reach_force_closure_from_almost_every_start(name):
    c = convex_shapes()[name]
    starts = np.random.default_rng(11).uniform(0, 1, (1000, 2))
    keep = np.abs(starts[:, 0] - starts[:, 1]) > 1e-6
    r = run_starts(c, mu=MU, starts=starts[keep])
    rate = r.force_closure.mean()
    assert rate >= 0.999, f"{name}: {rate:.4f} of starts reached force closure"
    # every reported force closure holds on the exact curve
    th = np.stack([exact_theta(np.stack([c.point([a])[0], c.point([b])[0]]),
                               np.stack([c.normal([a])[0], c.normal([b])[0]]))
                   for a, b in r.s[r.force_closure][:50]])
    assert np.all(th.max(axis=1) <= ALPHA)


@pytest.mark.parametrize("amplitude,lobes", [(0.2, 5), (0.15, 6)])
def test_concave_stars_multi_start_always_finds_force_closure(amplitude, lobes):
    single = run_starts(star(amplitude=amplitude, lobes=lobes), mu=MU,
                        starts=np.random.default_rng(1).uniform(0, 1, (400, 2)))
    stuck = 1 - single.force_closure.mean()
    assert stuck > 0.1, "the paper's local minima should trap some single starts"
    rng = np.random.default_rng(5)
    for k in range(25):
        c = star(amplitude=amplitude, lobes=lobes, radius=rng.uniform(0.1, 100),
                 angle=rng.uniform(0, 2 * np.pi), center=rng.normal(size=2) * 10)
        g = synthesize(c, mu=MU)
        assert g.force_closure, f"variant {k}: {g.reason}"
        _check_grasp_independently(g)


def test_collapsed_or_stuck_runs_are_never_grasps():
    c = star(amplitude=0.2, lobes=5)
    rng = np.random.default_rng(8)
    for law in ["lm", "gradient", "tanh"]:
        r = run_starts(c, mu=MU, starts=rng.uniform(0, 1, (300, 2)), law=law, max_iter=300)
        names = np.array(r.status_names)
        assert not np.any(r.force_closure & (names == "collapsed"))
        stuck = names == "stalled"
        assert np.all(r.theta[stuck & r.force_closure].max(axis=1) <= ALPHA)
        assert np.all(r.opening[r.force_closure] > 1e-3 * c.scale)
    # a start squeezed into one valley of the star: the contacts run together
    valley = 0.1 * c.length  # phi = pi / 5: r is smallest
    g = synthesize(c, mu=MU, start=((valley - 0.002 * c.length) / c.length,
                                    (valley + 0.002 * c.length) / c.length), law="gradient")
    if g.status == "collapsed":
        assert not g.force_closure


def _transformed(points, *, scale=1.0, angle=0.0, offset=(0.0, 0.0)):
    rot = np.array([[math.cos(angle), -math.sin(angle)], [math.sin(angle), math.cos(angle)]])
    return scale * points @ rot.T + np.asarray(offset)


def test_grasp_is_invariant_under_similarity_shift_and_orientation():
    pts = blob_points(360)
    base = synthesize(Contour.from_points(pts, harmonics=12), mu=MU)
    assert base.force_closure
    variants = {
        "translated": (pts + [40.0, -7.0], lambda p: p + [40.0, -7.0]),
        "scaled": (pts * 250.0, lambda p: p * 250.0),
        "rotated": (_transformed(pts, angle=1.1), lambda p: _transformed(p, angle=1.1)),
        "shifted": (np.roll(pts, 97, axis=0), lambda p: p),
        "reversed": (pts[::-1], lambda p: p),
    }
    for name, (inp, fwd) in variants.items():
        g = synthesize(Contour.from_points(inp, harmonics=12), mu=MU)
        assert g.force_closure, name
        expect = fwd(base.points)
        tol = 1e-4 * np.ptp(expect) if name != "scaled" else 250 * 1e-4 * np.ptp(base.points)
        got = g.points
        if np.linalg.norm(got[0] - expect[0]) > np.linalg.norm(got[0] - expect[1]):
            got = got[::-1]
        np.testing.assert_allclose(got, expect, atol=tol, err_msg=name)
        assert g.quality == pytest.approx(base.quality, abs=5e-3), name


@pytest.mark.parametrize("contour", [ellipse(3, 1.2), star(amplitude=0.2, lobes=5),
                                     Contour.from_points(phone_outline(), harmonics=64)],
                         ids=["ellipse", "star", "phone64"])
def test_multi_start_is_at_least_as_good_as_brute_force(contour):
    bf = brute_force(contour, mu=MU, samples=256)
    g = synthesize(contour, mu=MU)
    assert g.force_closure
    assert g.quality >= bf.quality - 1e-9
    _check_grasp_independently(bf)


def test_brute_force_finds_the_ellipse_axes():
    c = ellipse(3.0, 2.0)
    bf = brute_force(c, mu=MU, samples=64)
    assert bf.force_closure and bf.quality == pytest.approx(1.0, abs=1e-9)
    assert bf.opening == pytest.approx(4.0, abs=1e-9)  # ties: the smaller opening


def test_single_start_result_fields():
    c = ellipse(3.0, 2.0)
    g = synthesize(c, mu=MU, start=(0.1, 0.4))
    assert g.status == "converged" and g.force_closure and g.n_starts == 1
    assert g.quality >= g.target_quality
    assert g.trajectory.shape == (g.iterations + 1, 2) == g.trajectory_theta.shape
    np.testing.assert_allclose(g.start, [0.1 * c.length, 0.4 * c.length])
    np.testing.assert_allclose(g.trajectory[0], g.start)
    np.testing.assert_allclose(g.trajectory[-1], g.s)
    np.testing.assert_allclose(np.linalg.norm(g.normals, axis=1), 1.0)
    with pytest.raises(Exception):
        g.quality = 0.0  # frozen
    with pytest.raises(ValueError):
        g.s[0] = 1.0  # read-only arrays
    d = g.to_dict()
    assert set(d) >= {"status", "force_closure", "quality", "mu", "alpha_deg", "iterations",
                      "elapsed_ms", "opening", "contour", "contacts"}
    assert set(d["contacts"][0]) == {"s", "fraction", "point", "normal", "theta_deg",
                                     "input_theta_deg"}


def test_no_force_closure_is_an_answer():
    c = star(amplitude=0.2, lobes=5)
    g = synthesize(c, mu=1e-6, starts=4, max_iter=2)  # alpha = 6e-5 deg, 2 iterations
    assert not g.force_closure
    assert g.status == "no_force_closure"
    assert "no force-closure grasp from 4 starts" in g.reason
    g1 = synthesize(c, mu=1e-6, start=(0.02, 0.3), max_iter=2)
    assert not g1.force_closure and g1.status == "max_iter"


def test_spread_starts_cover_the_contour_without_symmetric_pairs():
    f = spread_starts(32)
    assert f.shape == (32, 2) and np.all((f >= 0) & (f < 1))
    gap = np.mod(f[:, 1] - f[:, 0], 1.0)
    assert np.all((gap >= 0.25) & (gap < 0.75))
    assert len(np.unique(np.round(gap, 9))) == 32


@pytest.mark.parametrize("kwargs,match", [
    ({"mu": 0.0}, "mu: expected a positive"),
    ({"mu": float("nan")}, "mu: expected a positive"),
    ({"mu": "x"}, "mu: expected a positive"),
    ({"mu": MU, "start": (0.2, 0.2)}, "start: the two contacts of a start must differ"),
    ({"mu": MU, "start": (0.2, 1.0)}, r"start: fractions must lie in \[0, 1\)"),
    ({"mu": MU, "start": (-0.1, 0.5)}, r"start: fractions must lie in \[0, 1\)"),
    ({"mu": MU, "start": (0.1, 0.2, 0.3)}, "start: wrong shape"),
    ({"mu": MU, "starts": 0}, "starts: expected an integer >= 1"),
    ({"mu": MU, "starts": [[0.1, np.nan]]}, "starts: fractions"),
    ({"mu": MU, "start": (0.1, 0.2), "starts": 3}, "either start or starts"),
    ({"mu": MU, "law": "fast"}, "law: unknown law"),
    ({"mu": MU, "target_quality": 1.0}, r"target_quality: expected a number in \[0, 1\)"),
    ({"mu": MU, "max_iter": 0}, "max_iter: expected an integer >= 1"),
])
def test_bad_arguments(kwargs, match):
    with pytest.raises(ValueError, match=match):
        synthesize(ellipse(2.0, 1.0), **kwargs)
