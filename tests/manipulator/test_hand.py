"""Issue 14: the hand the reach has -- its opening, its fingertips, its links kept off the object."""

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial import cKDTree

import fcgrasp
from fcgrasp.manipulator import default_robot, reach, robot_from_dict
from fcgrasp.manipulator.clearance import capsules
from fcgrasp.shapes import ellipse

MU = 0.364
A, B = 2.0, 1.1


def _fk(doc, q_deg):
    """Forward kinematics from the robot file's fields alone (independent of the library)."""
    x, y = doc["base"]
    phi = math.radians(doc["base_angle_deg"])
    n = len(doc["arm_lengths"])
    q = [math.radians(v) for v in q_deg]
    for length, qk in zip(doc["arm_lengths"], q[:n]):
        phi += qk
        x, y = x + length * math.cos(phi), y + length * math.sin(phi)
    tips, k = [], n
    for i, lengths in enumerate(doc["finger_lengths"]):
        ox, oy = doc["palm_offsets"][i]
        fx = x + ox * math.cos(phi) - oy * math.sin(phi)
        fy = y + ox * math.sin(phi) + oy * math.cos(phi)
        psi = phi
        for length in lengths:
            psi += q[k]
            k += 1
            fx, fy = fx + length * math.cos(psi), fy + length * math.sin(psi)
        tips.append((fx, fy))
    return np.array(tips)


@pytest.fixture(scope="module")
def ellipse_csv(tmp_path_factory):
    t = np.linspace(0.0, 2.0 * np.pi, 400, endpoint=False)
    path = tmp_path_factory.mktemp("hand") / "ellipse.csv"
    np.savetxt(path, np.c_[A * np.cos(t), B * np.sin(t)], delimiter=",")
    return path


