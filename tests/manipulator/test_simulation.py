"""Synchronised and sequential reaches: convergence, time to grasp, failures as statuses."""

import json
import math

import numpy as np
import pytest

import fcgrasp
from fcgrasp.geometry.motion import rigid_motion
from fcgrasp.manipulator import (REACH_STATUSES, ReachingLaw, default_robot, reach,
                                 reach_moving, reach_targets)
from fcgrasp.shapes import ellipse, pen, phone_outline, star, superellipse

MU = 0.364


def _objects():
    return {
        "ellipse": ellipse(3.0, 2.0, center=(1.0, -2.0), angle=0.3),
        "star5": star(amplitude=0.2, lobes=5, radius=2.0),
        "superellipse": superellipse(2.0, 1.0, exponent=4.0),
        "phone": fcgrasp.Contour.from_points(phone_outline(), harmonics=32),
    }


OBJECTS = _objects()


@pytest.fixture(scope="module")
def results():
    return {name: reach(c, mu=MU) for name, c in OBJECTS.items()}


@pytest.mark.parametrize("name", sorted(OBJECTS))
def test_fingertips_converge_to_the_synthesised_grasp(results, name):
    r = results[name]
    assert r.status == "reached", r.reason
    assert r.grasp.force_closure and r.sequential_grasp.force_closure
    for run, grasp in ((r.synchronised, r.grasp), (r.sequential, r.sequential_grasp)):
        assert run.status == "reached", run.reason
        # the fingertip's centre stands its radius off the contact, along the normal
        target = grasp.points - r.robot.fingertip_radius * grasp.normals
        err = np.linalg.norm(run.fingertips_final - target, axis=1)
        assert err.max() <= r.tolerance, f"{run.scheme}: {err}"
        np.testing.assert_allclose(run.goals[-1], target, atol=1e-12)
        assert run.min_clearance > 0.0, run.min_clearance_capsule
    np.testing.assert_array_equal(r.fingertips_final, r.synchronised.fingertips[-1])
    assert r.tolerance == pytest.approx(0.01 * OBJECTS[name].scale)


@pytest.mark.parametrize("name", sorted(OBJECTS))
def test_synchronised_is_faster_than_sequential(results, name):
    r = results[name]
    sync, seq = r.synchronised, r.sequential
    syn, syn_seq = r.grasp.iterations * r.dt, r.sequential_grasp.iterations * r.dt
    assert sync.synthesis_time_s == pytest.approx(syn)
    assert seq.synthesis_time_s == pytest.approx(syn_seq)
    # both count the synthesis: nobody grasps before it has ended
    assert sync.time_to_grasp_s >= syn - 1e-9
    assert seq.time_to_grasp_s > syn_seq
    assert r.time_to_grasp_s <= r.sequential_time_to_grasp_s
    # the sequential arm waits for the synthesis, the synchronised one does not
    k = int(round(syn_seq / r.dt))
    assert np.all(seq.q[:k + 1] == seq.q[0]) and seq.start_time_s == pytest.approx(syn_seq)
    assert np.abs(sync.q[1] - sync.q[0]).max() > 0 and sync.start_time_s == 0.0
    # the baseline goes for its own fastest candidate: no slower than on the synchronised
    # scheme's grasp, where (with a synthesis to wait for) the synchronised arm gains on it
    same = reach(OBJECTS[name], mu=MU, grasp=r.grasp)
    assert same.time_to_grasp_s == r.time_to_grasp_s
    assert r.sequential_time_to_grasp_s <= same.sequential_time_to_grasp_s
    if r.grasp.iterations > 0:
        assert same.time_to_grasp_s < same.sequential_time_to_grasp_s
    else:  # (a start that already is a grasp at the target quality: k = 0, the same loop)
        np.testing.assert_array_equal(same.synchronised.q, same.sequential.q)


@pytest.fixture(scope="module")
def free_reach():
    """The ellipse without collision terms: the reaching law alone."""
    return reach(OBJECTS["ellipse"], mu=MU, avoid=False)


def test_v_s_decreases(free_reach):
    """V_s (eq. 24) never rises in the sequential reach, nor in the synchronised one once parked
    (without the collision terms, which take priority over it)."""
    r = free_reach
    seq, sync = r.sequential, r.synchronised
    k = int(round(seq.start_time_s / r.dt))
    v = seq.V[k:]
    assert np.all(np.diff(v) <= 1e-12 * v[:-1])
    k = int(round(sync.synthesis_time_s / r.dt))
    v = sync.V[k:]
    assert v.shape[0] < 2 or np.all(np.diff(v) <= 1e-12 * v[:-1])
    assert sync.V[-1] < 1e-3 * sync.V[0]


