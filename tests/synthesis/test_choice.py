"""A grasp the gripper can execute (fcgrasp.synthesis.choice): on exact shapes the one a
person would pick, checked on the exact curve; the same under similarity transforms; the
same through the command line; and the reasons when none can be executed."""

import math

import numpy as np
import pytest

import fcgrasp
from fcgrasp.gripper import Gripper, boundary_samples
from fcgrasp.shapes import ellipse, pen, rounded_rectangle_outline
from fcgrasp.synthesis.choice import contact_tolerance, grasp_for_gripper
from common import ALPHA, MU


def _exact_theta(contour, grasp):
    """The errors of eq. (5)-(6) by the exact contour's normals at the contacts."""
    f = contour.evaluate(grasp.s)
    chord = f.points[1] - f.points[0]
    chord /= np.linalg.norm(chord)
    return np.arccos(np.clip([f.normals[0] @ chord, -(f.normals[1] @ chord)], -1, 1))


SHAPES = {
    "ellipse": (ellipse(3.0, 1.0, angle=0.4), 0.4),
    "pen": (pen(10.0, 1.0), 0.0),
    "rounded_rectangle": (fcgrasp.Contour.from_points(
        rounded_rectangle_outline(6.0, 2.0, 0.4, n=1024)), 0.0),
}


@pytest.mark.parametrize("name", SHAPES)
def test_the_chosen_grasp_is_across_the_middle_and_holds_on_the_exact_curve(name):
    contour, major = SHAPES[name]
    g = Gripper.parallel_jaw(max_opening=0.9 * contour.length / 2, jaw=0.4, clearance=0.1)
    grasp = grasp_for_gripper(contour, mu=MU, gripper=g)
    assert grasp.force_closure and grasp.execution.executable and grasp.execution.stable
    chord = grasp.points[1] - grasp.points[0]
    # across: the closing direction is the minor axis, within 3 degrees
    angle = abs(math.atan2(chord[1], chord[0]) - major) % math.pi
    assert abs(angle - math.pi / 2) < math.radians(3.0)
    # in the middle: the grasp axis through the centroid
    assert grasp.execution.axis_distance < 0.02 * contour.scale
    assert _exact_theta(contour, grasp).max() <= ALPHA
    assert grasp.execution.lift_force == pytest.approx(1 / (2 * MU), rel=0.05)


def test_the_choice_is_invariant_under_similarity_transforms():
    pts = rounded_rectangle_outline(6.0, 2.0, 0.4, n=800)
    g = Gripper.parallel_jaw(max_opening=4.0, jaw=0.5, clearance=0.1)
    first = grasp_for_gripper(fcgrasp.Contour.from_points(pts), mu=MU, gripper=g)
    k, phi, shift = 7.5, 1.1, np.array([40.0, -12.0])
    rot = np.array([[math.cos(phi), -math.sin(phi)], [math.sin(phi), math.cos(phi)]])
    moved = k * pts @ rot.T + shift
    gk = Gripper.parallel_jaw(max_opening=4.0 * k, jaw=0.5 * k, clearance=0.1 * k)
    second = grasp_for_gripper(fcgrasp.Contour.from_points(moved), mu=MU, gripper=gk)
    expected = k * first.points @ rot.T + shift
    if np.linalg.norm(second.points[0] - expected[0]) > np.linalg.norm(second.points[0]
                                                                        - expected[1]):
        expected = expected[::-1]  # the same pair, its contacts in the other order
    np.testing.assert_allclose(second.points, expected, atol=1e-4 * k)
    assert second.execution.lift_force == pytest.approx(first.execution.lift_force, rel=1e-4)
    rect = k * first.execution.rectangle @ rot.T + shift
    same = [np.allclose(second.execution.rectangle, np.roll(rect, r, axis=0), atol=1e-4 * k)
            for r in range(4)]
    assert any(same)


def test_no_grasp_within_the_opening_reports_max_opening_and_the_free_grasp():
    contour = ellipse(3.0, 2.0)
    g = Gripper.parallel_jaw(max_opening=3.0, jaw=0.5, clearance=0.2)   # 2 b = 4 > 2.6
    grasp = grasp_for_gripper(contour, mu=MU, gripper=g)
    assert not grasp.force_closure and grasp.status == "violated"
    assert grasp.violated == ("max_opening",)
    assert not grasp.execution.executable
    assert grasp.opening == pytest.approx(4.0, abs=1e-3)   # the best grasp without it


def _u_shape():
    """A U: arms 8 wide, 14 apart, on a base 8 high."""
    return np.array([[0, 0], [30, 0], [30, 40], [22, 40], [22, 8], [8, 8], [8, 40], [0, 40]],
                    dtype=float)


