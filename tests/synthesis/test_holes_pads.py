"""A parallel jaw's pads across the rim of a ring (fcgrasp.synthesis.holes.gripper_fits):
the inner pad meets the hole's concave wall by its two edges (a V-contact), checked on the
exact circles by an independent force-closure test (qhull on the contacts' edge wrenches)."""

import math

import numpy as np
import pytest
from scipy.spatial import ConvexHull, QhullError

from fcgrasp.geometry.shape import Shape
from fcgrasp.gripper import Gripper, boundary_samples, pad_fit
from fcgrasp.shapes import ellipse
from fcgrasp.synthesis.choice import grasp_for_gripper
from fcgrasp.synthesis.holes import synthesize_shape, with_holes
from common import ALPHA, MU

OUTER = 2.0
#: A pad 2 wide (half 1), clearance 0.2 and jaw body 1 deep behind it.
JAW, CLEARANCE, DEPTH = 2.0, 0.2, 1.0


def _gripper():
    return Gripper.parallel_jaw(max_opening=10.0, jaw=JAW, clearance=CLEARANCE,
                                jaw_depth=DEPTH)


def _needed_radius():
    """Independent: the pad lands on a round hole's wall (radius R) by its edges, at
    ``x_f = sqrt(R^2 - h^2)`` from the centre, and its jaw reaches ``clearance + depth``
    behind it; the jaw's far corners stay inside the circle iff
    ``(x_f - C - T)^2 + h^2 <= R^2``, i.e. ``R >= sqrt(((C + T) / 2)^2 + h^2)``."""
    return math.hypot(0.5 * (CLEARANCE + DEPTH), 0.5 * JAW)


def _force_closure(points, normals, alpha=ALPHA):
    """Independent: the origin strictly inside the convex hull of the contacts' friction-cone
    edge wrenches (unit forces, torques about the origin): the Ferrari-Canny L1 > 0."""
    w = []
    for p, n in zip(points, normals):
        t = np.array([n[1], -n[0]])
        for sg in (1.0, -1.0):
            f = math.cos(alpha) * n + sg * math.sin(alpha) * t
            w.append([f[0], f[1], p[0] * f[1] - p[1] * f[0]])
    try:
        hull = ConvexHull(np.array(w))
    except QhullError:
        return False
    return bool(np.min(-hull.equations[:, 3]) > 1e-9)


def _pad_edges(p2, radius, jaw=JAW):
    """Where a flat pad ``jaw`` wide closing radially onto the point ``p2`` of a round hole
    of this radius touches the wall: at its two edges, with the wall's normals into the
    material."""
    u = p2 / np.linalg.norm(p2)
    v = np.array([-u[1], u[0]])
    h = 0.5 * jaw
    xf = math.sqrt(radius ** 2 - h ** 2)
    q = np.array([xf * u + h * v, xf * u - h * v])
    return q, q / radius


def test_a_ring_is_grasped_across_its_rim_by_a_pad_on_the_concave_wall():
    radius = 1.25
    assert radius > _needed_radius()    # a hole a little wider than the jaw needs (1.166)
    h = 0.5 * JAW
    # the wall at the pad's edges is turned asin(h / R) = 53 degrees away from the chord,
    # far outside the friction cone: one edge alone would slip, and the secant from the
    # contact to an edge is tilted by atan(sag / h) = 27 degrees, beyond the old allowance
    sag = radius - math.sqrt(radius ** 2 - h ** 2)
    assert math.asin(h / radius) > ALPHA and math.atan2(sag, h) > ALPHA
    sh = Shape(ellipse(OUTER, OUTER), (ellipse(radius, radius),))
    g = synthesize_shape(sh, mu=MU, kinds=["rim"], gripper=_gripper())
    assert g.kind == "rim" and g.force_closure, g.reason
    assert g.opening == pytest.approx(OUTER - radius, abs=1e-6)   # radial, across the rim
    p1, p2 = g.points
    # the pads as they land: the outer one on its contact (a convex wall), the inner one by
    # its edges, ``sag`` short of the contact
    t = np.linspace(0.0, 2.0 * math.pi, 4000, endpoint=False)
    hole = boundary_samples(radius * np.column_stack([np.cos(t), np.sin(t)]), 1e-3)
    fits, prot, length, how = pad_fit(hole, g.points[None], jaw=JAW, clearance=CLEARANCE,
                                      jaw_depth=DEPTH, tol=1e-4, alpha=ALPHA)
    assert how[0, 1] == "v" and fits[0, 1]
    assert prot[0, 1] == pytest.approx(sag, abs=1e-3)
    assert length[0, 1] == pytest.approx(JAW, abs=1e-2)
    # force closure of the grasp as executed, on the exact circles: the outer contact and the
    # inner pad's two edges, each with its cone
    q, nq = _pad_edges(p2, radius)
    n1 = -p1 / np.linalg.norm(p1)
    assert _force_closure(np.vstack([p1, q]), np.vstack([n1, nq]))
    # one edge alone with the outer contact is not: its normal is outside the cone of the chord
    assert not _force_closure(np.vstack([p1, q[:1]]), np.vstack([n1, nq[:1]]))
    # and with_holes prefers it to the grasp across the whole ring
    outside = grasp_for_gripper(sh.outer, mu=MU, gripper=_gripper())
    assert getattr(with_holes(outside, sh.holes, gripper=_gripper()), "kind", "") == "rim"


