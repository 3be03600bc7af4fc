"""Pad and fingertip fit, squeeze stability and the lift force, each against an
independent computation (hand geometry, brute-force distances, a numerical width
function, a numerical optimum of the friction limit)."""

import math

import numpy as np
import pytest

from fcgrasp.gripper import (axis_distance, boundary_samples, fingertip_fit, lift_force,
                             pad_fit, squeeze_stable)
from fcgrasp.shapes import ellipse

MU = 0.364
ALPHA = math.atan(MU)


def _notched_square(notch_width, depth=5.0, size=40.0):
    """A square with a rectangular notch in its left side, centred at y = size / 2."""
    h0, h1 = 0.5 * (size - notch_width), 0.5 * (size + notch_width)
    return np.array([[0, 0], [size, 0], [size, size], [0, size], [0, h1], [depth, h1],
                     [depth, h0], [0, h0]], dtype=float)


@pytest.mark.parametrize("notch, fits", [(6.0, False), (14.0, True)])
def test_a_pad_does_not_bridge_a_notch_narrower_than_itself(notch, fits):
    samples = boundary_samples(_notched_square(notch), 0.05)
    pair = np.array([[[5.0, 20.0], [40.0, 20.0]]])  # the notch's bottom, the right side
    ok, proud, length, _ = pad_fit(samples, pair, jaw=10.0, clearance=2.0, jaw_depth=10.0,
                                tol=0.1)
    assert bool(ok[0, 0]) is fits and ok[0, 1]
    # the rims 5 deep, 3 from the contact: a face tilted by atan(5 / 3), outside the cone
    cone = pad_fit(samples, pair, jaw=10.0, clearance=2.0, jaw_depth=10.0, tol=0.1,
                   alpha=ALPHA)
    assert bool(cone[0][0, 0]) is fits
    # nor is it a V-contact: the pad would rest on the notch's flat lips (normals along the
    # chord), both level, not on a wall turned away from the contact
    assert cone[3][0, 0] == ("flat" if fits else "proud")
    # narrow: the rims stand the notch's depth proud of the contact; wide: nothing does
    assert proud[0, 0] == pytest.approx(5.0 if not fits else 0.0, abs=0.06)
    # the pads bear on their whole width where they fit (a flat face)
    assert length[0, 1] == pytest.approx(10.0, abs=0.06)
    if fits:
        assert length[0, 0] == pytest.approx(10.0, abs=0.06)


@pytest.mark.parametrize("rise", [0.2, 0.5, 1.0])
@pytest.mark.parametrize("spacing", [0.05, 0.2])
def test_a_pad_does_not_bridge_a_notch_on_ridged_lips(rise, spacing):
    # the notch (6 wide, 5 deep) of the square above, its lips raised into ridges `rise`
    # proud of the face (each face rising to it over 2): the pad (10 wide) meets the two
    # ridges' crests first, inside its strip, level -- convex corners, where a flat pad's
    # normal is its own, not a concave wall met by the pad's edges: not a V, no fit
    h0, h1 = 17.0, 23.0
    outline = np.array([[0, 0], [40, 0], [40, 40], [0, 40], [0, h1 + 2], [-rise, h1],
                        [5, h1], [5, h0], [-rise, h0], [0, h0 - 2]], dtype=float)
    pair = np.array([[[5.0, 20.0], [40.0, 20.0]]])
    fits, proud, _, how = pad_fit(boundary_samples(outline, spacing), pair, jaw=10.0,
                                  clearance=2.0, jaw_depth=10.0, tol=0.1, alpha=ALPHA)
    assert proud[0, 0] == pytest.approx(5.0 + rise, abs=1e-9)
    assert not fits[0, 0] and how[0, 0] != "v"