def test_references_are_the_synthesis_trajectory(free_reach):
    r = free_reach
    sync = r.synchronised
    f = r.contour.evaluate(r.grasp.trajectory.reshape(-1))
    path = (f.points - r.robot.fingertip_radius * f.normals).reshape(-1, 2, 2)
    n = min(path.shape[0], sync.t.shape[0])
    np.testing.assert_allclose(sync.references[:n], path[:n], atol=1e-12)
    np.testing.assert_allclose(sync.t, r.dt * np.arange(sync.t.shape[0]))
    np.testing.assert_allclose(sync.tracking_error,
                               np.linalg.norm(sync.fingertips - sync.references, axis=2))
    # once caught up the fingertips stay near the moving contacts
    assert r.max_tracking_error is not None and r.max_tracking_error <= 2 * r.tolerance


def test_joint_speeds_and_limits_are_respected(results):
    for r in results.values():
        for run in (r.synchronised, r.sequential):
            qdot = np.diff(run.q, axis=0) / r.dt
            assert np.abs(qdot).max() <= r.robot.max_joint_speed * (1 + 1e-9)
            assert np.all(run.q >= r.robot.joint_limits[:, 0])
            assert np.all(run.q <= r.robot.joint_limits[:, 1])


def test_to_dict_is_the_cli_json(results):
    r = results["phone"]
    doc = json.loads(json.dumps(r.to_dict()))
    assert set(doc) >= {"grasp", "fingertips_final", "time_to_grasp_s",
                        "sequential_time_to_grasp_s", "max_tracking_error", "status"}
    assert doc["grasp"] == json.loads(json.dumps(r.grasp.to_dict()))
    np.testing.assert_allclose(doc["fingertips_final"], r.fingertips_final)
    assert doc["time_to_grasp_s"] == pytest.approx(r.time_to_grasp_s)
    assert doc["time_saved_s"] == pytest.approx(r.sequential_time_to_grasp_s - r.time_to_grasp_s)
    assert doc["status"] == "reached"
    assert doc["robot"]["arm_lengths"] == r.robot.to_dict()["arm_lengths"]
    np.testing.assert_allclose(doc["sequential_grasp_fractions"], r.sequential_grasp.fractions)


def test_with_a_maximal_opening():
    """The pen of Fig. 6 with d_max = 3: the grasp across the width, reached.

    With the Levenberg-Marquardt law: the tanh law chatters across the pen's flat
    sides (max theta 4.7 deg) and runs to its iteration cap.
    """
    # across a thin pen from below, one finger must pass over it: without the collision terms
    # (with them the hand coming from below is held off the pen's top, status "stalled")
    r = reach(pen(10.0, 1.0), mu=MU, start=(0.02, 0.52), max_opening=3.0, law="lm", avoid=False)
    assert r.status == "reached", r.reason
    assert r.grasp.opening < 3.0 and r.grasp.trajectory_active.any()
    assert r.time_to_grasp_s < r.sequential_time_to_grasp_s


def test_invariant_under_scaling_and_translation():
    """Same object in other units or moved, default robot with it: the same times."""
    base = reach(ellipse(3.0, 2.0), mu=MU, start=(0.1, 0.45), sequential=False)
    moved = reach(ellipse(30.0, 20.0, center=(50.0, -20.0)), mu=MU, start=(0.1, 0.45),
                  sequential=False)
    assert moved.time_to_grasp_s == pytest.approx(base.time_to_grasp_s)
    assert moved.max_tracking_error == pytest.approx(10 * base.max_tracking_error, rel=1e-6)


def test_a_given_grasp_is_played_back():
    c = ellipse(3.0, 2.0)
    g = fcgrasp.synthesize(c, mu=MU, start=(0.1, 0.45), law="gradient")
    r = reach(c, mu=MU, grasp=g, sequential=False)
    assert r.grasp is g and r.synchronised.synthesis_time_s == pytest.approx(g.iterations * r.dt)
    with pytest.raises(ValueError, match="grasp: give either"):
        reach(c, mu=MU, grasp=g, start=(0.1, 0.4))