@pytest.mark.parametrize("radius, fits", [(1.10, False), (1.14, False), (1.19, True),
                                          (1.6, True)])
def test_a_rim_grasp_needs_the_jaw_to_enter_the_hole(radius, fits):
    # the pad (2 wide) is narrower than every one of these holes (2.2 and more across);
    # whether the jaw behind it enters is the geometry of _needed_radius (1.166)
    assert (radius >= _needed_radius()) == fits and 2 * radius > JAW
    sh = Shape(ellipse(OUTER, OUTER), (ellipse(radius, radius),))
    g = synthesize_shape(sh, mu=MU, kinds=["rim"], gripper=_gripper())
    assert g.force_closure == fits, g.reason
    if not fits:
        assert g.status == "violated"
        assert "contact 2 (curve 1: the jaw" in g.reason and "another part" in g.reason
    else:
        q, nq = _pad_edges(g.points[1], radius)
        n1 = -g.points[0] / np.linalg.norm(g.points[0])
        assert _force_closure(np.vstack([g.points[0], q]), np.vstack([n1, nq]))


@pytest.mark.parametrize("depth, fits", [(0.6, True), (0.8, False)])
def test_internal_pads_land_by_their_edges_and_must_fit_side_by_side(depth, fits):
    # pads 1.2 wide opening outward across a round hole of radius 1: each meets the wall by
    # its edges (turned asin(0.6) = 37 degrees, outside the cone) 0.2 short of its contact,
    # so closed by their clearances (0.05) the two jaws have 2 x_f - 2 C - 2 T of room,
    # x_f = sqrt(1 - 0.36) = 0.8: 0.3 with T = 0.6, -0.1 with T = 0.8 (the diameter alone,
    # 2 - 2 C - 2 T, would leave 0.3 even then)
    xf = math.sqrt(1.0 - 0.36)
    assert (2 * xf - 0.1 - 2 * depth >= 0) == fits and 2.0 - 0.1 - 2 * depth > 0
    assert math.asin(0.6) > ALPHA
    sh = Shape(ellipse(3.0, 3.0), (ellipse(1.0, 1.0),))
    gripper = Gripper.parallel_jaw(max_opening=10.0, jaw=1.2, clearance=0.05, jaw_depth=depth)
    g = synthesize_shape(sh, mu=MU, kinds=["internal"], gripper=gripper)
    assert g.kind == "internal" and g.force_closure == fits, g.reason
    assert g.opening == pytest.approx(2.0, abs=1e-6)
    if not fits:
        assert g.status == "violated" and "side by side" in g.reason
    else:
        # as executed: the two pads' four edges on the circle, each pushing out of the hole
        # (into the material) within its cone -- force closure on the exact circle
        pts, nrm = [], []
        for p in g.points:
            q, nq = _pad_edges(p, 1.0, jaw=1.2)
            pts.append(q)
            nrm.append(nq)
        assert _force_closure(np.vstack(pts), np.vstack(nrm))
