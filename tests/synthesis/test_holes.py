"""Grasps on objects with holes (fcgrasp.synthesis.holes), verified by exact normals."""

import math

import numpy as np
import pytest

import fcgrasp
from fcgrasp._kernels.twocurves import run_two, two_states
from fcgrasp._kernels.pair import pair_states
from fcgrasp.geometry.shape import Shape, inside_polygon
from fcgrasp.shapes import ellipse, rounded_rectangle_outline
from fcgrasp.synthesis.holes import rim_candidates, synthesize_shape
from common import ALPHA, MU


def _angles(p1, p2, n1, n2):
    """Independent: the angles between each contact's force (towards the other for a squeeze,
    given here as the chord) and its normal into the material."""
    l = (p2 - p1) / np.linalg.norm(p2 - p1)
    return (math.acos(np.clip(n1 @ l, -1, 1)), math.acos(np.clip(n2 @ -l, -1, 1)))


def test_two_curves_on_one_curve_are_the_one_curve_pair():
    c = ellipse(3.0, 2.0, angle=0.3)
    s = np.random.default_rng(0).uniform(0, c.length, (20, 2))
    np.testing.assert_allclose(two_states(s, c.curve, c.curve, 1.0), pair_states(s, c.curve),
                               atol=1e-13)


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_the_two_curve_jacobian_is_the_finite_difference(sign):
    a, b = ellipse(3.0, 2.0), ellipse(1.0, 0.6, center=(0.4, 0.1), angle=0.5)
    s = np.array([[1.1, 0.7], [4.0, 2.9], [7.5, 1.3]])
    st = two_states(s, a.curve, b.curve, sign)
    h = 1e-6
    for col in range(2):
        e = np.zeros(2)
        e[col] = h
        fd = (two_states(s + e, a.curve, b.curve, sign)[:, :2]
              - two_states(s - e, a.curve, b.curve, sign)[:, :2]) / (2 * h)
        np.testing.assert_allclose(st[:, [2 + col, 4 + col]], fd, atol=1e-6)


def test_the_rim_law_lowers_v_and_reaches_the_radial_chord_of_an_annulus():
    outer, hole = ellipse(3.0, 3.0), ellipse(2.0, 2.0)
    s0 = np.array([[1.0, 6.0], [5.0, 1.0], [10.0, 10.0], [15.0, 3.0]])
    v0 = 0.5 * (two_states(s0, outer.curve, hole.curve, -1.0)[:, :2] ** 2).sum(axis=1)
    s, status, it = run_two(s0, outer.curve, hole.curve, -1.0, ALPHA, 1e-9, 500, 1e-3)
    v = 0.5 * (two_states(s, outer.curve, hole.curve, -1.0)[:, :2] ** 2).sum(axis=1)
    assert (v < v0).all() and (status == 0).all()
    p1, p2 = outer.point(s[:, 0]), hole.point(s[:, 1])
    # radial: both contacts on one ray from the centre, the rim's width apart
    np.testing.assert_allclose(p1[:, 0] * p2[:, 1] - p1[:, 1] * p2[:, 0], 0.0, atol=1e-7)
    np.testing.assert_allclose(np.linalg.norm(p1 - p2, axis=1), 1.0, atol=1e-7)


def test_annulus_rim_grasps_at_any_angle_hold_by_the_exact_normals():
    sh = Shape(ellipse(3.0, 3.0), (ellipse(2.0, 2.0),))
    s, theta, opening, status = rim_candidates(sh, 0, mu=MU)
    angles = []
    for (s1, s2), th in zip(s, theta):
        p1, p2 = sh.outer.point(s1)[0], sh.holes[0].point(s2)[0]
        n1, n2 = -p1 / np.linalg.norm(p1), p2 / np.linalg.norm(p2)  # into the material
        t1, t2 = _angles(p1, p2, n1, n2)
        assert max(t1, t2) <= ALPHA
        np.testing.assert_allclose([t1, t2], th, atol=1e-6)
        angles.append(math.atan2(p1[1], p1[0]))
    assert np.ptp(np.unwrap(np.sort(angles))) > math.pi  # many directions around the ring
    g = synthesize_shape(sh, mu=MU)
    assert g.kind == "rim" and g.force_closure and g.curves == (0, 1)
    assert g.opening == pytest.approx(1.0, abs=1e-6)  # the thinnest grasp: across the rim
    doc = g.to_dict()
    assert [c["curve"] for c in doc["contacts"]] == [0, 1]
    assert {c["kind"] for c in doc["contacts"]} == {"rim"}


def test_an_internal_grasp_opens_against_the_hole_walls():
    sh = Shape(ellipse(3.0, 3.0), (ellipse(1.0, 0.5, center=(0.5, 0.0)),))
    g = synthesize_shape(sh, mu=MU, kinds=["internal"])
    assert g.kind == "internal" and g.force_closure and g.curves == (1, 1)
    # each finger pushes away from the other; the normal into the material points out of
    # the hole: the force (p1 - p2 at contact 1) must be inside its cone
    p1, p2 = g.points
    for p, q, n in ((p1, p2, g.normals[0]), (p2, p1, g.normals[1])):
        force = (p - q) / np.linalg.norm(p - q)
        assert math.acos(np.clip(force @ n, -1, 1)) <= ALPHA
        # the hole's exact outward normal at p: the ellipse's gradient
        grad = np.array([(p[0] - 0.5) / 1.0 ** 2, p[1] / 0.5 ** 2])
        assert math.acos(np.clip(force @ grad / np.linalg.norm(grad), -1, 1)) <= ALPHA
    # across the hole's minor axis: the spread is 2 b
    assert g.opening == pytest.approx(1.0, abs=1e-6)


