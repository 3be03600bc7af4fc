"""Tracking grasps on objects with holes (fcgrasp.tracking.holes, ShapeTracker), checked every
frame against the exact circles by an independent force-closure test."""

import math

import numpy as np
import pytest

from common import ALPHA, MU
from fcgrasp.closure.constraints import AvoidArc, MaxOpening
from fcgrasp.geometry.shape import Shape
from fcgrasp.shapes import ellipse
from fcgrasp.synthesis.holes import synthesize_shape
from fcgrasp.tracking import Tracker, fig7_motion, track
from fcgrasp.tracking.holes import ShapeTrackFrame, curve_change, nearest_curves, opening_mask
from fcgrasp.tracking.tracker import ShapeTracker, check_tracker_options


class MovingAnnulus:
    """An eccentric annulus translating, turning and growing over ``t`` in [0, 1]: outer
    circle of radius ``R(t)`` about ``c(t)``, hole of radius ``r(t)`` about ``c(t) + e(t)``
    (the offset turns with the object, and so does each circle's ``s = 0``)."""

    def __init__(self, hole=(1.6, 1.6)):
        self.hole = hole

    def exact(self, t):
        k = 1.0 + 0.3 * t                         # scale
        turn = 0.8 * t
        c = np.array([2.0 * t, -1.0 * t])
        e = 0.5 * k * np.array([math.cos(turn), math.sin(turn)])
        r = k * (self.hole[0] + t * (self.hole[1] - self.hole[0]))
        return c, 3.0 * k, c + e, r, turn

    def __call__(self, t):
        c, big, h, r, turn = self.exact(t)
        outer = ellipse(big, big, center=tuple(c), angle=turn)
        if r <= 0:
            return Shape(outer)
        return Shape(outer, (ellipse(r, r, center=tuple(h), angle=-turn),))


def exact_rim_angles(frame, c, big, h, r):
    """Independent: contacts on the exact circles, and the angles between each contact's
    squeezing force (along the chord, towards the other) and the exact normal into the
    material."""
    p1, p2 = frame.points
    assert abs(np.linalg.norm(p1 - c) - big) < 1e-9
    assert abs(np.linalg.norm(p2 - h) - r) < 1e-9
    n1 = -(p1 - c) / big                          # outer circle: into the disc
    n2 = (p2 - h) / r                             # hole wall: away from the hole's centre
    chord = (p2 - p1) / np.linalg.norm(p2 - p1)
    return (math.acos(np.clip(n1 @ chord, -1, 1)), math.acos(np.clip(n2 @ -chord, -1, 1))), \
        (n1, n2)


def test_a_rim_grasp_is_kept_on_a_moving_turning_growing_annulus():
    motion = MovingAnnulus()
    times = np.linspace(0.0, 1.0, 41)
    frames = track(motion, times=times, mu=MU)
    assert len(frames) == 41
    for f, t in zip(frames, times):
        assert isinstance(f, ShapeTrackFrame) and f.kind == "rim" and f.curves == (0, 1)
        c, big, h, r, _ = motion.exact(t)
        (t1, t2), normals = exact_rim_angles(f, c, big, h, r)
        assert f.force_closure and max(t1, t2) <= ALPHA, f"frame {f.index}"
        # the tracker's errors and normals are the exact ones
        np.testing.assert_allclose(f.theta, [t1, t2], atol=1e-7)
        np.testing.assert_allclose(f.normals, np.array(normals), atol=1e-9)
        assert f.quality == pytest.approx(1.0 - max(t1, t2) / ALPHA, abs=1e-7)
        assert f.lengths == pytest.approx((2 * math.pi * big, 2 * math.pi * r), rel=1e-9)
        doc = f.to_dict()
        assert doc["kind"] == "rim" and [ct["curve"] for ct in doc["contacts"]] == [0, 1]
        assert {ct["kind"] for ct in doc["contacts"]} == {"rim"}
        np.testing.assert_allclose([ct["fraction"] for ct in doc["contacts"]],
                                   np.asarray(f.s) / np.asarray(f.lengths))
    assert frames[0].status == "synthesized"
    assert {f.status for f in frames[1:]} <= {"tracking", "regained"}
    # across the thin side of the eccentric rim: 3k - 1.6k - 0.5k = 0.9k
    assert frames[-1].opening == pytest.approx(0.9 * 1.3, abs=2e-2)