def test_pairing_with_the_start_contacts():
    c = ellipse(3.0, 2.0)
    r = reach(c, mu=MU, start=(0.1, 0.45), pairing="start", sequential=False)
    tips0 = r.robot.fingertips()
    start = c.point(r.grasp.trajectory[0])
    f = list(r.synchronised.fingers)
    assert np.sum((tips0[f] - start) ** 2) <= np.sum((tips0[f[::-1]] - start) ** 2)
    with pytest.raises(ValueError, match="pairing: unknown pairing 'nearest'"):
        reach(c, mu=MU, pairing="nearest")


def test_unreachable_object_is_reported():
    robot = default_robot(size=6.0)  # built for an object at the origin
    r = reach(ellipse(3.0, 2.0, center=(60.0, 0.0)), mu=MU, robot=robot, start=(0.1, 0.45))
    assert r.status == "unreachable" and "beyond the reach" in r.reason
    assert r.sequential.status == "unreachable"
    assert r.time_to_grasp_s is None and r.to_dict()["time_to_grasp_s"] is None
    for run in (r.synchronised, r.sequential):
        assert np.isfinite(run.q).all() and run.t[-1] < 20.0  # stopped on the stall
        parked = max(run.start_time_s, run.synthesis_time_s)  # fixed references from here
        v = run.V[int(round(parked / r.dt)):]
        assert np.all(np.diff(v) <= 1e-12 * v[:-1])  # no divergence


def test_limits_that_forbid_the_grasp():
    robot = default_robot(ellipse(3.0, 2.0))
    q0 = robot.initial_posture
    limits = robot.joint_limits.copy()
    limits[3:] = np.column_stack([q0[3:] - 0.05, q0[3:] + 0.05])  # fingers nearly locked
    r = reach(ellipse(3.0, 2.0), mu=MU, robot=robot.replace(joint_limits=limits),
              start=(0.1, 0.45))
    assert r.status == "joint_limits", r.reason
    assert "finger" in r.reason and "limit" in r.reason
    run = r.synchronised
    assert np.all(run.q >= limits[:, 0]) and np.all(run.q <= limits[:, 1])
    assert run.frozen.any()


def test_singular_stall_is_reported():
    robot = default_robot(size=6.0)
    rho = 0.99 * robot.chain_reach(0)
    b = robot.base[:2]
    w = 0.2 * np.linalg.norm(robot.palm_offsets[0] - robot.palm_offsets[1]) / rho
    targets = b + rho * np.array([[math.cos(math.pi / 2 - w), math.sin(math.pi / 2 - w)],
                                  [math.cos(math.pi / 2 + w), math.sin(math.pi / 2 + w)]])
    assert robot.unreachable(targets) == ""  # no bound forbids it, yet no posture reaches it
    run = reach_targets(robot, targets)
    assert run.status == "singular", run.reason
    assert robot.singularity(run.q[-1]) < 1e-2


def test_no_grasp_is_reported():
    # d_max below every force-closure opening of the ellipse: the synthesis finds no grasp
    r = reach(ellipse(3.0, 2.0), mu=MU, max_opening=3.0, sequential=False, max_time=3.0)
    # nothing within the opening the hand may use: unreachable, saying why
    assert r.status == "unreachable" and "no force-closure grasp" in r.reason
    assert r.status in REACH_STATUSES


def test_bad_arguments():
    c = ellipse(3.0, 2.0)
    with pytest.raises(ValueError, match="dt"):
        reach(c, mu=MU, dt=0.0)
    with pytest.raises(ValueError, match="tolerance"):
        reach(c, mu=MU, tolerance=-1.0)
    with pytest.raises(ValueError, match="robot: expected an ArmHand"):
        reach(c, mu=MU, robot="arm")
    with pytest.raises(ValueError, match="controller"):
        reach(c, mu=MU, controller=1.0)
    with pytest.raises(ValueError, match="targets"):
        reach_targets(default_robot(), [1.0, 2.0])


def test_paper_metric_reaches_too_slower():
    c = ellipse(3.0, 2.0)
    fast = reach(c, mu=MU, start=(0.1, 0.45), sequential=False)
    paper = reach(c, mu=MU, start=(0.1, 0.45), sequential=False,
                  controller=ReachingLaw(metric="identity"), tolerance=0.05 * c.scale)
    assert paper.status == "reached", paper.reason
    assert paper.time_to_grasp_s > fast.time_to_grasp_s