@pytest.mark.parametrize("spacing", [0.2, 0.5])
def test_a_pad_on_flat_tops_beside_a_dent_is_the_same_verdict_either_way_round(spacing):
    # a dent 5 deep whose walls rise from the contact to flat tops (the left one 6.5 to
    # 10.1 across, then a drop; the right one 8.5 to 10, then the wall rising on): a pad
    # 20 wide lands on both tops level, its left edge on a flat face, so not a V (as
    # Cornell's pcd0133's pixel outline); the verdict is the outline's, not the order of
    # its samples (it was "v" one way round and "proud" the other)
    face = [(-7.0, 14.0), (-5.0, 10.0), (-5.0, 8.5), (0.0, 0.0), (-5.0, -6.5), (-5.0, -10.1),
            (3.0, -10.1), (3.0, -14.0), (30.0, -14.0), (30.0, 14.0)]
    got = _verdicts_any_order(face, spacing, tol=0.955)
    assert [v[:2] for v in got] == [(False, "proud")] * 3
    assert [v[2] for v in got] == pytest.approx([5.0] * 3, abs=1e-9)


def _verdicts_any_order(face, spacing, *, tol):
    """(fits, how, protrusion) of a 20-wide pad on the contact (0, 0) of ``face``, its samples
    as they are, reversed and rolled."""
    samples = boundary_samples(np.array(face), spacing)
    pair = np.array([[[0.0, 0.0], [30.0, 0.0]]])
    got = []
    for order in (samples, samples[::-1].copy(), np.roll(samples, 37, axis=0)):
        fits, proud, _, how = pad_fit(order, pair, jaw=20.0, clearance=8.0, jaw_depth=20.0,
                                      tol=tol, alpha=ALPHA)
        got.append((bool(fits[0, 0]), str(how[0, 0]), float(proud[0, 0])))
    return got


@pytest.mark.parametrize("spacing", [0.1, 0.5])
def test_a_v_contact_on_a_level_top_at_the_pad_s_edge_either_way_round(spacing):
    # the left wall rises through the strip's edge (a V's side); the right one rises to a
    # flat top 8.5 to 10 across, level with the left at the pad's edges, then on beyond the
    # strip: the pad's right edge meets the top's outer end, where the wall turns up (a V);
    # the top's samples are all level, and which one the pad meets first is the outline's,
    # not the order of its samples (it was the inner end one way round: "proud")
    face = [(-9.0, 14.0), (-5.0, 10.0), (-5.0, 8.5), (0.0, 0.0), (-6.0, -12.0), (-6.0, -14.0),
            (30.0, -14.0), (30.0, 14.0)]
    got = _verdicts_any_order(face, spacing, tol=0.3)
    assert [v[:2] for v in got] == [(True, "v")] * 3


def test_a_pad_meets_another_part_of_the_object_behind_its_contact():
    # a U: grasping the right arm across its width puts the left jaw between the arms
    u = np.array([[0, 0], [30, 0], [30, 40], [22, 40], [22, 8], [8, 8], [8, 40], [0, 40]],
                 dtype=float)
    samples = boundary_samples(u, 0.05)
    pair = np.array([[[22.0, 25.0], [30.0, 25.0]]])
    deep = pad_fit(samples, pair, jaw=6.0, clearance=2.0, jaw_depth=20.0, tol=0.1)[0]
    thin = pad_fit(samples, pair, jaw=6.0, clearance=2.0, jaw_depth=10.0, tol=0.1)[0]
    assert not deep[0, 0] and thin[0, 0]  # a 22-deep jaw hits the left arm 14 behind


def test_a_tilted_face_within_the_friction_angle_still_takes_the_pad():
    # a face tilted by 10 degrees: the pad touches its edge first, on the same face
    t = math.radians(10.0)
    poly = np.array([[0, 0], [40, 0], [40, 40], [40 * math.tan(t), 40]], dtype=float)
    samples = boundary_samples(poly, 0.05)
    p1 = np.array([20 * math.tan(t), 20.0])
    pair = np.array([[p1, [40.0, 20.0]]])
    strict = pad_fit(samples, pair, jaw=10.0, clearance=2.0, jaw_depth=10.0, tol=0.1)[0]
    cone = pad_fit(samples, pair, jaw=10.0, clearance=2.0, jaw_depth=10.0, tol=0.1,
                   alpha=ALPHA)[0]
    assert not strict[0, 0] and cone[0, 0]
    tight = pad_fit(samples, pair, jaw=10.0, clearance=2.0, jaw_depth=10.0, tol=0.1,
                    alpha=math.radians(5.0))[0]
    assert not tight[0, 0]  # beyond a 5-degree cone: not a contact


