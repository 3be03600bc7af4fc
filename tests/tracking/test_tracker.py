"""The tracker: Fig. 7 on exact ellipses, world-position carrying, recovery, constraints, API."""

import dataclasses
import json
import math

import numpy as np
import pytest

import fcgrasp
from fcgrasp import Contour
from fcgrasp.shapes import ellipse
from fcgrasp.tracking import (FRAME_STATUSES, DeformingEllipse, TrackFrame, Tracker, fig7_motion,
                              track)
from common import ALPHA, MU, blob_points, ellipse_frame, ellipse_points, exact_theta

FRAMES = 200
#: Every contact must lie on the exact ellipse of its frame: the arc-length
#: table (2048 nodes) places points to ~1e-10 of the perimeter.
ON_CURVE = 1e-8
#: An independent implementation measured min m 0.84 over 36 start grasps (Gauss-Newton, 200 frames, 1 iteration).
MIN_QUALITY = 0.8


def fig7_parameters(t):
    """The exact ellipse of Fig. 7 at time t in [0, 1], written out here (not the library's)."""
    return 3.0 + t, 3.0 - 2.5 * t, t * math.pi / 4, np.zeros(2)


def exact_errors(points, t):
    """theta1, theta2 of a contact pair on the exact ellipse of time t, and the residual of
    (x/a)**2 + (y/b)**2 = 1 at the points."""
    a, b, beta, c = fig7_parameters(t)
    rot = np.array([[math.cos(beta), -math.sin(beta)], [math.sin(beta), math.cos(beta)]])
    local = (points - c) @ rot  # R(-beta) (p - c)
    residual = np.abs((local[:, 0] / a) ** 2 + (local[:, 1] / b) ** 2 - 1.0)
    phi = np.arctan2(local[:, 1] / b, local[:, 0] / a)
    _, n_local, _ = ellipse_frame(a, b, phi)
    normals = n_local @ rot.T
    return exact_theta(points, normals), residual


@pytest.fixture(scope="module")
def fig7_contours():
    motion = fig7_motion()
    times = np.linspace(0.0, 1.0, FRAMES)
    return times, [motion(t) for t in times]


def _check_run(frames, times):
    qualities = []
    for f, t in zip(frames, times):
        theta, residual = exact_errors(np.asarray(f.points), t)
        assert residual.max() < ON_CURVE, f"frame {f.index}: contacts off the exact ellipse"
        assert theta.max() <= ALPHA, (f"frame {f.index}: max theta "
                                      f"{math.degrees(theta.max()):.3f} deg > alpha")
        np.testing.assert_allclose(f.theta, theta, atol=1e-7,
                                   err_msg=f"frame {f.index}: tracker's theta vs the exact one")
        qualities.append((ALPHA - theta.max()) / ALPHA)
    return min(qualities)


def test_fig7_force_closure_in_every_frame(fig7_contours):
    """Fig. 7: 200 frames, one iteration each, force closure in every frame on the exact
    ellipses, from the synthesised start and from 12 grasps around the circle."""
    times, contours = fig7_contours
    worst = []
    starts = [None] + [(k / 24, k / 24 + 0.5) for k in range(12)]
    for start in starts:
        frames = track(contours, mu=MU, start=start, iterations_per_frame=1)
        assert len(frames) == FRAMES
        assert [f.index for f in frames] == list(range(FRAMES))
        assert all(f.force_closure and not f.recovered for f in frames), start
        assert {f.status for f in frames[1:]} <= {"tracking", "regained"}
        assert all(f.iterations <= 1 for f in frames[1:])
        worst.append(_check_run(frames, times))
    assert min(worst) >= MIN_QUALITY, f"min quality {min(worst):.3f}"


def test_fig7_from_a_time_varying_curve():
    motion = fig7_motion()
    frames = track(motion, times=motion.times(50), mu=MU, iterations_per_frame=3)
    assert len(frames) == 50 and all(f.force_closure for f in frames)
    _check_run(frames, motion.times(50))


def test_without_control_the_grasp_is_lost(fig7_contours):
    """Carrying alone (0 iterations) does not keep force closure: the control law does."""
    times, contours = fig7_contours
    frames = track(contours, mu=MU, start=(0.2, 0.7), iterations_per_frame=0, recover=False)
    assert not all(f.force_closure for f in frames)
    assert all(f.iterations == 0 for f in frames[1:])


def test_outline_starting_elsewhere_does_not_move_the_contacts():
    """The same outline traced from another start point: the contacts stay where they are
    in the world although their arc lengths change."""
    pts = blob_points(300)
    contour = Contour.from_points(pts)
    tracker = Tracker(contour, mu=MU)
    before = tracker.frame
    for shift in (37, 150, 220):
        frame = tracker.update(Contour.from_points(np.roll(pts, -shift, axis=0)))
        assert frame.force_closure and frame.status == "tracking"
        np.testing.assert_allclose(frame.points, before.points, atol=1e-6 * contour.scale,
                                   err_msg=f"shift {shift}: the contacts jumped")
        assert np.abs(frame.s - before.s).max() > 0.05 * contour.length  # s did change
        # the old arc lengths on the new contour would have been elsewhere
        assert np.linalg.norm(frame.contour.point(before.s) - before.points, axis=1).max() \
            > 0.1 * contour.scale