def test_no_pad_fits_reports_pad_fit():
    contour = fcgrasp.Contour.from_points(boundary_samples(_u_shape(), 0.25))
    # jaws 16 wide do not enter the 14-wide gap; the opening allows only the arms and base
    g = Gripper.parallel_jaw(max_opening=12.0, jaw=16.0, clearance=1.0, jaw_depth=20.0)
    grasp = grasp_for_gripper(contour, mu=MU, gripper=g)
    assert not grasp.force_closure and grasp.status == "violated"
    assert grasp.violated == ("pad_fit",)
    assert "fits its pads" in grasp.reason
    # a narrow jaw fits between the arms
    narrow = grasp_for_gripper(contour, mu=MU, gripper=Gripper.parallel_jaw(
        max_opening=12.0, jaw=4.0, clearance=1.0, jaw_depth=5.0))
    assert narrow.force_closure and narrow.execution.executable


def _comb():
    """A bar with three slots 3 wide and 6 deep in its top."""
    top = [[40, 12]]
    for x in (28, 18, 8):
        top += [[x + 3, 12], [x + 3, 6], [x, 6], [x, 12]]
    return np.array([[0, 0], [40, 0]] + top + [[0, 12]], dtype=float)


def test_a_crevice_the_fingertip_cannot_reach_is_never_a_contact():
    poly = _comb()
    contour = fcgrasp.Contour.from_points(boundary_samples(poly, 0.2))
    for radius in (2.0, 1.0):
        g = Gripper.fingertips(radius=radius)
        grasp = grasp_for_gripper(contour, mu=MU, gripper=g, starts=64)
        assert grasp.force_closure
        # independently: the fingertip's disk at each contact meets no edge of the polygon
        for p, n in zip(grasp.points, grasp.normals):
            centre = p - radius * n
            a, b = poly, np.roll(poly, -1, axis=0)
            ab = b - a
            t = np.clip(np.einsum("ij,ij->i", centre - a, ab) / np.einsum("ij,ij->i", ab, ab),
                        0, 1)
            d = np.hypot(*(a + t[:, None] * ab - centre).T).min()
            # within the contact tolerance (the fit's largest deviation here: corners)
            assert d >= radius - contact_tolerance(contour) - 1e-9
        assert contact_tolerance(contour) < 0.1 * radius
        # and the contacts are not inside a slot (below its rim, between its walls)
        for x, y in grasp.points:
            in_slot = y > 6.0 + 0.1 and any(s + 0.1 < x < s + 2.9 for s in (28, 18, 8))
            assert not (in_slot and 2 * radius > 3.0)




def _ellipse_offset_quality(a, b, delta, alpha):
    """Independent: the vertical chord x = delta of the ellipse x^2/a^2 + y^2/b^2 = 1 and its
    contacts' angles by the exact normals (the gradient (x/a^2, y/b^2), pointing out)."""
    if abs(delta) >= a:
        return -np.inf
    y = b * math.sqrt(1.0 - (delta / a) ** 2)
    worst = 0.0
    for py, force in ((-y, (0.0, 1.0)), (y, (0.0, -1.0))):   # each pushed towards the other
        n_in = -np.array([delta / a ** 2, py / b ** 2])
        n_in /= np.linalg.norm(n_in)
        worst = max(worst, math.acos(np.clip(n_in @ np.array(force), -1, 1)))
    return (alpha - worst) / alpha


@pytest.mark.parametrize("width", [0.5, 2.0, 4.0, 7.0])
def test_offset_quality_is_the_exact_chord_of_an_ellipse_offset_across_it(width):
    from fcgrasp.synthesis.choice import OFFSETS, offset_quality

    a, b = 3.0, 2.0
    c = ellipse(a, b)
    # the pair across the minor axis: the bottom and top of the ellipse, by nearest arc length
    s = np.linspace(0, c.length, 20001)
    pts = c.point(s)
    s_pair = np.array([[s[np.argmin(np.hypot(*(pts - (0.0, -b)).T))],
                        s[np.argmin(np.hypot(*(pts - (0.0, b)).T))]]])
    got = offset_quality(c, s_pair, width=width, alpha=ALPHA, tol=1e-6)[0]
    expected = min(_ellipse_offset_quality(a, b, f * width, ALPHA) for f in OFFSETS)
    if np.isfinite(expected):
        assert got == pytest.approx(expected, abs=1e-4)
    else:   # an offset of 3.5 passes beside an ellipse 3 wide each side: the pad misses it
        assert got == -np.inf
