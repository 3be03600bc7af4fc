"""N-finger synthesis: every grasp force closure by an independent hull, as good as brute
force, V decreasing, collapse never a grasp, constraints held, bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest

import fcgrasp
from fcgrasp._kernels.multi import CONVERGED
from fcgrasp._kernels.polish import fingers_batch
from fcgrasp.closure.fingers import FingerProblem
from fcgrasp.shapes import ellipse, star
from fcgrasp.synthesis.multi import spread_tuples, synthesize_fingers
from fcgrasp.synthesis.multi_brute import brute_force_fingers

from ..closure.test_wrenches import HULL_ATOL, independent_epsilon
from ..common import MU


def shapes():
    return {"disk": ellipse(1.0, 1.0), "ellipse": ellipse(3.0, 2.0, angle=0.4),
            "rounded_triangle": star(amplitude=0.08, lobes=3),  # convex: 9 a < 1
            "star": star(amplitude=0.2, lobes=5)}


def _on_exact_curve(g):
    f = g.contour.evaluate(g.s)
    return independent_epsilon(f.points, f.normals, g.contour.centroid, g.contour.scale)


@pytest.mark.parametrize("name", list(shapes()))
def test_three_fingers_force_closure_and_as_good_as_brute_force(name):
    c = shapes()[name]
    g = synthesize_fingers(c, fingers=3, mu=MU)
    assert g.force_closure and g.status == "converged", g.reason
    ref = _on_exact_curve(g)
    assert ref is not None and ref > 0.0
    assert g.epsilon == pytest.approx(ref, abs=HULL_ATOL)
    b = brute_force_fingers(c, fingers=3, mu=MU, samples=128)
    assert g.epsilon >= b.epsilon - 1e-9, (g.epsilon, b.epsilon)
    if name == "disk":
        assert g.epsilon == pytest.approx(0.342, abs=1e-3)


def test_v_decreases_within_every_stage():
    g = synthesize_fingers(star(), fingers=3, mu=MU, start=[0.05, 0.1, 0.2])
    v, stage = g.trajectory_v, g.trajectory_stage
    assert v.shape[0] > 5
    same = stage[1:] == stage[:-1]
    assert (np.diff(v)[same] < 0).all()


@pytest.mark.parametrize("law", ["lm", "gradient"])
def test_single_starts_reach_force_closure_on_convex_shapes(law):
    for name in ("disk", "ellipse", "rounded_triangle"):
        c = shapes()[name]
        p = FingerProblem.build(fingers=3, mu=MU, law=law)
        rng = np.random.default_rng(5)
        s0 = rng.uniform(0.0, c.length, (200, 3))
        s0 = s0[np.min(np.abs(np.diff(np.sort(s0, axis=1), axis=1)), axis=1) > 0.01 * c.length]
        none = np.empty((s0.shape[0], 0, 6))
        _, st, _, eps, mask = fingers_batch(s0, c.curve, c.centroid.copy(), p.kernel(c),
                                            none, False)
        ok = (st == CONVERGED) & (eps > 0) & (mask == 0)
        assert ok.mean() >= 0.99, (name, law, ok.mean())


def test_collapsed_start_is_never_a_grasp():
    c = ellipse(3.0, 2.0)
    g = synthesize_fingers(c, fingers=3, mu=MU, start=[0.1, 0.1, 0.6])
    assert g.status == "collapsed" and not g.force_closure


def test_constraints_hold_and_capacity():
    c = ellipse(3.0, 2.0)
    g = synthesize_fingers(c, fingers=3, mu=MU, max_opening=4.5, min_opening=1.0,
                           avoid=[(0.9, 0.1)])
    assert g.force_closure
    assert all(r["holds"] for r in g.constraints)
    assert g.opening <= 4.5
    f = g.fractions
    assert not (np.mod(f - 0.9, 1.0) < 0.2).any()
    none = synthesize_fingers(c, fingers=4, mu=MU, min_opening=c.length / 3)
    assert none.status == "violated" and not none.force_closure
    assert "cannot be held" in none.reason


def test_brute_force_on_a_disk_finds_120_degrees():
    b = brute_force_fingers(ellipse(1.0, 1.0), fingers=3, mu=MU, samples=12)
    assert b.tuples == math.comb(12, 3)
    assert b.epsilon == pytest.approx(0.342, abs=5e-4)


def test_spread_tuples():
    f = spread_tuples(16, 3)
    assert f.shape == (16, 3) and f.min() >= 0.0 and f.max() < 1.0


def test_bad_input():
    c = ellipse(1.0, 1.0)
    with pytest.raises(ValueError, match="^fingers:"):
        synthesize_fingers(c, fingers=1, mu=MU)
    with pytest.raises(ValueError, match="^law:"):
        synthesize_fingers(c, fingers=3, mu=MU, law="tanh")
    with pytest.raises(ValueError, match="^constraints:"):
        synthesize_fingers(c, fingers=3, mu=MU, constraints=[
            fcgrasp.closure.constraints.NearCenter()])
    with pytest.raises(ValueError, match="^start:"):
        synthesize_fingers(c, fingers=3, mu=MU, start=[0.1, 0.2])


def test_trajectory_is_the_reported_run_through_both_phases():
    g = synthesize_fingers(star(), fingers=3, mu=MU)
    np.testing.assert_allclose(g.trajectory[0], g.start, atol=1e-12)
    np.testing.assert_allclose(g.trajectory[-1], g.s, atol=1e-12)
    assert g.trajectory.shape[0] == g.iterations + 1
    assert g.trajectory_epsilon[-1] == pytest.approx(g.epsilon, abs=1e-12)
    assert np.all(np.diff(g.trajectory_stage) >= 0)  # the fine stages follow the coarse


def test_seeds_are_the_best_tuples_of_their_samples():
    """top_tuples (the seeds' search, which skips a tuple once a facet is below the best so
    far) against every tuple's epsilon, one best per first sample."""
    from fcgrasp._kernels.curve import frames_batch
    from fcgrasp._kernels.tuples import top_tuples
    from fcgrasp.closure.wrenches import epsilon
    from fcgrasp.synthesis.multi_brute import turning_samples

    c = star(amplitude=0.2, lobes=5)
    (s,) = turning_samples(c, 14)
    cen = c.centroid
    idx, q = top_tuples(frames_batch(s, c.curve), np.ones(14, np.bool_), 3, cen[0], cen[1],
                        math.atan(MU), 1.0 / c.scale, 1e-3 * c.scale, 0.0, math.inf, 14)
    combos = np.array([t for t in __import__("itertools").combinations(range(14), 3)])
    eps = epsilon(c, s[combos], mu=MU)
    best = {}
    for t, e in zip(combos, eps):
        if e > best.get(t[0], (-np.inf,))[0]:
            best[t[0]] = (e, tuple(t))
    ref = sorted(best.values(), reverse=True)
    np.testing.assert_allclose(q, [e for e, _ in ref][:len(q)], atol=1e-12)
    assert tuple(idx[0]) == ref[0][1]


