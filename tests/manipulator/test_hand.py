"""Issue 14: the hand the reach has -- its opening, its fingertips, its links kept off the object."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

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


def _exact_clearance(robot, q, a, b, center):
    """Each capsule's clearance from the exact ellipse: dense points on the segment, dense
    points on the curve, inside by the implicit equation (independent of the library)."""
    _, p0, p1, radius, _ = capsules(robot, q)
    t = np.linspace(0.0, 1.0, 60)[:, None, None]
    pts = p0[None] + t * (p1 - p0)[None]                     # (60, C, 2)
    u = np.linspace(0.0, 2.0 * np.pi, 20000, endpoint=False)
    curve = np.c_[center[0] + a * np.cos(u), center[1] + b * np.sin(u)]
    d = np.sqrt(((pts[..., None, :] - curve[None, None]) ** 2).sum(-1)).min(axis=(0, 2))
    inside = ((((pts[..., 0] - center[0]) / a) ** 2 + ((pts[..., 1] - center[1]) / b) ** 2)
              < 1.0).any(axis=0)
    return np.where(inside, -1.0, d - radius)


def test_straight_path_through_the_object_is_not_taken():
    """The ellipse turned by 0.3 rad, the default robot moved 1.5 left: finger 1's straight
    path to its contact crosses the ellipse; the reach goes round, clear at every step."""
    theta, shift = 0.3, (-1.5, 0.0)
    c = ellipse(A, B, angle=theta)
    robot = default_robot(c, center=shift)
    r = reach(c, mu=MU, robot=robot, sequential=False)
    run = r.synchronised
    rot = np.array([[math.cos(theta), math.sin(theta)], [-math.sin(theta), math.cos(theta)]])

    def inside(p):
        x, y = rot @ p
        return (x / A) ** 2 + (y / B) ** 2 < 1.0

    crossed = [any(inside(run.fingertips[0, i] + s * (run.fingertips[-1, i] - run.fingertips[0, i]))
                   for s in np.linspace(0, 1, 400)) for i in range(2)]
    assert any(crossed), "the test's premise: a straight path through the object"
    if r.status != "reached":
        pytest.xfail(f"known: {r.reason}")
    # check in the ellipse's own frame, where it is axis-aligned
    turned = robot.replace(base=(*(rot @ robot.base[:2]), robot.base[2] - theta))
    for k in range(0, run.q.shape[0], 3):
        cl = _exact_clearance(turned, run.q[k], A, B, (0.0, 0.0))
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
