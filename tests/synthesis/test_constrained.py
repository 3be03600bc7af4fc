"""Synthesis under unilateral constraints (Section V), checked on the exact pen shapes."""

import math

import numpy as np
import pytest

import fcgrasp
from fcgrasp import brute_force, synthesize
from fcgrasp.shapes import pen
from fcgrasp.synthesis import run_starts
from common import ALPHA, MU, exact_theta, superellipse_normals, superellipse_residual

EXPONENT = 4.0


def _exact_check(points, length, width):
    """Force closure of a pair on the exact superellipse, from its implicit equation."""
    a, b = 0.5 * length, 0.5 * width
    assert superellipse_residual(points, a, b, EXPONENT).max() < 1e-9
    n = superellipse_normals(points, a, b, EXPONENT)
    return np.max(exact_theta(points, n))


def test_fig6_pen_with_and_without_the_opening_constraint():
    c = pen(10.0, 1.0)
    start = (0.02, 0.52)  # fingers near the two ends
    free = synthesize(c, mu=MU, start=start)
    assert free.force_closure
    np.testing.assert_allclose(np.sort(free.points[:, 0]), [-5.0, 5.0], atol=1e-3)
    assert _exact_check(free.points, 10, 1) <= ALPHA
    held = synthesize(c, mu=MU, start=start, max_opening=3.0)
    assert held.force_closure and held.opening <= 3.0
    np.testing.assert_allclose(np.sort(held.points[:, 1]), [-0.5, 0.5], atol=1e-3)
    assert np.abs(held.points[:, 0]).max() < 1.0  # across the width, not at an end
    assert _exact_check(held.points, 10, 1) <= ALPHA
    assert held.trajectory_active[0, 0] and not held.trajectory_active[-1, 0]
    assert held.constraints[0] == {"name": "max_opening", "value": pytest.approx(held.opening),
                                   "limit": 3.0, "holds": True}


@pytest.mark.parametrize("length,d_max", [(4.0, 2.0), (6.0, 1.5), (10.0, 3.0), (10.0, 7.0)])
def test_every_grasp_from_1000_starts_respects_d_max_on_the_exact_pen(length, d_max):
    c = pen(length, 1.0)
    starts = np.random.default_rng(int(length * 10 + d_max)).uniform(0, 1, (1000, 2))
    starts = starts[np.abs(starts[:, 0] - starts[:, 1]) > 1e-6]
    r = run_starts(c, mu=MU, starts=starts, max_opening=d_max)
    ok = r.force_closure
    assert ok.mean() > 0.5, f"only {ok.mean():.1%} of starts reached a grasp"
    p = np.stack([c.point(r.s[ok, 0]), c.point(r.s[ok, 1])], axis=1)
    assert np.all(np.linalg.norm(p[:, 0] - p[:, 1], axis=1) < d_max)
    worst = max(_exact_check(pair, length, 1.0) for pair in p)
    assert worst <= ALPHA
    # the multi-start answer too
    g = synthesize(c, mu=MU, max_opening=d_max)
    assert g.force_closure and g.opening < d_max
    assert _exact_check(g.points, length, 1.0) <= ALPHA


@pytest.mark.parametrize("length", [4.0, 10.0])
def test_d_max_below_the_narrowest_grasp_is_no_grasp_every_time(length):
    c = pen(length, 1.0)
    # the narrowest force-closure opening, by brute force over 1024 samples: rounded tips
    # allow grasps across the taper a little narrower than the width
    narrowest = None
    for d in np.linspace(0.3, 1.0, 15):
        if brute_force(c, mu=MU, samples=1024, max_opening=d).force_closure:
            narrowest = d
            break
    assert narrowest is not None and narrowest < 1.0
    d_max = 0.8 * narrowest
    starts = np.random.default_rng(3).uniform(0, 1, (1000, 2))
    starts = starts[np.abs(starts[:, 0] - starts[:, 1]) > 1e-6]
    r = run_starts(c, mu=MU, starts=starts, max_opening=d_max)
    assert not r.force_closure.any()
    g = synthesize(c, mu=MU, max_opening=d_max)
    assert not g.force_closure
    assert g.status == "violated" and g.violated == ("max_opening",)
    assert "no force-closure grasp satisfies max_opening" in g.reason
    assert g.opening < d_max  # what is returned is inside the constraint, but no grasp