@pytest.mark.parametrize("name", ["star", "ellipse", "rounded_triangle"])
def test_seeds_skip_no_tuple_that_belongs(name):
    """top_tuples drops tuples below the planes of facets that dropped earlier ones: the
    same best per first sample as every tuple's epsilon, on 24 samples, the 6 best."""
    import itertools

    from fcgrasp._kernels.curve import frames_batch
    from fcgrasp._kernels.tuples import top_tuples
    from fcgrasp.closure.wrenches import epsilon
    from fcgrasp.synthesis.multi_brute import turning_samples

    c = shapes()[name]
    (s,) = turning_samples(c, 24)
    cen = c.centroid
    idx, q = top_tuples(frames_batch(s, c.curve), np.ones(24, np.bool_), 3, cen[0], cen[1],
                        math.atan(MU), 1.0 / c.scale, 1e-3 * c.scale, 0.0, math.inf, 6)
    combos = np.array(list(itertools.combinations(range(24), 3)))
    eps = epsilon(c, s[combos], mu=MU)
    best = np.full(24, -np.inf)
    np.maximum.at(best, combos[:, 0], eps)
    np.testing.assert_allclose(q, np.sort(best)[::-1][:6], atol=1e-12)
    np.testing.assert_allclose(epsilon(c, s[idx], mu=MU), q, atol=1e-12)
    assert len(set(idx[:, 0])) == 6


def test_turning_samples_spread_by_arc_length_and_turn():
    from fcgrasp.synthesis.multi_brute import turning_samples

    disk = ellipse(1.0, 1.0)  # constant curvature: g(s) = s / L
    (s,) = turning_samples(disk, 16)
    np.testing.assert_allclose(s, (np.arange(16) + 0.5) / 16 * disk.length, atol=1e-9)
    e = ellipse(4.0, 1.0)  # sharp ends: more samples near s = 0 and L / 2 than by arc length
    (s,) = turning_samples(e, 40, offsets=(0.0,))
    near_tip = np.minimum(np.abs(s - 0.5 * e.length), np.minimum(s, e.length - s))
    assert (near_tip < 0.1 * e.length).sum() > 40 * 0.4 * 1.3


def test_soft_quality_returns_the_exact_epsilon():
    from fcgrasp.closure.wrenches import epsilon, soft_epsilon

    c = star()
    s = np.random.default_rng(3).uniform(0.0, c.length, (300, 4))
    q, _ = soft_epsilon(c, s, mu=MU, temperature=0.01)
    eps = epsilon(c, s, mu=MU)
    assert np.all(q <= eps + 1e-12)
    assert np.all(eps - q <= 0.01 * math.log(2 * math.comb(8, 3)) + 1e-12)  # T log(#facets)