def test_moving_object():
    """Contacts synthesised and tracked on a translating, rotating ellipse; the fingers follow."""
    pytest.importorskip("fcgrasp.tracking")
    c = ellipse(3.0, 2.0)
    motion = rigid_motion(c, velocity=(0.3, 0.0), angular_velocity=0.2)
    r = reach_moving(motion, mu=MU, duration=6.0, start=(0.1, 0.45))
    assert r.status == "reached", r.reason
    _no_slower(r)
    sync = r.synchronised
    k = sync.t.shape[0] - 1
    obj = motion(sync.t[k])
    # the references are on the moving object, the fingertips at them
    rt = r.robot.fingertip_radius  # the fingertips' centres stand their radius off the contacts
    np.testing.assert_allclose(r.final_frame.points - rt * r.final_frame.normals,
                               sync.references[k], atol=1e-12)
    d = np.min(np.linalg.norm(obj.sample(2048)[None] - sync.references[k][:, None], axis=2),
               axis=1) - rt
    assert d.max() < 0.01 * c.scale
    assert np.linalg.norm(sync.fingertips[k] - sync.references[k], axis=1).max() <= r.tolerance
    assert r.final_frame.force_closure
    assert sync.outlines.shape == (sync.t.shape[0], 200, 2)
    doc = json.loads(json.dumps(r.to_dict()))
    assert doc["grasp"]["force_closure"] is True and doc["status"] == "reached"


def _no_slower(r):
    """The synchronised reach of a moving object is no slower than the sequential one; faster
    when the tracked grasp takes time to become ready, the same loop when it is ready at once
    (the sequential arm then waits for nothing)."""
    sync, seq = r.synchronised, r.sequential
    assert seq.status == "reached", seq.reason
    assert sync.synthesis_time_s == seq.synthesis_time_s == seq.start_time_s
    if sync.synthesis_time_s > 0.0:
        assert r.time_to_grasp_s < r.sequential_time_to_grasp_s
    else:
        np.testing.assert_array_equal(sync.q, seq.q)
        assert r.time_to_grasp_s == r.sequential_time_to_grasp_s


def test_moving_object_tanh_tracker_gains_its_synthesis_time():
    """With the bounded tanh law in the loop the tracked grasp takes time to be ready: the
    synchronised arm gains on the sequential one, which waits for it."""
    pytest.importorskip("fcgrasp.tracking")
    c = ellipse(3.0, 2.0)
    motion = rigid_motion(c, velocity=(0.3, 0.0), angular_velocity=0.2)
    r = reach_moving(motion, mu=MU, duration=6.0, start=(0.1, 0.45), law="tanh")
    assert r.status == "reached", r.reason
    assert r.synchronised.synthesis_time_s > 0.0
    _no_slower(r)


def _fig7(avoid):
    tracking = pytest.importorskip("fcgrasp.tracking")
    motion = tracking.fig7_motion()
    return reach_moving(lambda t: motion(min(t / 2.0, 1.0)), mu=MU, duration=6.0,
                        start=(0.1, 0.45), robot=default_robot(size=8.0), avoid=avoid)


def test_deforming_object_fig7():
    """The paper's Fig. 7 ellipse (a circle stretched and turned in 2 s), reached as it deforms
    (the reaching law alone; with the collision terms see the next test)."""
    r = _fig7(False)
    assert r.status == "reached", r.reason
    _no_slower(r)
    # the hand's contact opening bounds the tracked grasp
    assert r.final_frame.opening <= r.robot.contact_opening


def test_deforming_object_fig7_with_collision_terms():
    """Both schemes reach Fig. 7's deforming ellipse clear of it. (With the tanh law in the loop
    the tracked pair was lost at t ~ 1.8 s, chattering at the sharpening ends of the ellipse,
    kappa -> 16, and the sequential arm, closing later, never found a grasp to close on.)"""
    r = _fig7(True)
    assert r.status == "reached", r.reason
    assert r.synchronised.min_clearance > 0.0 and r.sequential.min_clearance > 0.0
    _no_slower(r)


def test_moving_object_as_a_sequence():
    pytest.importorskip("fcgrasp.tracking")
    c = ellipse(3.0, 2.0)
    r = reach_moving([c, c], mu=MU, duration=4.0, start=(0.1, 0.45), sequential=False)
    assert r.status == "reached" and r.sequential is None
    with pytest.raises(ValueError, match="object_at"):
        reach_moving([], mu=MU, duration=1.0)