def test_min_opening_and_avoided_arcs_hold_on_every_grasp():
    c = pen(6.0, 1.0)
    starts = np.random.default_rng(5).uniform(0, 1, (300, 2))
    r = run_starts(c, mu=MU, starts=starts, min_opening=2.0)
    ok = r.force_closure
    assert ok.any() and np.all(r.opening[ok] > 2.0)
    g = synthesize(c, mu=MU, min_opening=2.0)
    assert g.force_closure and g.opening > 2.0
    np.testing.assert_allclose(np.sort(np.abs(g.points[:, 0])), [3.0, 3.0], atol=1e-3)
    # keep out of the middle of both long sides: the grasp moves along them
    arcs = [(0.2, 0.3), (0.7, 0.8)]
    g = synthesize(c, mu=MU, avoid=arcs, max_opening=2.0)
    assert g.force_closure
    f = g.fractions
    for a, b in arcs:
        assert np.all((f < a) | (f >= b)), f
    assert all(rep["holds"] for rep in g.constraints)
    r = run_starts(c, mu=MU, starts=starts, avoid=arcs)
    f = r.s[r.force_closure] / c.length
    for a, b in arcs:
        assert np.all((f < a) | (f >= b))


def test_soft_preferences_rank_grasps_of_equal_quality():
    c = pen(10.0, 1.0, center=(2.0, 1.0))
    near = synthesize(c, mu=MU, max_opening=3.0, prefer_center=True)
    assert near.force_closure
    mid = near.points.mean(axis=0)
    assert near.constraints[1]["name"] == "center" and near.constraints[1]["holds"]
    # among the grasps found, one nearest the centroid -- up to the soft tie
    # SOFT_TOLERANCE of V = d^2 / (2 R^2), within which the smaller opening wins
    from fcgrasp.synthesis.synthesize import SOFT_TOLERANCE

    r = run_starts(c, mu=MU, starts=32, max_opening=3.0)
    ok = r.force_closure & (r.quality >= 0.99)
    mids = 0.5 * (c.point(r.s[ok, 0]) + c.point(r.s[ok, 1]))
    d2 = np.sum((mids - c.centroid) ** 2, axis=1)
    got = np.sum((mid - c.centroid) ** 2)
    assert got <= d2.min() + 2 * SOFT_TOLERANCE * c.scale ** 2 + 1e-9
    far = synthesize(c, mu=MU, max_opening=3.0)  # without the preference: any width grasp
    assert np.linalg.norm(mid - c.centroid) < 0.5 * c.scale
    assert near.quality >= far.quality - 0.05
    flat = synthesize(c, mu=MU, prefer_flat=True)
    assert flat.force_closure
    assert np.abs(flat.contour.curvature(flat.s)).max() < 0.05  # the flat sides, not the tips


def test_to_dict_reports_every_constraint():
    c = pen(6.0, 1.0)
    d = synthesize(c, mu=MU, max_opening=2.0, min_opening=0.5, prefer_center=True,
                   avoid=[(0.9, 0.95)]).to_dict()
    names = [x["name"] for x in d["constraints"]]
    assert names == ["max_opening", "min_opening", "avoid", "center"]
    for x in d["constraints"]:
        assert set(x) == {"name", "value", "limit", "holds"}
        assert x["holds"] is True
    assert math.isclose(d["constraints"][0]["value"], d["opening"], rel_tol=1e-9)


@pytest.mark.parametrize("aspect", [4.0, 6.0, 10.0, 15.0, 20.0])
def test_fig6_from_the_ends_converges_within_the_default_cap(aspect):
    """Fig. 6's situation on pens of aspect 4 to 20, d_max from 1.2 widths to half the length:
    the default (LM) law reaches a grasp across the width within its default cap, also where
    the opening goal d_max / 2 is below the width (unreachable: released at the minimum of V_c)."""
    c = pen(aspect, 1.0)
    for d_max in (1.2, 1.7, 3.0, 0.5 * aspect):
        for start in ((0.02, 0.52), (0.01, 0.51), (0.98, 0.48)):
            g = synthesize(c, mu=MU, start=start, max_opening=d_max)
            assert g.force_closure, (aspect, d_max, start, g.status, g.reason)
            assert g.iterations <= fcgrasp.LevenbergMarquardt.default_max_iter
            assert g.opening < d_max
            # across the width (the pen's flat sides are 1 apart)
            assert g.opening == pytest.approx(1.0, abs=0.05), (aspect, d_max, start)


def test_a_stationary_constraint_error_does_not_stop_the_fixed_step_laws():
    """From the exact ends of a pen the opening's gradient vanishes (D = 0, eq. (14));
    the constraint phase steps in the best diagonal direction instead of stalling there."""
    c = pen(10.0, 1.0)
    for law in ("gradient", "tanh"):
        g = synthesize(c, mu=MU, start=(0.0, 0.5), max_opening=3.0, law=law, max_iter=300)
        assert g.opening < 3.0, (law, g.status, g.reason)