def _crevice(width, depth=6.0):
    """A 30 x 20 rectangle with a slot of ``width`` into its top, centred at x = 15."""
    x0, x1 = 15 - width / 2, 15 + width / 2
    return np.array([[0, 0], [30, 0], [30, 20], [x1, 20], [x1, 20 - depth], [x0, 20 - depth],
                     [x0, 20], [0, 20]], dtype=float)


def _brute_penetration(poly, centre, radius):
    """How deep the polygon's boundary enters a disk: by the distance to every edge."""
    a, b = poly, np.roll(poly, -1, axis=0)
    ab = b - a
    t = np.clip(np.einsum("ij,ij->i", centre - a, ab) / np.einsum("ij,ij->i", ab, ab), 0, 1)
    d = np.hypot(*(a + t[:, None] * ab - centre).T).min()
    return max(0.0, radius - d)


@pytest.mark.parametrize("width, fits", [(4.0, False), (8.0, True)])
def test_a_fingertip_does_not_reach_into_a_crevice_narrower_than_itself(width, fits):
    poly = _crevice(width)
    samples = boundary_samples(poly, 0.02)
    pair = np.array([[[15.0, 14.0], [15.0, 0.0]]])     # the slot's bottom, the bottom side
    normals = np.array([[[0.0, -1.0], [0.0, 1.0]]])    # inward
    ok, pen, length = fingertip_fit(samples, pair, normals, radius=3.0, clearance=0.0,
                                    tol=0.05)
    assert bool(ok[0, 0]) is fits and ok[0, 1]
    brute = _brute_penetration(poly, np.array([15.0, 14.0 + 3.0]), 3.0)
    assert pen[0, 0] == pytest.approx(brute, abs=0.03)
    # on a flat face a disk of radius r touches within tol over 2 sqrt(2 r tol - tol^2)
    assert length[0, 1] == pytest.approx(2 * math.sqrt(2 * 3.0 * 0.05 - 0.05 ** 2), rel=0.05)


def _width(samples, phi):
    d = np.array([math.cos(phi), math.sin(phi)])
    proj = samples @ d
    return proj.max() - proj.min()


@pytest.mark.parametrize("a, b", [(3.0, 1.0), (2.0, 1.5), (1.2, 1.0)])
def test_squeeze_stability_is_a_minimum_of_the_width(a, b):
    c = ellipse(a, b)
    samples = c.sample(20000)
    for phi, s in ((math.pi / 2, (0.25, 0.75)), (0.0, (0.0, 0.5))):  # across, along
        arc = np.array(s) * c.length
        kappa = c.curvature(arc)[None]
        opening = np.linalg.norm(np.diff(c.point(arc), axis=0))
        h = 1e-2
        w2 = (_width(samples, phi + h) - 2 * _width(samples, phi) + _width(samples, phi - h))
        assert bool(squeeze_stable(kappa, [opening])[0]) is bool(w2 > 0)
        assert bool(w2 > 0) is (phi > 0)  # across the minor axis a minimum, along a maximum
    # the formula: w'' + w = rho1 + rho2, across the minor axis 2 a^2 / b - 2 b > 0
    assert squeeze_stable([[b / a ** 2, b / a ** 2]], [2 * b])[0]
    assert not squeeze_stable([[a / b ** 2, a / b ** 2]], [2 * a])[0]
    assert squeeze_stable([[0.0, -1.0]], [100.0])[0]  # flat or concave: never turns out


def _numeric_lift(d, l1, l2, theta, mu):
    """The least N (per unit weight) with forces f_i and torques tau_i in both pads' friction
    ellipses summing to the weight and its torque d: bisection on N, feasibility by the
    support function of the two ellipses' Minkowski sum over many directions."""
    budget = math.sqrt((mu * math.cos(theta)) ** 2 - math.sin(theta) ** 2)
    u = np.linspace(0, 2 * math.pi, 20001)
    u1, u2 = np.cos(u), np.sin(u)

    def feasible(n):
        a = budget * n
        b1, b2 = a * l1 / 4, a * l2 / 4
        h = np.hypot(a * u1, b1 * u2) + np.hypot(a * u1, b2 * u2)
        return np.all(u1 * 1.0 + u2 * d <= h + 1e-12)

    lo, hi = 0.0, 1e6
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if feasible(mid) else (mid, hi)
    return hi


