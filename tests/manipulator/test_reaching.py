"""The reaching law (27)-(28): V_s_dot = -lambda A W A^T, bounded where A A^T -> 0, limits kept."""

import numpy as np
import pytest

from fcgrasp.manipulator import (ReachingLaw, default_robot, lyapunov, reach_targets,
                                 reaching_velocity)

ROBOT = default_robot(size=6.0)


def _state(rng, robot=ROBOT):
    q = robot.initial_posture + rng.uniform(-0.5, 0.5, robot.nq)
    tips = robot.fingertips(q)
    refs = tips + rng.normal(scale=0.3, size=(2, 2))
    pdot = rng.normal(size=(2, 2))
    return q, tips - refs, robot.jacobians(q), pdot


@pytest.mark.parametrize("metric", ["identity", "damped"])
def test_lyapunov_derivative_eq26(metric):
    """V_s_dot = e1.(J1 q_dot - p1*_dot) + e2.(J2 q_dot - p2*_dot) = -lambda A W A^T (undamped)."""
    rng = np.random.default_rng(1)
    for _ in range(20):
        q, e, jac, pdot = _state(rng)
        qdot, a, b = reaching_velocity(e, jac, pdot, gain=2.0, metric=metric, nu=0.0, rho=0.0)
        vdot = float(np.sum(e * (np.einsum("ijk,k->ij", jac, qdot) - pdot)))
        np.testing.assert_allclose(a, np.einsum("ij,ijk->k", e, jac), atol=1e-12)
        np.testing.assert_allclose(b, np.sum(e * pdot), atol=1e-12)
        if metric == "identity":
            expected = -2.0 * a @ a
        else:  # J W A^T = e for a full-rank J: each fingertip error decays at the gain
            expected = -2.0 * np.sum(e * e)
        assert vdot == pytest.approx(expected, rel=1e-8, abs=1e-10)


def test_damping_only_matters_near_singular_postures():
    rng = np.random.default_rng(2)
    q, e, jac, pdot = _state(rng)
    exact, _, _ = reaching_velocity(e, jac, pdot, gain=1.0, nu=0.0, rho=0.0)
    damped, _, _ = reaching_velocity(e, jac, pdot, gain=1.0, nu=1e-3, rho=1e-3)
    np.testing.assert_allclose(damped, exact, rtol=1e-3, atol=1e-6)


def test_error_zero_is_not_nan():
    q = ROBOT.initial_posture
    jac = ROBOT.jacobians(q)
    for metric in ("identity", "damped"):
        qdot, _, _ = reaching_velocity(np.zeros((2, 2)), jac, np.ones((2, 2)), gain=1.0,
                                       metric=metric, nu=0.1, rho=0.1)
        np.testing.assert_array_equal(qdot, 0.0)


def test_bounded_at_a_singular_posture():
    """A stretched robot (singular [J1; J2]) with the references moving: q_dot stays finite."""
    q = np.zeros(ROBOT.nq)  # arm and fingers straight: rank 3
    assert ROBOT.singularity(q) < 1e-9
    tips = ROBOT.fingertips(q)
    direction = np.array([[1.0, 0.0], [1.0, 0.0]])  # along the singular direction
    law = ReachingLaw()
    for scale in (1e-1, 1e-4, 1e-8):
        qdot, info = law.velocity(ROBOT, q, tips - scale * direction, 10.0 * direction)
        assert np.isfinite(qdot).all()
        assert np.abs(qdot).max() <= ROBOT.max_joint_speed * (1 + 1e-12)
    law = ReachingLaw(metric="identity")
    qdot, _ = law.velocity(ROBOT, q, tips - 1e-8 * direction, 10.0 * direction)
    assert np.isfinite(qdot).all() and np.abs(qdot).max() <= ROBOT.max_joint_speed * (1 + 1e-12)


def test_speed_bound_keeps_the_direction():
    q = ROBOT.initial_posture
    far = ROBOT.fingertips(q) + [[5.0, 5.0], [5.0, 6.0]]
    qdot, info = ReachingLaw().velocity(ROBOT, q, far, np.zeros((2, 2)))
    assert info["saturated"]
    assert np.abs(qdot).max() == pytest.approx(ROBOT.max_joint_speed)
    raw, _, _ = reaching_velocity(info["errors"], ROBOT.jacobians(q), np.zeros((2, 2)),
                                  gain=5.0, nu=0.01 * ROBOT.scale, rho=0.01)
    np.testing.assert_allclose(qdot / np.linalg.norm(qdot), raw / np.linalg.norm(raw),
                               atol=1e-12)
    assert info["A"] @ qdot < 0  # still a descent direction of V_s


def test_a_joint_at_its_limit_is_frozen():
    q0 = ROBOT.initial_posture
    limits = ROBOT.joint_limits.copy()
    limits[1] = [q0[1], q0[1] + 1.0]  # arm joint 2 at its lower limit
    robot = ROBOT.replace(joint_limits=limits)
    law = ReachingLaw()
    # a target the free law would reach by lowering joint 2
    free_qdot, _ = law.velocity(ROBOT, q0, ROBOT.fingertips(q0 + [0, -0.3, 0, 0, 0, 0, 0]),
                                np.zeros((2, 2)))
    assert free_qdot[1] < 0
    target = ROBOT.fingertips(q0 + [0, -0.3, 0, 0, 0, 0, 0])
    qdot, info = law.velocity(robot, q0, target, np.zeros((2, 2)))
    assert info["frozen"][1] and qdot[1] == 0.0
    assert info["A_free"] @ qdot < 0  # the other joints still lower V_s


@pytest.mark.parametrize("metric", ["damped", "identity"])
def test_v_s_decreases_reaching_fixed_points(metric):
    """V_s of eq. (24) never increases along a sampled reach of fixed targets (B = 0)."""
    rng = np.random.default_rng(5)
    for _ in range(3):
        q = ROBOT.initial_posture + rng.uniform(-0.6, 0.6, ROBOT.nq)
        targets = ROBOT.fingertips(q)
        run = reach_targets(ROBOT, targets, controller=ReachingLaw(metric=metric),
                            max_time=4.0 if metric == "identity" else None)
        v = run.V
        assert np.all(np.diff(v) <= 1e-12 * v[:-1]), f"V_s rose at {np.argmax(np.diff(v))}"
        np.testing.assert_allclose(v, [lyapunov(f - targets) for f in run.fingertips])
        if metric == "damped":
            assert run.status == "reached", run.reason
        else:  # the paper's Jacobian transpose: slow on the fingers' directions
            assert v[-1] < 0.05 * v[0]


def test_bad_law_options():
    with pytest.raises(ValueError, match="metric: unknown metric 'newton'"):
        ReachingLaw(metric="newton")
    with pytest.raises(ValueError, match="gain: expected a positive number"):
        ReachingLaw(gain=-1.0)
    with pytest.raises(ValueError, match="damping"):
        ReachingLaw(damping=0.0)
    with pytest.raises(ValueError, match="metric"):
        reaching_velocity(np.zeros((2, 2)), np.zeros((2, 2, 7)), np.zeros((2, 2)), gain=1.0,
                          metric="x")