def test_a_rounded_rectangle_with_an_off_centre_hole_is_grasped_across_its_thinnest_rim():
    outer = fcgrasp.Contour.from_points(rounded_rectangle_outline(6.0, 3.0, 0.5, n=1200))
    hole = ellipse(0.6, 0.6, center=(1.6, 0.3))
    sh = Shape(outer, (hole,))
    g = synthesize_shape(sh, mu=MU, kinds=["rim"])
    assert g.force_closure
    # the thinnest rim: from the hole's top (y = 0.9) to the top side y = 1.5 (the right
    # side's rim is 0.8, the bottom's 1.2): 0.6 wide, along y
    assert g.opening == pytest.approx(0.6, abs=2e-3)
    p_out, p_hole = g.points
    assert p_out[1] == pytest.approx(1.5, abs=2e-3) and p_out[0] == pytest.approx(1.6, abs=2e-2)
    n_out = np.array([0.0, -1.0])                          # the flat side, exact
    n_hole = (p_hole - [1.6, 0.3]) / np.linalg.norm(p_hole - [1.6, 0.3])
    assert max(_angles(p_out, p_hole, n_out, n_hole)) <= ALPHA


def test_shapes_refuse_holes_outside_overlapping_or_reaching_the_boundary():
    outer = ellipse(3.0, 2.0)
    with pytest.raises(ValueError, match=r"holes\[0\]: not inside the outer contour"):
        Shape(outer, (ellipse(1.0, 1.0, center=(2.6, 0.0)),))   # a notch, not a hole
    with pytest.raises(ValueError, match=r"holes\[1\]: overlaps holes\[0\]"):
        Shape(outer, (ellipse(0.8, 0.8, center=(-0.5, 0)), ellipse(0.8, 0.8, center=(0.5, 0))))
    with pytest.raises(ValueError, match="holes: expected a list"):
        Shape(outer, ellipse(1.0, 1.0))
    with pytest.raises(ValueError, match="outer"):
        Shape(None)
    with pytest.raises(ValueError, match="kinds"):
        synthesize_shape(Shape(outer), mu=MU, kinds="rim")
    with pytest.raises(ValueError, match="no grasp of these kinds"):
        synthesize_shape(Shape(outer), mu=MU, kinds=["rim"])


def test_a_thick_c_is_one_outline_grasped_outside():
    # a C: the annulus cut open; its opening makes it an outline with a notch, not a hole
    t = np.linspace(0.3, 2 * math.pi - 0.3, 300)
    c_pts = np.vstack([np.column_stack([3 * np.cos(t), 3 * np.sin(t)]),
                       np.column_stack([2 * np.cos(t[::-1]), 2 * np.sin(t[::-1])])])
    c = fcgrasp.Contour.from_points(c_pts)
    g = synthesize_shape(Shape(c), mu=MU)
    assert g.kind == "external" and g.force_closure
    assert inside_polygon([[2.5, -0.0 + 0.0]], c_pts).tolist() == [False]  # the gap is open


def _jaw_enters(radius, jaw, clearance, depth):
    """Independent: a flat pad of width ``jaw`` closing onto the wall of a round hole meets
    it by its edges at ``x_f = sqrt(r^2 - (w/2)^2)`` from the centre (a V-contact, which
    holds whatever the wall's turn there), and the jaw reaches ``clearance + depth`` behind
    it: its far corners stay in the hole iff ``clearance + depth <= 2 x_f``."""
    return clearance + depth <= 2.0 * math.sqrt(radius ** 2 - (0.5 * jaw) ** 2)


@pytest.mark.parametrize("jaw, kind", [(0.5, "rim"), (3.0, "external")])
def test_a_rim_grasp_needs_the_inner_jaw_to_fit_the_hole(jaw, kind):
    from fcgrasp.gripper import Gripper
    from fcgrasp.synthesis.choice import grasp_for_gripper
    from fcgrasp.synthesis.holes import with_holes

    sh = Shape(ellipse(3.0, 3.0), (ellipse(2.0, 2.0),))
    gripper = Gripper.parallel_jaw(max_opening=10.0, jaw=jaw, clearance=0.2)
    # the jaw (as deep as it is wide) enters the hole (radius 2) or meets its far wall
    assert _jaw_enters(2.0, jaw, 0.2, jaw) == (kind == "rim")
    rim = synthesize_shape(sh, mu=MU, kinds=["rim"], gripper=gripper)
    assert rim.force_closure == (kind == "rim")
    if kind != "rim":
        assert rim.status == "violated" and "contact 2 (curve 1: the jaw" in rim.reason
    outside = grasp_for_gripper(sh.outer, mu=MU, gripper=gripper)
    g = with_holes(outside, sh.holes, gripper=gripper)
    assert getattr(g, "kind", "external") == kind
    if kind == "rim":  # across the rim: 1 wide, radial by the exact normals
        assert g.opening == pytest.approx(1.0, abs=1e-6)


@pytest.mark.parametrize("radius, fits", [(0.2, True), (0.3, False)])
def test_internal_fingertips_must_fit_side_by_side_in_the_hole(radius, fits):
    from fcgrasp.gripper import Gripper

    sh = Shape(ellipse(3.0, 3.0), (ellipse(1.0, 0.5, center=(0.5, 0.0)),))
    gripper = Gripper.fingertips(radius=radius, clearance=0.05)
    g = synthesize_shape(sh, mu=MU, kinds=["internal"], gripper=gripper)
    # across the minor axis (spread 1): the disks' centres 1 - 2 r apart, closed by the
    # clearances: room (1 - 2 r) - 2 (0.05) - 2 r
    assert ((1.0 - 2 * radius) - 0.1 - 2 * radius >= 0) == fits
    assert g.force_closure == fits
    if not fits:
        assert g.status == "violated" and "side by side" in g.reason
