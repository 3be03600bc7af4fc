"""Control laws: Lyapunov decrease, wrap-around, scale-freedom, options."""

import numpy as np
import pytest

from fcgrasp import GradientLaw, LevenbergMarquardt, TanhLaw, synthesize
from fcgrasp.closure import contact_errors, get_law
from fcgrasp.shapes import ellipse, star, superellipse
from common import MU


def _v(grasp):
    th = grasp.trajectory_theta
    return 0.5 * np.sum(th ** 2, axis=1)


@pytest.mark.parametrize("contour", [ellipse(3.0, 2.0), superellipse(2.0, 1.0),
                                     star(amplitude=0.2, lobes=5)], ids=["ellipse", "superellipse", "star"])
def test_paper_gradient_law_decreases_v_at_small_dt(contour):
    law = GradientLaw(dt=0.02)  # eta = 0.02 R^2: below 2 / lambda_max on these shapes
    for start in [(0.05, 0.3), (0.6, 0.8), (0.1, 0.9)]:
        g = synthesize(contour, mu=MU, start=start, law=law, max_iter=3000)
        v = _v(g)
        assert len(v) > 5
        assert np.all(np.diff(v) <= 1e-15), f"V increased from {start}"
        # the recorded errors are the errors at the recorded arc lengths
        np.testing.assert_allclose(g.trajectory_theta, contact_errors(contour, g.trajectory),
                                   atol=1e-12)


def test_tanh_law_decreases_v_and_bounds_the_speed():
    c = ellipse(3.0, 2.0)
    law = TanhLaw(dt=0.02)
    g = synthesize(c, mu=MU, start=(0.05, 0.3), law=law)
    assert g.force_closure
    assert np.all(np.diff(_v(g)) <= 1e-15)
    step = np.abs(np.diff(g.trajectory, axis=0))
    step = np.minimum(step, c.length - step)  # wrap-around
    assert step.max() <= 0.02 * c.scale * 1.0000001  # lambda dt = 0.02 R


def _theta_by_geometry(contour, traj):
    """Independent: the angles between each contact's normal (into the object) and the chord
    towards the other contact, from the contour's points and normals alone."""
    f = contour.evaluate(np.asarray(traj).reshape(-1))
    p, n = f.points.reshape(-1, 2, 2), f.normals.reshape(-1, 2, 2)
    chord = p[:, 1] - p[:, 0]
    chord /= np.linalg.norm(chord, axis=1, keepdims=True)
    c1 = np.clip(np.sum(n[:, 0] * chord, axis=1), -1.0, 1.0)
    c2 = np.clip(np.sum(-n[:, 1] * chord, axis=1), -1.0, 1.0)
    return np.column_stack([np.arccos(c1), np.arccos(c2)])


@pytest.mark.parametrize("start", [(0.48884954683346427, 0.9764623219360445),
                                   (0.7146185366547527, 0.16705292878227218)])
def test_the_tanh_step_does_not_chatter_across_a_kink(start):
    """On the 5-lobed star from these starts the tanh law's fixed step once jumped back and
    forth across the kink of max theta for all 2000 iterations at m = 0.46, V not falling:
    now each sampled step lowers V by Armijo's part of what the gradient promises (halved
    until it does), so V falls at every step and the run ends."""
    c = star()
    g = synthesize(c, mu=MU, start=start, law="tanh", target_quality=0.5, refine=False)
    assert g.status in ("converged", "stalled") and g.iterations < 100, (g.status, g.iterations)
    assert g.force_closure and g.quality >= 0.5
    theta = _theta_by_geometry(c, g.trajectory)
    np.testing.assert_allclose(theta, g.trajectory_theta, atol=1e-9)
    v = 0.5 * np.sum(theta ** 2, axis=1)
    assert np.all(np.diff(v) < 0.0)


def test_lm_accepts_only_steps_that_decrease_v():
    c = star(amplitude=0.2, lobes=5)
    rng = np.random.default_rng(4)
    for start in rng.uniform(0, 1, (20, 2)):
        g = synthesize(c, mu=MU, start=start)
        dv = np.diff(_v(g))
        assert np.all(dv <= 0.0), "an accepted step raised V"


def test_lm_reaches_the_goal_in_a_handful_of_iterations_where_the_gradient_law_needs_many():
    c = Contour_phone()
    lm = synthesize(c, mu=MU, start=(0.12, 0.55))
    gr = synthesize(c, mu=MU, start=(0.12, 0.55), law="gradient")
    assert lm.force_closure and gr.force_closure
    assert lm.iterations < gr.iterations


def Contour_phone():
    from fcgrasp import Contour
    from fcgrasp.shapes import phone_outline

    return Contour.from_points(phone_outline(), harmonics=32)


def test_arc_lengths_wrap_around():
    c = ellipse(3.0, 2.0)
    # a start straddling s = 0 must move through it
    for law in ["lm", "gradient", "tanh"]:
        g = synthesize(c, mu=MU, start=(0.97, 0.4), law=law)
        assert np.all((g.trajectory >= 0) & (g.trajectory < c.length))
        assert g.force_closure


@pytest.mark.parametrize("law", ["lm", "gradient", "tanh"])
def test_default_gains_are_scale_free(law):
    small = ellipse(3.0, 2.0)
    big = ellipse(3000.0, 2000.0, center=(1e4, -5e3))
    a = synthesize(small, mu=MU, start=(0.05, 0.3), law=law)
    b = synthesize(big, mu=MU, start=(0.05, 0.3), law=law)
    assert a.iterations == b.iterations
    np.testing.assert_allclose(a.fractions, b.fractions, atol=1e-9)
    np.testing.assert_allclose(a.theta, b.theta, atol=1e-9)


def test_law_names_and_bad_options():
    assert get_law(None).name == "lm"
    assert isinstance(get_law("gradient"), GradientLaw)
    with pytest.raises(ValueError, match="law: unknown law 'newton', expected one of gradient, lm, tanh"):
        get_law("newton")
    with pytest.raises(ValueError, match="gain: expected a positive number"):
        GradientLaw(gain=-1.0)
    with pytest.raises(ValueError, match="dt: expected a positive number"):
        TanhLaw(dt=0.0)
    with pytest.raises(ValueError, match="max_step"):
        LevenbergMarquardt(max_step=float("nan"))