def test_exact_ellipse_against_a_fit_with_another_start():
    """An exact ellipse, then a fitted one whose s = 0 is a quarter turn away."""
    exact = ellipse(3.0, 2.0)
    tracker = Tracker(exact, mu=MU, start=(0.1, 0.55))
    fitted = Contour.from_points(ellipse_points(3.0, 2.0, 400, phase=0.5 * math.pi))
    frame = tracker.update(fitted)
    assert frame.force_closure
    # the fit of the 400-gon lies within its chords' sagitta (~1e-3) of the ellipse
    np.testing.assert_allclose(frame.points, tracker.frames[0].points, atol=2e-3)
    assert abs(frame.fractions - tracker.frames[0].fractions).max() > 0.2


def test_recovery_after_an_abrupt_jump():
    tracker = Tracker(ellipse(4.0, 1.0), mu=MU)
    assert tracker.frame.status == "synthesized" and tracker.frame.force_closure
    jump = tracker.update(ellipse(4.0, 1.0, center=(0.0, 6.0)))  # both contacts land together
    assert jump.status == "resynthesized" and jump.recovered and jump.force_closure
    assert jump.arrival_quality < 0 and "lost" in jump.reason
    local = np.asarray(jump.points) - [0.0, 6.0]  # on the exact ellipse x**2/16 + y**2 = 1
    _, normals, _ = ellipse_frame(4.0, 1.0, np.arctan2(local[:, 1] / 1.0, local[:, 0] / 4.0))
    assert exact_theta(local, normals).max() <= ALPHA
    after = [tracker.update(ellipse(4.0, 1.0, center=(0.01 * k, 6.0), angle=0.01 * k))
             for k in range(1, 6)]
    assert all(f.force_closure and f.status == "tracking" and not f.recovered for f in after)


def test_lost_without_recovery_and_regained_within_the_budget():
    tracker = Tracker(ellipse(4.0, 1.0), mu=MU, recover=False)
    lost = tracker.update(ellipse(4.0, 1.0, center=(0.0, 6.0)))
    assert lost.status == "lost" and not lost.force_closure and not lost.recovered
    assert lost.quality < 0 or "together" in lost.reason
    tracker = Tracker(ellipse(4.0, 1.0), mu=MU, iterations_per_frame=10)
    turned = tracker.update(ellipse(4.0, 1.0, angle=0.8))  # a sudden 46 degree turn
    assert turned.arrival_quality < 0
    assert turned.status == "regained" and turned.force_closure and not turned.recovered
    assert 0 < turned.iterations <= 10


def test_a_frame_lost_after_a_failed_re_synthesis_is_not_force_closure():
    """With recovery, a frame whose re-synthesis finds no grasp either is lost: no force
    closure, whatever object the re-synthesis returned."""
    tracker = Tracker(ellipse(4.0, 1.0), mu=MU, max_opening=2.5)  # across the minor axis
    assert tracker.frame.force_closure and tracker.frame.opening < 2.5
    wide = tracker.update(ellipse(4.0, 2.0))   # minor axis 4 > 2.5: no grasp fits any more
    assert wide.status == "lost" and not wide.recovered
    assert "found no grasp" in wide.reason
    assert wide.force_closure is False and wide.to_dict()["force_closure"] is False
    assert "max_opening" in wide.violated or wide.quality < 0


def test_max_opening_holds_in_every_frame():
    """Constraints apply as in synthesis: an ellipse growing past the hand's opening."""
    motion = DeformingEllipse(a=(2.0, 6.0), b=(1.0, 1.0), angle=(0.0, 0.5))
    frames = track(motion, times=motion.times(60), mu=MU, max_opening=3.0)
    assert all(f.force_closure for f in frames)
    assert max(f.opening for f in frames) < 3.0
    assert all(f.violated == () for f in frames)


def test_track_frame_is_a_frozen_value():
    frames = track([ellipse(3.0, 2.0), ellipse(3.0, 2.1, angle=0.05)], mu=MU)
    f = frames[1]
    assert isinstance(f, TrackFrame) and dataclasses.is_dataclass(f)
    with pytest.raises(dataclasses.FrozenInstanceError):
        f.quality = 0.0
    for name in ("s", "points", "normals", "theta"):
        arr = getattr(f, name)
        assert not arr.flags.writeable
        with pytest.raises(ValueError):
            arr[0] = 0
    assert f.s.shape == (2,) and f.points.shape == (2, 2) and f.normals.shape == (2, 2)
    np.testing.assert_allclose(np.linalg.norm(f.normals, axis=1), 1.0, atol=1e-12)
    assert f.status in FRAME_STATUSES and f.elapsed_s > 0
    doc = f.to_dict()
    json.dumps(doc, allow_nan=False)
    assert {"frame", "status", "force_closure", "quality", "contacts", "elapsed_ms"} <= set(doc)
    assert len(doc["contacts"]) == 2
    assert set(doc["contacts"][0]) == {"s", "fraction", "point", "normal", "theta_deg"}
    json.dumps(frames[0].to_dict(), allow_nan=False)  # NaN arrival quality as null
    assert frames[0].to_dict()["arrival_quality"] is None