@pytest.mark.parametrize("d, l1, l2, theta", [(0.0, 10, 10, 0.0), (3.0, 10, 10, 0.0),
                                             (3.0, 10, 10, 0.2), (8.0, 4, 4, 0.1)])
def test_lift_force_is_the_least_grip_force_for_equal_pads(d, l1, l2, theta):
    ours = lift_force([d], [[l1, l2]], [theta], MU)[0]
    assert ours == pytest.approx(_numeric_lift(d, l1, l2, theta, MU), rel=1e-4)


def test_lift_force_bounds_the_least_grip_force_for_unequal_pads():
    ours = lift_force([3.0], [[4.0, 16.0]], [0.0], MU)[0]
    best = _numeric_lift(3.0, 4.0, 16.0, 0.0, MU)
    assert best <= ours <= 1.15 * best   # equal utilisation: conservative, close
    assert lift_force([0.0], [[5, 5]], [0.0], MU)[0] == pytest.approx(1 / (2 * MU))
    assert lift_force([1.0], [[5, 5]], [ALPHA + 1e-6], MU)[0] == math.inf  # outside the cone


def test_axis_distance_and_similarity_invariance():
    pts = np.array([[[0.0, 0.0], [4.0, 0.0]], [[0.0, 0.0], [0.0, 2.0]]])
    np.testing.assert_allclose(axis_distance(pts, [1.0, 3.0]), [3.0, 1.0])
    # the lift force is a ratio of lengths: scaled, rotated and moved, the same number
    base = lift_force(axis_distance(pts, [1.0, 3.0]), [[2.0, 3.0], [1.0, 1.0]], [0.1, 0.0], MU)
    c, s, k = math.cos(0.7), math.sin(0.7), 3.5
    rot = np.array([[c, -s], [s, c]])
    moved = k * pts @ rot.T + [10.0, -4.0]
    centre = k * rot @ [1.0, 3.0] + [10.0, -4.0]
    again = lift_force(axis_distance(moved, centre), k * np.array([[2.0, 3.0], [1.0, 1.0]]),
                       [0.1, 0.0], MU)
    np.testing.assert_allclose(again, base, rtol=1e-12)


def _circle(radius, n=4000):
    t = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    return radius * np.column_stack([np.cos(t), np.sin(t)])


@pytest.mark.parametrize("jaw", [0.3, 0.6, 1.0])
def test_an_internal_pad_meets_the_concave_wall_of_a_round_hole_at_its_edges(jaw):
    # fingers opening outward in a hole of radius 1, across its diameter: the wall curves
    # round the flat pad and stands proud of it at the pad's edges by 1 - sqrt(1 - (w/2)^2)
    samples = boundary_samples(_circle(1.0), 1e-3)
    pair = np.array([[[-1.0, 0.0], [1.0, 0.0]]])
    fits, prot, _, _ = pad_fit(samples, pair, jaw=jaw, clearance=0.1, jaw_depth=0.5, tol=1e-4,
                            internal=True)
    h = 0.5 * jaw
    expected = 1.0 - np.sqrt(1.0 - h ** 2)
    # the outermost sample inside the strip lies at most one spacing (1e-3) short of its
    # edge, where the wall rises with slope h / sqrt(1 - h^2)
    short = 1e-3 * h / np.sqrt(1.0 - h ** 2)
    assert np.all(prot <= expected + 1e-9) and np.all(prot >= expected - short)
    assert not fits.any()
    # from outside (a squeeze on the disk) nothing stands proud of a pad on a convex wall
    fits, prot, _, _ = pad_fit(samples, pair, jaw=jaw, clearance=0.1, jaw_depth=0.5, tol=1e-4)
    assert fits.all() and np.all(prot == 0.0)


