"""Forward kinematics and the fingertip Jacobians of eq. (22): by hand and by finite differences."""

import math

import numpy as np
import pytest

from fcgrasp.manipulator import ArmHand, default_robot, fingertip_jacobians, fingertips
from fcgrasp.manipulator.kinematics import link_points, stacked_jacobian

#: Central differences of step H have error ~ H**2 * |f'''| ~ 1e-10 here.
H = 1e-6
ATOL = 1e-7


def _robots():
    rng = np.random.default_rng(7)
    out = {"default": default_robot(size=6.0)}
    # asymmetric fingers (3 and 1 links), custom attachments, a 4-link arm
    out["asymmetric"] = ArmHand([2.0, 1.7, 1.1, 0.6], ([0.5, 0.4, 0.3], [0.9]),
                                palm_offsets=[[0.2, 0.3], [0.1, -0.4]], base=(1.0, -3.0, 0.4),
                                initial_posture=rng.uniform(-1, 1, 8))
    out["two_link_arm"] = ArmHand([1.0, 1.0], ([0.4, 0.4], [0.4, 0.4]), palm_width=0.3,
                                  initial_posture=[0.3, 0.8, 0.4, -0.3, -0.4, 0.3])
    return out


ROBOTS = _robots()


def _numeric_jacobian(robot, q):
    jac = np.zeros((2, 2, robot.nq))
    for j in range(robot.nq):
        dq = np.zeros(robot.nq)
        dq[j] = H
        jac[..., j] = (robot.fingertips(q + dq) - robot.fingertips(q - dq)) / (2 * H)
    return jac


def test_forward_kinematics_by_hand():
    # base at (1, 2) facing +y; arm 2 then 1; palm width 0.5; fingers of one link 0.3
    robot = ArmHand([2.0, 1.0], ([0.3], [0.3]), palm_width=0.5, base=(1.0, 2.0, math.pi / 2),
                    initial_posture=[0.0, -math.pi / 2, math.pi / 4, -math.pi / 4])
    arm, fingers, angles = robot.link_points()
    np.testing.assert_allclose(arm, [[1, 2], [1, 4], [2, 4]], atol=1e-12)
    # the palm faces +x after the elbow: finger 1 is attached on its left (+y)
    np.testing.assert_allclose(fingers[0][0], [2, 4.25], atol=1e-12)
    np.testing.assert_allclose(fingers[1][0], [2, 3.75], atol=1e-12)
    c = 0.3 / math.sqrt(2)
    np.testing.assert_allclose(robot.fingertips(), [[2 + c, 4.25 + c], [2 + c, 3.75 - c]],
                               atol=1e-12)
    np.testing.assert_allclose(angles[0], [math.pi / 2, 0.0], atol=1e-12)
    np.testing.assert_allclose(angles[1], [math.pi / 4], atol=1e-12)


@pytest.mark.parametrize("name", sorted(ROBOTS))
def test_jacobians_match_finite_differences(name):
    robot = ROBOTS[name]
    rng = np.random.default_rng(11)
    for q in [robot.initial_posture, *rng.uniform(-math.pi, math.pi, (6, robot.nq))]:
        np.testing.assert_allclose(robot.jacobians(q), _numeric_jacobian(robot, q),
                                   atol=ATOL * robot.scale, err_msg=f"{name} at q={q}")


def test_jacobian_structure_eq22():
    """J1 has no finger-2 columns and J2 no finger-1 columns; the arm moves both."""
    robot = ROBOTS["asymmetric"]
    n, m1 = robot.n_arm, robot.n_finger[0]
    jac = robot.jacobians()
    assert np.all(jac[0][:, n + m1:] == 0.0)
    assert np.all(jac[1][:, n:n + m1] == 0.0)
    assert np.abs(jac[0][:, :n]).min(axis=0).max() > 0 and np.abs(jac[1][:, :n]).max() > 0
    np.testing.assert_array_equal(robot.stacked_jacobian(), jac.reshape(4, robot.nq))


def test_batch_first():
    robot = ROBOTS["default"]
    rng = np.random.default_rng(3)
    q = rng.uniform(-2, 2, (4, 3, robot.nq))
    tips = robot.fingertips(q)
    jac = robot.jacobians(q)
    assert tips.shape == (4, 3, 2, 2) and jac.shape == (4, 3, 2, 2, robot.nq)
    np.testing.assert_allclose(tips[2, 1], robot.fingertips(q[2, 1]), atol=1e-14)
    np.testing.assert_allclose(jac[3, 0], robot.jacobians(q[3, 0]), atol=1e-14)
    assert stacked_jacobian(q, *robot._args()).shape == (4, 3, 4, robot.nq)


def test_base_pose_moves_everything_rigidly():
    robot = ROBOTS["asymmetric"]
    moved = robot.replace(base=(robot.base[0] + 3.0, robot.base[1] - 1.0, robot.base[2] + 0.7))
    c, s = math.cos(0.7), math.sin(0.7)
    rot = np.array([[c, -s], [s, c]])
    tips = robot.fingertips() - robot.base[:2]
    np.testing.assert_allclose(moved.fingertips() - moved.base[:2], tips @ rot.T, atol=1e-12)
    jac = robot.jacobians()
    np.testing.assert_allclose(moved.jacobians(), np.einsum("ab,ibk->iak", rot, jac),
                               atol=1e-12)


def test_wrong_q_shape_names_q():
    robot = ROBOTS["default"]
    with pytest.raises(ValueError, match=r"q: wrong shape \(5,\), expected \(7,\)"):
        robot.fingertips(np.zeros(5))
    with pytest.raises(ValueError, match="q: wrong shape"):
        fingertips(np.zeros(3), *robot._args())
    with pytest.raises(ValueError, match="q: wrong shape"):
        fingertip_jacobians(np.zeros((2, 8)), *robot._args())
    with pytest.raises(ValueError, match="q: wrong shape"):
        link_points(np.float64(1.0), *robot._args())
