"""The collision terms: velocity dampers above the reaching law, the clearance ascent below it."""

import numpy as np
import pytest

from fcgrasp.manipulator.avoidance import Avoidance, damped_velocity, null_space_clearance


def test_null_space_term_moves_no_fingertip():
    """``J q_dot = 0``, and it is the orthogonal projection of the ascent onto null(J)
    (against numpy's pseudo-inverse)."""
    rng = np.random.default_rng(3)
    jac, g = rng.normal(size=(4, 7)), rng.normal(size=(3, 7))
    d = np.array([0.05, 0.5, 0.2])
    out = null_space_clearance(jac, g, d, reach=0.3, gain=2.0, scale=1.0)
    np.testing.assert_allclose(jac @ out, 0.0, atol=1e-12)
    w = np.maximum(0.0, 0.3 - d) / np.sum(g * g, axis=1)
    q0 = 2.0 * (w @ g)
    expected = (np.eye(7) - np.linalg.pinv(jac) @ jac) @ q0
    np.testing.assert_allclose(out, expected, atol=1e-12)
    # it raises the clearances it acts on, to first order: a descent of the penalty
    assert np.maximum(0.0, 0.3 - d) @ (g @ out) > 0.0
    # nothing within reach: nothing to do
    assert not null_space_clearance(jac, g, d + 1.0, reach=0.3, gain=2.0, scale=1.0).any()


def test_null_space_term_keeps_frozen_joints():
    rng = np.random.default_rng(4)
    jac, g = rng.normal(size=(4, 7)), rng.normal(size=(2, 7))
    free = np.array([True, True, False, True, True, False, True])
    out = null_space_clearance(jac, g, np.array([0.0, 0.1]), reach=0.3, gain=1.0, scale=1.0,
                               free=free)
    assert np.all(out[~free] == 0.0)
    np.testing.assert_allclose(jac @ out, 0.0, atol=1e-12)


def test_damper_counts_the_objects_own_rate():
    """One damper: ``G q_dot + drift >= -gamma (d - d_safe)`` holds after the correction, with
    the least change of ``q_task`` (along ``G``)."""
    g = np.array([[1.0, 0.0, 0.0]])
    q_task = np.array([-10.0, 1.0, 0.0])
    kw = dict(safe=0.5, activation=2.0, gain=2.0, eps=1e-12)
    still, act = damped_velocity(q_task, g, np.array([1.0]), **kw)
    assert act[0] and g[0] @ still == pytest.approx(-2.0 * 0.5)
    coming, act = damped_velocity(q_task, g, np.array([1.0]), drift=np.array([-3.0]), **kw)
    assert act[0] and g[0] @ coming - 3.0 == pytest.approx(-2.0 * 0.5)
    np.testing.assert_allclose(coming[1:], q_task[1:])
    # a receding object leaves a task that satisfies the damper alone
    away, act = damped_velocity(np.array([-0.5, 0.0, 0.0]), g, np.array([1.0]),
                                drift=np.array([3.0]), **kw)
    assert not act.any() and away[0] == -0.5


def test_avoidance_options_are_checked():
    with pytest.raises(ValueError, match="null_gain"):
        Avoidance(clearance=0.1, null_gain=-1.0)
    assert Avoidance(clearance=0.1).null_gain > 0.0