def test_an_internal_jaw_deeper_than_the_hole_meets_its_far_wall():
    samples = boundary_samples(_circle(1.0), 1e-3)
    pair = np.array([[[-1.0, 0.0], [1.0, 0.0]]])
    # clearance + depth past the diameter: the far wall (2 away, less its curvature) is proud
    _, prot, _, _ = pad_fit(samples, pair, jaw=0.2, clearance=0.5, jaw_depth=2.0, tol=1e-4,
                         internal=True)
    np.testing.assert_allclose(prot, 2.0, atol=2e-4)


def test_an_internal_fingertip_fits_a_hole_wider_than_itself():
    samples = boundary_samples(_circle(1.0), 1e-3)
    pair = np.array([[[-1.0, 0.0], [1.0, 0.0]]])
    into_material = np.array([[[-1.0, 0.0], [1.0, 0.0]]])   # out of the hole
    # a disk inside a circle of radius 1 touching it: fits for any radius < 1
    fits, pen, _ = fingertip_fit(samples, pair, into_material, radius=0.4, clearance=0.1,
                                 tol=1e-4, internal=True)
    assert fits.all() and pen.max() <= 1e-4
    # the same fingertip from outside the circle, as a squeeze with normals out of the hole,
    # would start inside the wall: it does not fit
    fits, pen, _ = fingertip_fit(samples, pair, into_material, radius=0.4, clearance=0.1,
                                 tol=1e-4)
    assert not fits.any()


@pytest.mark.parametrize("alpha", [None, ALPHA])
def test_the_compiled_pad_fit_is_the_reference_one(alpha):
    # the compiled loop against the first implementation (numpy and a k-d tree, kept in
    # tests/reference_pads.py) on random pairs of a notched square and a wavy outline
    from reference_pads import reference_pad_fit

    rng = np.random.default_rng(3)
    t = np.linspace(0, 2 * np.pi, 700, endpoint=False)
    wavy = np.column_stack([(30 + 4 * np.sin(5 * t)) * np.cos(t), (20 + 3 * np.cos(7 * t))
                            * np.sin(t)])
    v = 0
    # a flower's lobes have concave walls between them that pads meet by their edges
    flower = np.column_stack([(20 + 4 * np.cos(6 * t)) * np.cos(t),
                              (20 + 4 * np.cos(6 * t)) * np.sin(t)])
    for outline in (_notched_square(6.0), _notched_square(14.0), wavy, flower):
        samples = boundary_samples(outline, 0.2)
        pairs = samples[rng.integers(0, len(samples), size=(300, 2))]
        if outline is flower:   # from the valleys' bottoms, across the flower
            valleys = np.arange(6) * (2 * np.pi / 6) + np.pi / 6
            bottom = 16 * np.column_stack([np.cos(valleys), np.sin(valleys)])
            pairs = np.concatenate([pairs, np.stack([bottom, -bottom], axis=1)])
        for jaw, clearance, depth in ((10.0, 2.0, 10.0), (3.0, 0.0, 1.0)):
            got = pad_fit(samples, pairs, jaw=jaw, clearance=clearance, jaw_depth=depth,
                          tol=0.3, alpha=alpha)
            ref = reference_pad_fit(samples, pairs, jaw=jaw, clearance=clearance,
                                    jaw_depth=depth, tol=0.3, alpha=alpha)
            np.testing.assert_array_equal(got[0], ref[0])
            if alpha is not None:
                v += int((pad_fit(samples, pairs, jaw=jaw, clearance=clearance,
                                  jaw_depth=depth, tol=0.3, alpha=alpha)[3] == "v").sum())
            np.testing.assert_allclose(got[1], ref[1], atol=1e-12)
            np.testing.assert_allclose(got[2], ref[2], atol=1e-12)
    assert (v > 0) is (alpha is not None)   # the V-contacts are among them


def _ring_wall(radius):
    return boundary_samples(_circle(radius), 1e-3)


