"""Moving contours: rigid motions, the deforming ellipse of Fig. 7, the one coefficient rotation."""

import math

import numpy as np
import pytest

import fcgrasp.manipulator
import fcgrasp.tracking
from fcgrasp.geometry import motion
from fcgrasp.geometry.motion import DeformingEllipse, fig7_motion, rigid_motion
from fcgrasp.geometry.shapes import rotate_coefficients
from fcgrasp.shapes import ellipse, star

#: Points of one curve evaluated twice by the same arc-length table agree to rounding.
SAME = 1e-12


def test_rigid_motion_moves_the_contour():
    c = ellipse(3.0, 2.0, center=(1.0, 1.0))
    move = rigid_motion(c, velocity=(1.0, -2.0), angular_velocity=math.pi / 2)
    at1 = move(1.0)
    np.testing.assert_allclose(at1.centroid, c.centroid + [1.0, -2.0], atol=1e-9)
    p = c.point([0.0])[0] - c.centroid
    np.testing.assert_allclose(at1.point([0.0])[0], c.centroid + [-p[1], p[0]] + [1.0, -2.0],
                               atol=1e-9)
    with pytest.raises(ValueError, match="velocity"):
        rigid_motion(c, velocity=(1.0,))


def test_rigid_motion_is_the_shapes_rotation():
    """A turned ellipse is ``ellipse(angle=...)``: one rotation of the coefficients for both."""
    c = ellipse(3.0, 2.0)
    at = rigid_motion(c, angular_velocity=0.5)(1.5)
    np.testing.assert_array_equal(at.coefficients, ellipse(3.0, 2.0, angle=0.75).coefficients)
    np.testing.assert_allclose(at.center, [0.0, 0.0], atol=SAME)
    assert rigid_motion(c)(0.0).coefficients.tolist() == c.coefficients.tolist()


def test_rotate_coefficients_turns_every_point():
    c = star(amplitude=0.2, lobes=5)
    angle = 0.7
    turned = fcgrasp.Contour(rotate_coefficients(c.coefficients, angle), c.center)
    rot = np.array([[math.cos(angle), -math.sin(angle)], [math.sin(angle), math.cos(angle)]])
    s = np.linspace(0.0, c.length, 17, endpoint=False)
    np.testing.assert_allclose(turned.point(s), c.point(s) @ rot.T, atol=SAME,
                               err_msg="s = 0 turns with the curve")


def test_rigid_motion_about_a_center():
    c = ellipse(3.0, 2.0)
    half = rigid_motion(c, angular_velocity=math.pi, center=(1.0, 0.0))(1.0)
    np.testing.assert_allclose(half.centroid, [2.0, 0.0], atol=1e-9)


@pytest.mark.parametrize("kwargs, name", [
    ({"velocity": (1.0, float("nan"))}, "velocity"),
    ({"velocity": "fast"}, "velocity"),
    ({"angular_velocity": True}, "angular_velocity"),
    ({"angular_velocity": float("inf")}, "angular_velocity"),
    ({"center": (1.0, 2.0, 3.0)}, "center"),
])
def test_rigid_motion_names_the_bad_argument(kwargs, name):
    with pytest.raises(ValueError, match=f"^{name}: "):
        rigid_motion(ellipse(3.0, 2.0), **kwargs)


def test_deforming_ellipse_is_the_shape_at_each_time():
    m = DeformingEllipse(a=(2.0, 4.0), b=(1.0, 0.5), angle=(0.0, 1.0),
                         center=((0.0, 0.0), (2.0, -2.0)))
    a, b, angle, center = m.parameters(0.25)
    assert (a, b, angle, *center) == pytest.approx((2.5, 0.875, 0.25, 0.5, -0.5))
    np.testing.assert_array_equal(m(0.25).coefficients,
                                  ellipse(a, b, center=center, angle=angle).coefficients)
    np.testing.assert_array_equal(m.times(5), [0.0, 0.25, 0.5, 0.75, 1.0])
    assert len(list(m.contours(3))) == 3
    assert fig7_motion().parameters(1.0)[:3] == pytest.approx((4.0, 0.5, math.pi / 4))


@pytest.mark.parametrize("call, name", [
    (lambda: DeformingEllipse(a=(3.0, -1.0)), "a"),
    (lambda: DeformingEllipse(b=(1.0,)), "b"),
    (lambda: DeformingEllipse(angle=(0.0, float("nan"))), "angle"),
    (lambda: DeformingEllipse(center=(0.0, 0.0)), "center"),
    (lambda: fig7_motion()(1.5), "t"),
    (lambda: fig7_motion().times(1), "frames"),
])
def test_deforming_ellipse_names_the_bad_argument(call, name):
    with pytest.raises(ValueError, match=f"^{name}: "):
        call()


def test_the_old_homes_still_work():
    assert fcgrasp.tracking.DeformingEllipse is motion.DeformingEllipse
    assert fcgrasp.tracking.fig7_motion is motion.fig7_motion
    assert fcgrasp.manipulator.rigid_motion is motion.rigid_motion