def test_start_from_a_grasp_and_from_fractions():
    contour = ellipse(3.0, 2.0)
    grasp = fcgrasp.synthesize(contour, mu=MU, start=(0.1, 0.4))
    same = Tracker(contour, mu=MU, start=grasp).frame
    np.testing.assert_allclose(same.points, grasp.points, atol=1e-12)
    assert same.status == "tracking" and same.force_closure
    moved = Tracker(ellipse(3.0, 2.0, center=(0.01, 0.0)), mu=MU, start=grasp).frame
    assert moved.force_closure
    assert np.linalg.norm(moved.points - grasp.points, axis=1).max() < 0.05
    frac = Tracker(contour, mu=MU, start=(0.1, 0.4)).frame
    assert frac.status == "synthesized"
    np.testing.assert_allclose(frac.points, grasp.points, atol=1e-12)


def test_history_and_determinism():
    motion = fig7_motion(nodes=512)
    contours = list(motion.contours(30))
    tracker = Tracker(contours[0], mu=MU, history=5)
    for c in contours[1:]:
        tracker.update(c)
    assert len(tracker.frames) == 5 and tracker.frame.index == 29
    full = track(contours, mu=MU)
    assert [f.index for f in full[-5:]] == [f.index for f in tracker.frames]
    for a, b in zip(full[-5:], tracker.frames):
        np.testing.assert_array_equal(a.points, b.points)


def test_bad_input():
    c = ellipse(3.0, 2.0)
    for kwargs, word in (({"mu": -1.0}, "mu"), ({"mu": MU, "iterations_per_frame": -1},
                                                 "iterations_per_frame"),
                         ({"mu": MU, "carry_samples": 10}, "samples"),
                         ({"mu": MU, "law": "newton"}, "law"),
                         ({"mu": MU, "history": 0}, "history"),
                         ({"mu": MU, "start": (0.2, 0.2)}, "start"),
                         ({"mu": MU, "max_opening": -2.0}, "max_opening"),
                         ({"mu": MU, "recover": "yes"}, "recover")):
        with pytest.raises(ValueError, match=word):
            Tracker(c, **kwargs)
    with pytest.raises(ValueError, match="contour"):
        Tracker(np.zeros((10, 2)), mu=MU)
    with pytest.raises(ValueError, match="contour"):
        Tracker(c, mu=MU).update("not a contour")
    with pytest.raises(ValueError, match="empty"):
        track([], mu=MU)
    with pytest.raises(ValueError, match="times"):
        track(fig7_motion(), mu=MU)
    with pytest.raises(ValueError, match="times"):
        track([c], mu=MU, times=[0.0])
    with pytest.raises(ValueError, match="a"):
        DeformingEllipse(a=(3.0, -1.0))
    with pytest.raises(ValueError, match="t"):
        fig7_motion()(1.5)


def _documented_params(law, r):
    """The laws' parameters at scale R, written from their docstrings (not from the code)."""
    if isinstance(law, fcgrasp.LevenbergMarquardt):
        # the damping is dimensionless: the kernel solves the normal equations of R J
        return [law.damping, 1e-9, 1e8, law.max_step * r, law.constraint_step * r]
    if isinstance(law, fcgrasp.GradientLaw):
        lam = r**2 if law.gain is None else law.gain
        return [lam * law.dt, 0.0, 0.0, 0.0, law.constraint_step * r]
    lam = r if law.gain is None else law.gain
    return [lam * law.dt, r, 0.0, 0.0, lam * law.dt]


@pytest.mark.parametrize("law", [fcgrasp.LevenbergMarquardt(), fcgrasp.GradientLaw(),
                                 fcgrasp.GradientLaw(gain=2.0), fcgrasp.TanhLaw(),
                                 fcgrasp.TanhLaw(gain=0.5)])
def test_law_parameters_scale_as_in_synthesis(law):
    """The compiled loop rebuilds the law's parameters from R on every contour
    (coef * R**power): they must equal the documented formulas at any scale."""
    from fcgrasp._kernels.law import scaled_params

    tracker = Tracker(ellipse(3.0, 2.0), mu=MU, law=law)
    for scale in (0.37, 1.0, 5.2, 480.0):
        np.testing.assert_allclose(scaled_params(tracker.problem.kernel(ellipse(1.0, 1.0)),
                                                 scale),
                                   _documented_params(law, scale), rtol=1e-13,
                                   err_msg=f"{law} at R = {scale}")
    frames = track([ellipse(3.0, 2.0), ellipse(3.0, 2.05, angle=0.02)], mu=MU, law=law)
    assert frames[1].status in FRAME_STATUSES