@pytest.mark.parametrize("radius", [1.1, 1.16, 1.175, 1.25, 1.6, 4.0])
def test_a_pad_meets_a_concave_wall_by_its_edges(radius):
    # a rim contact on the wall of a round hole, closing outward (into the material):
    # the pad (2 wide) lands by its edges sag = R - sqrt(R^2 - 1) short of the contact,
    # a V-contact that holds whatever the wall's turn there (asin(1 / R), up to 65 degrees
    # here); its jaw (clearance 0.2 + depth 1) then fits iff 1.2 <= 2 sqrt(R^2 - 1)
    pair = np.array([[[radius, 0.0], [radius + 1.0, 0.0]]])
    fits, prot, length, how = pad_fit(_ring_wall(radius), pair, jaw=2.0, clearance=0.2,
                                      jaw_depth=1.0, tol=1e-4, alpha=ALPHA)
    xf = math.sqrt(radius ** 2 - 1.0)
    sag = radius - xf
    if sag <= 1e-4:
        assert how[0, 0] == "flat"
        return
    assert bool(fits[0, 0]) is (1.2 <= 2 * xf)
    assert how[0, 0] == ("v" if 1.2 <= 2 * xf else "blocked")
    # the strip's outermost sample lies up to one spacing inside its edge
    assert prot[0, 0] == pytest.approx(sag, abs=2e-3)
    if fits[0, 0]:
        assert length[0, 0] == pytest.approx(2.0, abs=1e-2)   # its two edges bear the load
    # without the friction angle (the strict test) a pad standing off its contact never fits
    assert not pad_fit(_ring_wall(radius), pair, jaw=2.0, clearance=0.2, jaw_depth=1.0,
                       tol=1e-4)[0][0, 0]


def test_an_off_centre_pad_on_a_concave_wall_meets_one_side_first():
    # the chord 17 degrees off the radius: the pad (1 wide) meets the wall by one edge,
    # 0.30 proud of the contact, while the other stands behind it; the secant from the
    # contact to that edge is tilted by 31 degrees, beyond the cone: not a contact
    r = 1.25
    p = r * np.array([math.cos(0.3), math.sin(0.3)])
    pair = np.array([[p, p + np.array([1.0, 0.0])]])
    fits, prot, _, how = pad_fit(_ring_wall(r), pair, jaw=1.0, clearance=0.2, jaw_depth=1.0,
                                 tol=1e-4, alpha=ALPHA)
    y = p[1] + 0.5
    proud = p[0] - math.sqrt(r ** 2 - y ** 2)
    assert prot[0, 0] == pytest.approx(proud, abs=2e-3) and math.atan2(proud, 0.5) > ALPHA
    assert not fits[0, 0] and how[0, 0] == "proud"


def test_the_compiled_two_point_push_is_the_linear_programme():
    # the kernel's interval against scipy's LP (tests/reference_pads.py) on random V's
    from reference_pads import push_margin

    from fcgrasp._kernels.pads import two_point_push

    rng = np.random.default_rng(7)
    agree = 0
    for _ in range(400):
        ql = np.array([rng.uniform(-1, 0), rng.uniform(-1.5, -0.1)])
        qr = np.array([rng.uniform(-1, 0), rng.uniform(0.1, 1.5)])
        tl, tr = rng.uniform(-1.2, 1.2, size=2)
        nl, nr = (np.array([math.cos(t), math.sin(t)]) for t in (tl, tr))
        margin = push_margin(ql, nl, qr, nr, ALPHA)
        if abs(margin) < 1e-7:
            continue   # on the boundary: either answer
        assert (two_point_push(ql, nl, qr, nr, ALPHA) > 0) == (margin > 0)
        agree += margin > 0
    assert 40 < agree < 360   # both answers are exercised
    # a symmetric V holds by its normal forces alone (so within any cone, here 3 degrees),
    # whatever the turn; two walls turned the same way do not push along the chord
    q = (np.array([-0.5, -1.0]), np.array([-0.5, 1.0]))
    for turn in (0.1, 0.9, 1.4):
        n = (np.array([math.cos(turn), -math.sin(turn)]), np.array([math.cos(turn),
                                                                     math.sin(turn)]))
        assert two_point_push(q[0], n[0], q[1], n[1], math.radians(3.0)) > 0
    same = np.array([math.cos(1.0), math.sin(1.0)])
    assert two_point_push(q[0], same, q[1], same, ALPHA) <= 0