def test_an_internal_grasp_is_kept_with_its_force_reversed():
    motion = MovingAnnulus()
    start = synthesize_shape(motion(0.0), mu=MU, kinds=["internal"])
    assert start.kind == "internal" and start.force_closure
    times = np.linspace(0.0, 1.0, 21)
    frames = track(motion, times=times, mu=MU, start=start)
    for f, t in zip(frames, times):
        _, _, h, r, _ = motion.exact(t)
        assert f.kind == "internal" and f.curves == (1, 1) and f.force_closure
        p1, p2 = f.points
        np.testing.assert_allclose(np.linalg.norm(f.points - h, axis=1), r, atol=1e-9)
        n = (f.points - h) / r                    # into the material: out of the hole
        np.testing.assert_allclose(f.normals, n, atol=1e-9)
        out = (p1 - p2) / np.linalg.norm(p1 - p2)  # each finger pushes away from the other
        angles = [math.acos(np.clip(n[0] @ out, -1, 1)), math.acos(np.clip(n[1] @ -out, -1, 1))]
        assert max(angles) <= ALPHA
        np.testing.assert_allclose(f.theta, angles, atol=1e-7)


def test_a_hole_that_shrinks_away_is_re_synthesised_and_the_record_says_why():
    motion = MovingAnnulus(hole=(1.6, -0.4))       # radius 0 at t = 0.8, then no hole
    times = np.linspace(0.0, 1.0, 26)
    frames = track(motion, times=times, mu=MU)
    gone = [k for k, t in enumerate(times) if not motion(t).holes][0]
    assert all(f.kind == "rim" and f.force_closure for f in frames[:gone])
    f = frames[gone]
    assert f.status == "resynthesized" and f.recovered and f.force_closure
    assert "hole 1 vanished" in f.reason and "re-synthesised" in f.reason
    assert f.kind == "external" and f.curves == (0, 0)
    assert all(g.kind == "external" and g.force_closure for g in frames[gone:])
    # without recovery both contacts are carried to the outer contour: no grasp there
    frames = track(motion, times=times, mu=MU, recover=False)
    f = frames[gone]
    assert f.status == "lost" and not f.force_closure
    assert f.reason.startswith("hole 1 vanished") and "no grasp after" in f.reason


def test_a_rim_grasp_lost_with_no_grasp_left_is_not_force_closure():
    """The rim widens past the hard max_opening and the outside is wider still: the frame is
    lost after a failed re-synthesis, and says so (no force closure)."""
    tracker = Tracker(MovingAnnulus()(0.0), mu=MU, max_opening=1.0)   # the rim is 0.9 wide
    assert tracker.frame.kind == "rim" and tracker.frame.force_closure
    wider = Shape(ellipse(3.0, 3.0), (ellipse(1.2, 1.2, center=(0.5, 0.0)),))  # rim 1.3 wide
    f = tracker.update(wider)
    assert f.status == "lost" and "found no grasp" in f.reason
    assert f.force_closure is False and f.to_dict()["force_closure"] is False


def test_holes_found_in_another_order_keep_each_contact_on_its_own():
    outer = ellipse(5.0, 5.0)
    left, right = ellipse(1.0, 1.0, center=(-2.5, 0.0)), ellipse(1.5, 1.5, center=(2.2, 0.0))
    tracker = Tracker(Shape(outer, (left, right)), mu=MU)
    first = tracker.frame
    assert first.kind == "rim"
    hole = first.curves[1]
    swapped = Shape(outer, (right, left))
    f = tracker.update(swapped)
    assert f.status == "tracking" and f.kind == "rim"
    assert swapped.curves[f.curves[1]] is (left, right)[hole - 1]