def test_issue_ellipse_reaches_and_the_posture_checks_out(ellipse_csv, tmp_path):
    """The 2.0 x 1.1 ellipse as a contour file reaches with the default robot; FK of
    joints_final_deg (robot file order) is fingertips_final; the trajectory file agrees."""
    out, traj = tmp_path / "r.json", tmp_path / "t.npz"
    r = subprocess.run([sys.executable, "-m", "fcgrasp", "reach", str(ellipse_csv), "--json",
                        str(out), "--trajectory", str(traj)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr + r.stdout
    doc = json.loads(out.read_text())
    assert doc["status"] == "reached", doc["reason"]
    assert doc["min_clearance"] > 0.0
    tips = _fk(doc["robot"], doc["joints_final_deg"])
    order = [f - 1 for f in doc["fingers"]]  # fingertips_final is in contact order
    np.testing.assert_allclose(tips[order], doc["fingertips_final"], atol=1e-9)
    assert len(doc["approach"]) == 2
    for a in doc["approach"]:
        assert abs(a["normal_distance"]) <= doc["tolerance"]
    z = np.load(traj)
    np.testing.assert_allclose(np.degrees(z["q"][-1]), doc["joints_final_deg"], atol=1e-9)
    assert z["fingertips"].shape == (z["t"].shape[0], 2, 2)


def test_csv_trajectory_reads_back(ellipse_csv, tmp_path):
    """``--trajectory x.csv``: one row a tick, the fingertip columns are the forward kinematics
    of the joint columns (by finger), the last row is the JSON's final posture."""
    out, traj = tmp_path / "r.json", tmp_path / "t.csv"
    r = subprocess.run([sys.executable, "-m", "fcgrasp", "reach", str(ellipse_csv), "--json",
                        str(out), "--trajectory", str(traj), "--no-sequential"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr + r.stdout
    doc = json.loads(out.read_text())
    table = np.genfromtxt(traj, delimiter=",", names=True)
    names = table.dtype.names
    joints = [f"q_{n.replace('.', '')}" for n in doc["joint_names"]]  # genfromtxt drops dots
    assert names == ("t", *joints, "f1_x", "f1_y", "f2_x", "f2_y", "clearance")
    q = np.column_stack([table[n] for n in joints])
    tips = np.column_stack([table[n] for n in ("f1_x", "f1_y", "f2_x", "f2_y")])
    assert q.shape[0] == round(table["t"][-1] / doc["dt_s"]) + 1 > 10
    np.testing.assert_allclose(np.diff(table["t"]), doc["dt_s"], rtol=1e-6)
    fk = np.array([_fk(doc["robot"], np.degrees(row)).reshape(-1) for row in q])
    np.testing.assert_allclose(fk, tips, atol=1e-6 * doc["robot"]["arm_lengths"][0])
    np.testing.assert_allclose(np.degrees(q[-1]), doc["joints_final_deg"], atol=1e-6)
    order = [f - 1 for f in doc["fingers"]]
    np.testing.assert_allclose(tips[-1].reshape(2, 2)[order], doc["fingertips_final"],
                               atol=1e-6)
    assert table["clearance"].min() == pytest.approx(doc["min_clearance"], rel=1e-6) or \
        table["clearance"].min() <= doc["min_clearance"]


def _exact_clearance(robot, q, a, b, center, to_frame=None, n_curve=20000):
    """Each capsule's clearance from the exact ellipse: dense points on the segment, their
    nearest of dense points on the curve (scipy's k-d tree, an exact nearest-neighbour
    search), inside by the implicit equation (independent of the library);
    ``to_frame`` maps world points into the frame where the ellipse is axis-aligned."""
    _, p0, p1, radius, _ = capsules(robot, q)
    t = np.linspace(0.0, 1.0, 60)[:, None, None]
    pts = p0[None] + t * (p1 - p0)[None]                     # (60, C, 2)
    if to_frame is not None:
        pts = to_frame(pts)
    u = np.linspace(0.0, 2.0 * np.pi, n_curve, endpoint=False)
    curve = np.c_[center[0] + a * np.cos(u), center[1] + b * np.sin(u)]
    d = cKDTree(curve).query(pts.reshape(-1, 2))[0].reshape(pts.shape[:2]).min(axis=0)
    inside = ((((pts[..., 0] - center[0]) / a) ** 2 + ((pts[..., 1] - center[1]) / b) ** 2)
              < 1.0).any(axis=0)
    return np.where(inside, -1.0, d - radius)


def test_straight_path_through_the_object_is_not_taken():
    """The ellipse turned by 0.3 rad, the default robot moved 1.5 left: finger 1's straight
    path to its contact crosses the ellipse; the reach goes round, clear at every step."""
    theta, shift = 0.3, (-1.5, 0.0)
    c = ellipse(A, B, angle=theta)
    robot = default_robot(c, center=shift)
    # a start that ends across the ellipse's ends (the search itself prefers the grasp the
    # hand straddles from where it is, whose straight paths stay clear)
    r = reach(c, mu=MU, robot=robot, sequential=False, start=(0.0, 0.5))
    run = r.synchronised
    rot = np.array([[math.cos(theta), math.sin(theta)], [-math.sin(theta), math.cos(theta)]])

    def inside(p):
        x, y = rot @ p
        return (x / A) ** 2 + (y / B) ** 2 < 1.0

    crossed = [any(inside(run.fingertips[0, i] + s * (run.fingertips[-1, i] - run.fingertips[0, i]))
                   for s in np.linspace(0, 1, 400)) for i in range(2)]
    assert any(crossed), "the test's premise: a straight path through the object"
    assert r.status == "reached", r.reason
    # check in the ellipse's own frame, where it is axis-aligned
    turned = robot.replace(base=(*(rot @ robot.base[:2]), robot.base[2] - theta))
    for k in range(0, run.q.shape[0], 3):
        cl = _exact_clearance(turned, run.q[k], A, B, (0.0, 0.0))
        assert cl[:-2].min() > 0.0, f"step {k}"
        assert cl[-2:].min() > -r.tolerance, f"step {k}"


def test_a_moving_object_across_the_straight_path_is_reached_clear():
    """The 2.0 x 1.1 ellipse translating and turning, the robot placed 1.5 left: a fingertip's
    straight path to its contact crosses the object; with the collision terms (on by
    default) the reach keeps every link out of the *moving* ellipse at every tick, checked
    in the ellipse's own frame at that tick's pose."""
    pytest.importorskip("fcgrasp.tracking")
    from fcgrasp.geometry.motion import rigid_motion
    from fcgrasp.manipulator import reach_moving

    c = ellipse(A, B)
    v, omega = np.array([0.15, 0.05]), 0.15
    motion = rigid_motion(c, velocity=v, angular_velocity=omega)  # about the origin
    robot = default_robot(c, center=(-1.5, 0.0))
    r = reach_moving(motion, mu=MU, duration=6.0, robot=robot, sequential=False)
    assert r.status == "reached", r.reason
    run = r.synchronised
    assert run.min_clearance > 0.0

    def frame(k):  # the world -> ellipse frame map at tick k: p = R(-wt) (x - v t)
        t = run.t[k]
        ct, st = math.cos(omega * t), math.sin(omega * t)
        rot = np.array([[ct, st], [-st, ct]])
        return lambda x: (np.asarray(x) - v * t) @ rot.T

    end = frame(run.t.shape[0] - 1)
    crossed = [any(np.sum((end(run.fingertips[0, i] + s * (run.fingertips[-1, i]
                                                            - run.fingertips[0, i]))
                           / [A, B]) ** 2) < 1.0 for s in np.linspace(0, 1, 400))
               for i in range(2)]
    assert any(crossed), "the test's premise: a straight path through the object"
    for k in range(run.q.shape[0]):
        cl = _exact_clearance(robot, run.q[k], A, B, (0.0, 0.0), to_frame=frame(k),
                              n_curve=4000)
        assert cl[:-2].min() > 0.0, f"step {k}"
        assert cl[-2:].min() > -r.tolerance, f"step {k}"


def test_a_hand_too_small_for_every_grasp_is_unreachable():
    """Fingers that open to 1.5 on an ellipse whose narrowest grasp is 2.2: unreachable, why."""
    doc = default_robot(ellipse(A, B)).to_dict()
    doc["finger_lengths"] = [[0.3, 0.2], [0.3, 0.2]]
    doc["initial_posture_deg"] = [56.25, -150.07, 93.82, 40, -30, -40, 30]
    small = robot_from_dict(doc)
    assert small.contact_opening < 2 * B
    r = reach(ellipse(A, B), mu=MU, robot=small, sequential=False, max_time=2.0)
    assert r.status == "unreachable" and "widest opening" in r.reason, r.reason
    # from a start of the caller's: the verdict is that start's own synthesis, not a search's
    start = (0.05, 0.62)
    r = reach(ellipse(A, B), mu=MU, robot=small, sequential=False, max_time=2.0, start=start)
    assert r.status == "unreachable" and "widest opening" in r.reason, r.reason
    assert np.allclose(r.grasp.start / r.grasp.contour.length, start), r.grasp.start


def test_bad_robot_files():
    doc = default_robot(ellipse(A, B)).to_dict()
    with pytest.raises(ValueError, match="^link_radius"):
        robot_from_dict({**doc, "link_radius": -0.1})
    with pytest.raises(ValueError, match="^fingertip_radius"):
        robot_from_dict({**doc, "fingertip_radius": -1.0})
    closed = dict(doc, joint_limits_deg=[[-170, 170]] * 3 + [[-1, 1], [-1, 1]] * 2,
                  initial_posture_deg=[56.25, -150.07, 93.82, 0.5, 0.5, -0.5, -0.5],
                  palm_offsets=[[0.0, 0.0], [0.0, 0.0]], fingertip_radius=0.2)
    with pytest.raises(ValueError, match="cannot open"):
        robot_from_dict(closed)


def test_widest_opening_against_the_straight_hand():
    """No finger limits: the widest opening is the palm width plus both fingers, straight out."""
    r = default_robot(size=4.0).replace(joint_limits=None)
    assert r.max_opening == pytest.approx(0.8 + 2 * 3.0, rel=1e-9)


def test_straddle_seed_is_the_extremes_across_the_approach():
    """The robot below the ellipse: the seed is its leftmost and rightmost points, whose
    normals are opposite (an antipodal pair across the hand's path); turned by 90 deg about
    the object, the robot's seed turns with it."""
    from fcgrasp.manipulator.grasps import straddle_seed

    c = ellipse(A, B)
    robot = default_robot(c)
    f = straddle_seed(c, robot)
    assert f.shape == (1, 2)
    p = c.point(f[0] * c.length)
    u = np.linspace(0.0, 2.0 * np.pi, 20000, endpoint=False)
    x = A * np.cos(u)
    np.testing.assert_allclose(sorted(p[:, 0]), [x.min(), x.max()], atol=1e-3)
    n = c.evaluate(f[0] * c.length).normals
    assert n[0] @ n[1] == pytest.approx(-1.0, abs=1e-5)
    side = robot.replace(base=(2 * robot.base[1], 0.0, 0.0))  # on the left, facing +x
    q = c.point(straddle_seed(c, side)[0] * c.length)
    np.testing.assert_allclose(sorted(q[:, 1]), [-B, B], atol=1e-3)


def test_straddle_seeds_straddle_the_part_of_the_object_nearest_the_base():
    """Each seed pair is the pair of lateral extremes (across the approach) of the outline's
    points within its depth of the side nearest the base, checked on a dense sampling (equal
    pairs of two depths are one seed); the whole depth first, equal to
    :func:`straddle_seed`."""
    from fcgrasp.manipulator.grasps import STRADDLE_DEPTHS, straddle_seed, straddle_seeds
    from fcgrasp.shapes import star

    c = star(lobes=8, amplitude=0.35)
    robot = default_robot(c)
    seeds = straddle_seeds(c, robot)
    np.testing.assert_array_equal(seeds[0], straddle_seed(c, robot)[0])
    assert 2 <= len(seeds) <= len(STRADDLE_DEPTHS)
    toward = c.centroid - robot.base[:2]
    toward /= np.linalg.norm(toward)
    lateral = np.array([-toward[1], toward[0]])
    dense = c.sample(20000)
    depth, side = dense @ toward, dense @ lateral
    lo, hi = depth.min(), depth.max()
    step = c.length / 1024  # the seeds' own sampling
    pairs = [np.sort(c.point(pair * c.length) @ lateral) for pair in seeds]
    for f in STRADDLE_DEPTHS:  # each depth's extremes are a seed (equal pairs are one seed)
        near = depth <= lo + f * (hi - lo)
        want = np.array([side[near].min(), side[near].max()])
        assert min(np.abs(p - want).max() for p in pairs) <= step, f


def test_a_star_whose_near_lobes_hold_the_fingers_off_its_widest_is_reached_clear():
    """An 8-lobed star: a hand straddling its widest lobes passes its fingers beside the
    lobes nearer the base and stalled there (before the straddle depths); it is reached,
    every capsule clear of the star at every step (dense points of the exact star, inside
    by a point-in-polygon test of its 20000-point sampling)."""
    from matplotlib.path import Path

    from fcgrasp.shapes import star

    c = star(lobes=8, amplitude=0.35)
    r = reach(c, mu=MU, sequential=False)
    assert r.status == "reached", r.reason
    curve = c.sample(20000)
    polygon = Path(curve)
    run = r.synchronised
    t = np.linspace(0.0, 1.0, 40)[:, None, None]
    for k in range(0, run.q.shape[0], 4):
        _, p0, p1, radius, _ = capsules(r.robot, run.q[k])
        pts = p0[None] + t * (p1 - p0)[None]                     # (40, C, 2)
        flat = pts.reshape(-1, 2)
        d = np.sqrt(((flat[:, None] - curve[None, ::4]) ** 2).sum(-1)).min(axis=1)
        d = d.reshape(pts.shape[:2]).min(axis=0) - radius
        inside = polygon.contains_points(flat).reshape(pts.shape[:2]).any(axis=0)
        clear = np.where(inside, -1.0, d)
        assert clear[:-2].min() > 0.0, f"step {k}"
        assert clear[-2:].min() > -2 * r.tolerance, f"step {k}"


def test_from_the_fingertips_nearest_points_synchronised_gains_the_synthesis_time():
    """Section VII's comparison: ONE synthesis from the points of the exact ellipse 3 x 2
    (turned 0.3) nearest the default robot's fingertips, both schemes on it. The
    sequential arm waits ``T_syn``, then reaches the final grasp; the synchronised arm
    pursues the moving contacts from ``t = 0``: it gains ``T_syn`` up to the difference of
    the two reaching motions. With the damped law each fingertip error decays as
    ``exp(-lambda t)`` (eq. (24)-(27)), so a reach from distance ``d`` to the tolerance takes
    ``ln(d / tol) / lambda``: the synchronised arm, starting at ``d_start`` from the start
    contacts, and the sequential one, at ``d_final`` from the final grasp, differ by
    ``ln(d_final / d_start) / lambda``, within one time constant ``1 / lambda`` while the
    ratio is below ``e`` (a premise, checked). Both runs are clear of the exact ellipse at
    every tick (links > 0, fingertips, which touch, > -tolerance)."""
    tracking = pytest.importorskip("fcgrasp.tracking")
    a, b, theta = 3.0, 2.0, 0.3
    c = ellipse(a, b, angle=theta)
    robot = default_robot(c)
    tips = robot.fingertips()
    s = tracking.nearest_arc_length(c, tips)
    # the nearest points against brute force on the exact ellipse
    u = np.linspace(0.0, 2.0 * np.pi, 200000, endpoint=False)
    rot = np.array([[math.cos(theta), math.sin(theta)], [-math.sin(theta), math.cos(theta)]])
    curve = np.c_[a * np.cos(u), b * np.sin(u)] @ rot           # world = R(theta) x
    brute = np.sqrt(((tips[:, None] - curve[None]) ** 2).sum(-1)).min(axis=1)
    np.testing.assert_allclose(np.linalg.norm(c.point(s) - tips, axis=1), brute, atol=1e-6)
    start = tuple(float(v) for v in s / c.length)
    r = reach(c, mu=MU, robot=robot, start=start)
    assert r.status == "reached", r.reason
    # one synthesis, from that start, both schemes on it
    g = r.grasp
    assert r.sequential_grasp is g and r.rejected == () and g.force_closure
    np.testing.assert_allclose(np.mod(np.asarray(g.trajectory)[0], c.length), s, atol=1e-9)
    t_syn = g.iterations * r.dt
    sync, seq = r.synchronised, r.sequential
    assert sync.synthesis_time_s == seq.synthesis_time_s == pytest.approx(t_syn)
    margin = 1.0 / r.law.lam(robot.scale)
    assert t_syn > 2.0 * margin, "the test's premise: a synthesis longer than the margin"
    p0, pf = c.point(np.asarray(g.trajectory)[0]), g.points
    d_start, d_final = (min(np.linalg.norm(tips - p), np.linalg.norm(tips - p[::-1]))
                        for p in (p0, pf))
    assert 1.0 <= d_final / d_start < math.e, "the margin's premise"
    gain = r.sequential_time_to_grasp_s - r.time_to_grasp_s
    assert r.time_to_grasp_s < r.sequential_time_to_grasp_s
    assert abs(gain - t_syn) <= margin, (gain, t_syn)
    # collision-free, both runs, every tick, in the ellipse's own frame
    def to_frame(x):
        return np.asarray(x) @ rot.T

    for run in (sync, seq):
        for k in range(run.q.shape[0]):
            cl = _exact_clearance(robot, run.q[k], a, b, (0.0, 0.0), to_frame=to_frame)
            assert cl[:-2].min() > 0.0, f"{run.scheme} step {k}"
            assert cl[-2:].min() > -r.tolerance, f"{run.scheme} step {k}"


_PHONE = Path(__file__).resolve().parents[2].parent / "shared" / "data" / "mpeg7" / \
    "cellular_phone-1.gif"


@pytest.mark.skipif(not _PHONE.is_file(), reason=f"shared silhouette not found at {_PHONE}")
def test_a_start_whose_plain_run_fails_on_the_input_is_reached_by_its_refined_run():
    """From the fingertips' nearest points of an MPEG-7 phone the plain run stops at a grasp
    of the fit that fails on the traced outline, while the gripper's refined run from the
    same start holds on it and the hand executes it: that grasp is reached (it was reported
    unreachable with it in hand), force closure by the outline's own normals."""
    from fcgrasp.images.pipeline import contour_from_image
    from fcgrasp.synthesis.verify import check_on_input
    from fcgrasp.tracking import nearest_arc_length

    traced = contour_from_image(str(_PHONE))
    c = traced.contour
    robot = default_robot(c)
    start = tuple(np.mod(nearest_arc_length(c, robot.fingertips()) / c.length, 1.0))
    plain = fcgrasp.synthesize(c, mu=MU, start=start, law="tanh", target_quality=0.5)
    assert plain.status == "fails_on_input"     # the premise: the plain run's grasp fails
    r = reach(c, mu=MU, robot=robot, start=start, sequential=False)
    assert r.status == "reached", r.reason
    assert r.grasp.force_closure
    alpha = math.atan(MU)
    assert check_on_input(c, r.grasp.s[None], alpha=alpha).holds.all()