def test_nearest_curves_is_the_exact_distance_to_the_circles():
    motion = MovingAnnulus()
    c, big, h, r, _ = motion.exact(0.3)
    q = np.random.default_rng(1).uniform(-4, 6, (50, 2))
    near, dist = nearest_curves(motion(0.3), q)
    exact = np.abs(np.array([np.linalg.norm(q - c, axis=1) - big,
                             np.linalg.norm(q - h, axis=1) - r]))
    np.testing.assert_array_equal(near, np.argmin(exact, axis=0))
    np.testing.assert_allclose(dist, exact.min(axis=0), atol=1e-9)


def test_curve_change_rules():
    assert curve_change("external", (0, 0), [1, 1]) is None
    assert curve_change("rim", (0, 1), [0, 2]) is None       # renumbered hole: followed
    assert "vanished" in curve_change("rim", (0, 1), [0, 0])
    assert curve_change("internal", (2, 2), [1, 1]) is None
    assert "vanished" in curve_change("internal", (1, 1), [1, 0])
    split = curve_change("internal", (1, 1), [1, 2])   # a hole cut in two by a bridge
    assert split.startswith("hole 1 split") and "holes 1 and 2" in split


def test_no_holes_is_the_contour_tracker_exactly():
    motion = fig7_motion()
    times = motion.times(30)
    plain = track(motion, times=times, mu=MU, start=(0.1, 0.6))
    shaped = track([Shape(motion(t)) for t in times], mu=MU, start=(0.1, 0.6))
    assert type(plain[0]).__name__ == "TrackFrame"
    for a, b in zip(plain, shaped):
        np.testing.assert_array_equal(a.s, b.s)
        np.testing.assert_array_equal(a.points, b.points)
        assert (a.status, a.quality, a.iterations) == (b.status, b.quality, b.iterations)
        assert b.kind == "external" and set(b.to_dict()) == set(a.to_dict()) | {"kind"}


def test_opening_constraints_hold_across_the_rim():
    sh = MovingAnnulus()(0.0)
    assert opening_mask((MaxOpening(1.0),), 1.2) == 1 and opening_mask((MaxOpening(1.0),), 0.5) == 0
    f = Tracker(sh, mu=MU, max_opening=0.8).frame    # the rim is 0.9 wide: no grasp at all
    assert f.kind == "external" and not f.force_closure and f.violated == ("max_opening",)
    tracker = Tracker(sh, mu=MU, max_opening=2.0, iterations_per_frame=3)
    assert tracker.frame.kind == "rim" and tracker.frame.opening == pytest.approx(0.9)
    motion = MovingAnnulus()
    for t in np.linspace(0.0, 1.0, 21)[1:]:
        f = tracker.update(motion(t))
        assert f.kind == "rim" and f.force_closure and f.violated == () and f.opening < 2.0
    # a rim narrower than min_opening is not taken: the outside grasp is
    f = Tracker(sh, mu=MU, min_opening=1.0).frame
    assert f.kind == "external" and f.force_closure and f.opening > 1.0


def test_bad_options_with_holes():
    sh = MovingAnnulus()(0.0)
    with pytest.raises(ValueError, match=r"^constraints: with holes .* avoid"):
        Tracker(sh, mu=MU, constraints=[AvoidArc(0.1, 0.2)])
    with pytest.raises(ValueError, match=r"^constraints: with holes"):
        check_tracker_options(mu=MU, holes=True, constraints=[AvoidArc(0.1, 0.2)])
    with pytest.raises(ValueError, match=r"^fingers: .* holes"):
        Tracker(sh, mu=MU, fingers=3)
    with pytest.raises(ValueError, match=r"^shape: expected a Shape or a Contour"):
        Tracker(sh, mu=MU).update(np.zeros((10, 2)))
    assert isinstance(Tracker(sh, mu=MU), ShapeTracker)
