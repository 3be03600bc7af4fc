"""Grasps on an object with holes: outside, across a rim, or inside a hole.

An object with holes (:class:`~fcgrasp.geometry.shape.Shape`) has three kinds
of two-finger grasp, each found by the control law with each contact moving on
its own closed curve (eq. (9) per curve, :mod:`fcgrasp._kernels.twocurves`):

* ``external``: both contacts on the outer contour, squeezing
  (:func:`~fcgrasp.synthesis.synthesize`);
* ``rim``: one contact on the outer contour and one on a hole's wall,
  squeezing the rim between them: the hole's normal is reversed so that each
  normal points into the material;
* ``internal``: both fingers in one hole, opening outward against its walls.
  The force at each contact is reversed (it points away from the other
  finger) and so is the normal into the material (out of the hole): the
  friction-cone test of eq. (5)-(6) is that of the hole's own contour with
  its own normals, so the hole is synthesised as if it were an object.

Every reported grasp is checked on the input (each contact on its own curve's
outline, the chord inside both cones by the outline's own normals) and, with a
gripper, it must fit where it touches (:func:`gripper_fits`): each pad or
fingertip against its own curve's outline (the jaw of a rim's inner contact
inside the hole), and for an internal grasp the two fingers, closed by their
clearances, side by side inside the hole.
Conventions: ``docs/conventions.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from .. import checks
from .._kernels.curve import frames_batch
from .._kernels.twocurves import run_two, two_states
from ..closure.errors import quality_of
from ..closure.problem import DEFAULT_TARGET_QUALITY, MIN_OPENING
from ..geometry.shape import Shape
from .synthesize import REFINE_THETA, synthesize
from .verify import CONTACT_DISTANCE

__all__ = ["ShapeGrasp", "synthesize_shape", "rim_candidates", "with_holes", "gripper_fits",
           "KINDS"]

KINDS = ("external", "rim", "internal")
#: Samples per curve of the coarse pass whose best pairs seed the rim runs ...
RIM_SAMPLES = 64
#: ... and how many of them.
RIM_SEEDS = 16
RIM_MAX_ITER = 500
_STATUS = {0: "converged", 1: "stalled", 2: "max_iter", 3: "collapsed"}
#: Why a pad does not fit (:func:`~fcgrasp.gripper.fit.pad_fit`'s ``how``), in a reason.
_PAD_WHY = {"blocked": ": the jaw, pad to body with its clearance, meets another part of "
                       "the curve",
            "proud": ": its face stands proud of the pad beyond the friction angle"}


@dataclass(frozen=True)
class ShapeGrasp:
    """A grasp on an object with holes.

    Attributes
    ----------
    kind : str
        ``"external"``, ``"rim"`` or ``"internal"``.
    curves : tuple of int
        The curve of each contact: 0 the outer contour, ``k`` hole ``k``
        (:attr:`Shape.curves`).
    s : ndarray of shape (2,)
        Arc lengths on those curves.
    points : ndarray of shape (2, 2)
    normals : ndarray of shape (2, 2)
        Unit normals pointing into the material.
    theta : ndarray of shape (2,)
        Angles between each contact's force and its normal, radians.
    quality : float
    force_closure : bool
    status, reason : str
    mu : float
    input_theta : ndarray of shape (2,)
        The same angles by the input outlines' own normals.
    lengths : tuple of float
        Perimeters of the two contacts' curves.
    contour : Contour
        The outer contour (what a figure draws).
    """

    kind: str
    curves: tuple
    s: np.ndarray
    points: np.ndarray
    normals: np.ndarray
    theta: np.ndarray
    quality: float
    force_closure: bool
    status: str
    reason: str
    mu: float
    input_theta: np.ndarray = field(repr=False)
    lengths: tuple = field(repr=False)
    contour: object = field(default=None, repr=False)

    @property
    def alpha(self) -> float:
        """float: half-angle of the friction cone, radians."""
        return math.atan(self.mu)

    @property
    def opening(self) -> float:
        """float: ``|p1 - p2|``."""
        return float(np.linalg.norm(self.points[1] - self.points[0]))

    def to_dict(self) -> dict:
        """The JSON form: contacts gain ``curve`` and ``kind``."""
        contacts = []
        for i in range(2):
            contacts.append({
                "curve": int(self.curves[i]), "kind": self.kind, "s": float(self.s[i]),
                "fraction": float(self.s[i] / self.lengths[i]),
                "point": [float(v) for v in self.points[i]],
                "normal": [float(v) for v in self.normals[i]],
                "theta_deg": math.degrees(float(self.theta[i])),
                "input_theta_deg": math.degrees(float(self.input_theta[i]))})
        return {"status": self.status, "reason": self.reason, "kind": self.kind,
                "force_closure": bool(self.force_closure), "quality": float(self.quality),
                "mu": float(self.mu), "opening": self.opening, "contacts": contacts}


def _input_angles(contours, signs, points, normals):
    """Distances to each contact's own outline and the angles by its own normals."""
    chord = points[1] - points[0]
    d = np.linalg.norm(chord)
    lines = (chord / d, -chord / d) if d > 0 else (np.zeros(2), np.zeros(2))
    theta = np.zeros(2)
    dist = np.zeros(2)
    limit = 0.0
    for i, (c, sign) in enumerate(zip(contours, signs)):
        n = normals[i]
        if c.outline is not None:
            o = c.outline
            dd, _, arc = o.nearest(points[i][None])
            dist[i] = dd[0]
            n = sign * o.normals(arc, half_width=o.window(c.scale))[0]
            limit = max(limit, CONTACT_DISTANCE * float(c.fit_tolerance))
        theta[i] = math.acos(max(-1.0, min(1.0, float(n @ lines[i]))))
    return theta, dist, limit


def rim_candidates(shape: Shape, hole: int, *, mu: float):
    """Run the rim law from the best pairs of a coarse pass between the outer contour and a
    hole, each to the best grasp of its basin (past any target quality, as the
    multi-start of :func:`~fcgrasp.synthesis.synthesize` refines).

    Returns
    -------
    s : ndarray of shape (m, 2)
        Final arc lengths (outer, hole).
    theta : ndarray of shape (m, 2)
    opening : ndarray of shape (m,)
    status : ndarray of int, shape (m,)
    """
    a, b = shape.outer, shape.holes[hole]
    alpha = math.atan(mu)
    fa = frames_batch(np.arange(RIM_SAMPLES) * (a.length / RIM_SAMPLES), a.curve)
    fb = frames_batch(np.arange(RIM_SAMPLES) * (b.length / RIM_SAMPLES), b.curve)
    n1 = np.column_stack([-fa[:, 3], fa[:, 2]])
    n2 = -np.column_stack([-fb[:, 3], fb[:, 2]])          # reversed: into the material
    chord = fb[None, :, :2] - fa[:, None, :2]
    d = np.linalg.norm(chord, axis=2)
    lhat = chord / np.maximum(d, 1e-300)[..., None]
    score = np.minimum(np.einsum("ij,ikj->ik", n1, lhat), -np.einsum("kj,ikj->ik", n2, lhat))
    score[d < MIN_OPENING * a.scale] = -np.inf
    order = np.argsort(score, axis=None)[::-1][:RIM_SEEDS]
    i, k = np.unravel_index(order, score.shape)
    s0 = np.column_stack([i * (a.length / RIM_SAMPLES), k * (b.length / RIM_SAMPLES)])
    # run past the target quality, as a multi-start does (REFINE_THETA), so that the
    # qualities of the runs compare and ties go to the thinner rim
    s, status, _ = run_two(np.ascontiguousarray(s0), a.curve, b.curve, -1.0, alpha,
                           REFINE_THETA * alpha, RIM_MAX_ITER, MIN_OPENING * a.scale)
    st = two_states(s, a.curve, b.curve, -1.0)
    return s, np.abs(st[:, :2]), st[:, 6], status


def _from_grasp(g, kind, curve, shape, flip):
    sign = -1.0 if flip else 1.0
    c = shape.curves[curve]
    return ShapeGrasp(kind=kind, curves=(curve, curve), s=g.s, points=g.points,
                      normals=sign * g.normals, theta=g.theta, quality=g.quality,
                      force_closure=g.force_closure, status=g.status, reason=g.reason,
                      mu=g.mu, input_theta=g.input_theta if g.input_theta is not None
                      else g.theta, lengths=(c.length, c.length), contour=shape.outer)


def _rim(shape, k, mu, target_quality, max_opening):
    a, b = shape.outer, shape.holes[k]
    s, theta, opening, status = rim_candidates(shape, k, mu=mu)
    alpha = math.atan(mu)
    ok = (theta.max(axis=1) <= alpha) & (opening >= MIN_OPENING * a.scale)
    if max_opening is not None:
        ok &= opening <= max_opening
    out = []
    for j in np.nonzero(ok)[0]:
        pa, pb = a.evaluate(s[j, 0]), b.evaluate(s[j, 1])
        points = np.vstack([pa.points, pb.points])
        normals = np.vstack([pa.normals, -pb.normals])
        th_in, dist, limit = _input_angles((a, b), (1.0, -1.0), points, normals)
        held = th_in.max() <= alpha and dist.max() <= limit + 1e-12
        q = float(quality_of(theta[j].max(), alpha))
        out.append(ShapeGrasp(
            kind="rim", curves=(0, k + 1), s=s[j].copy(), points=points, normals=normals,
            theta=theta[j].copy(), quality=q, force_closure=bool(held),
            # refined past the target, as a multi-start: converged once it is reached
            status=("converged" if q >= target_quality else _STATUS[int(status[j])])
            if held else "fails_on_input",
            reason=(f"rim of hole {k + 1}: quality {q:.3f}" if held else
                    "the rim grasp of the fit does not hold on the input outlines"),
            mu=float(mu), input_theta=th_in, lengths=(a.length, b.length), contour=a))
    return out


def gripper_fits(gripper, shape: Shape, grasp: ShapeGrasp, *,
                 samples: dict | None = None) -> tuple[bool, str]:
    """Whether the gripper's pads or fingertips fit a rim or internal grasp.

    Each contact is checked against its own curve's outline
    (:func:`~fcgrasp.gripper.fit.finger_fit` on
    :func:`~fcgrasp.synthesis.choice.contact_samples`): the outer contact's jaw
    lies outside the object, a hole contact's inside the hole, where only that
    hole's wall can stand in its way. A flat pad meets the concave wall of a
    hole by its two edges (a V-contact of :func:`~fcgrasp.gripper.fit.pad_fit`),
    ``R - sqrt(R^2 - W^2/4)`` short of the contact, and its jaw, pad and
    clearance (``W`` by ``clearance + jaw_depth``) must fit between there and the
    far wall: in a round hole of radius ``R``,
    ``R >= sqrt(((clearance + jaw_depth) / 2)^2 + (W / 2)^2)``. An internal grasp's
    fingers open outward (``internal=True``), and before they open, closed by their clearances,
    their bodies must not overlap: ``opening - 2 clearance >= 2 jaw_depth``
    (pads; less how far short of its contact each pad lands) or the fingertip
    disks' centres ``>= 2 radius`` apart.

    Parameters
    ----------
    gripper : Gripper
    shape : Shape
    grasp : ShapeGrasp
    samples : dict, optional
        A cache of each curve's ``(samples, tolerance)`` by curve index, filled as
        curves are met (several grasps of one shape sample each curve once).

    Returns
    -------
    fits : bool
    reason : str
        What does not fit (empty when it fits).
    """
    from ..gripper.fit import finger_fit, pad_fit
    from ..gripper.model import PARALLEL_JAW
    from .choice import contact_samples, contact_tolerance

    samples = {} if samples is None else samples
    internal = grasp.kind == "internal"
    jaw = gripper.kind == PARALLEL_JAW
    fits = [False, False]
    why = ["", ""]
    short = [0.0, 0.0]   # how far short of its contact each pad lands
    for k in set(grasp.curves):   # one fit per curve (an internal grasp has one)
        if k not in samples:
            tol = contact_tolerance(shape.curves[k])
            samples[k] = (contact_samples(shape.curves[k], tol), tol)
        pts, tol = samples[k]
        if jaw:
            ok, prot, _, how = pad_fit(pts, grasp.points[None], jaw=gripper.jaw,
                                    clearance=gripper.clearance, jaw_depth=gripper.jaw_depth,
                                    tol=tol, alpha=grasp.alpha, internal=internal)
        else:
            ok, _, _ = finger_fit(gripper, pts, grasp.points[None], grasp.normals[None],
                                  tol=tol, alpha=grasp.alpha, internal=internal)
        for i in range(2):
            if grasp.curves[i] == k:
                fits[i] = bool(ok[0, i])
                if jaw and not fits[i]:
                    why[i] = _PAD_WHY.get(str(how[0, i]), "")
                elif jaw and how[0, i] != "flat":
                    short[i] = float(prot[0, i])
    what = "pads" if jaw else "fingertips"
    if not all(fits):
        where = " and ".join(f"contact {i + 1} (curve {grasp.curves[i]}{why[i]})"
                             for i in range(2) if not fits[i])
        return False, f"the gripper's {what} do not fit at {where}"
    if internal:
        closed = grasp.opening - 2.0 * gripper.clearance
        if jaw:   # the pads land where they touch: on a hole's wall, by their edges
            room = closed - 2.0 * gripper.jaw_depth - short[0] - short[1]
        else:
            centres = grasp.points - gripper.finger_radius * grasp.normals
            room = (float(np.linalg.norm(centres[1] - centres[0])) - 2.0 * gripper.clearance
                    - 2.0 * gripper.finger_radius)
        if room < 0:
            return False, (f"the gripper's closed {what} do not fit side by side in hole "
                           f"{grasp.curves[0]} ({-room:.3g} too little room)")
    return True, ""


def synthesize_shape(shape, *, mu: float, kinds=KINDS, max_opening: float | None = None,
                     target_quality: float = DEFAULT_TARGET_QUALITY,
                     gripper=None) -> ShapeGrasp:
    """The best two-finger grasp of an object with holes, of the given kinds.

    Parameters
    ----------
    shape : Shape
    mu : float
    kinds : sequence of str
        Any of ``"external"``, ``"rim"``, ``"internal"``.
    max_opening : float, optional
        Largest distance between the contacts (for an internal grasp: the
        fingers' spread).
    target_quality : float
    gripper : Gripper, optional
        Rim and internal grasps it does not fit (:func:`gripper_fits`) are not
        grasps (``status="violated"``, the reason says where).

    Returns
    -------
    ShapeGrasp
        The force-closure grasp of highest quality (ties: the smaller opening)
        that holds on the input; without one, the closest with
        ``force_closure=False`` and the reason.
    """
    checks.instance(shape, "shape", Shape)
    checks.positive(mu, "mu")
    if isinstance(kinds, str) or not all(isinstance(k, str) for k in kinds):
        raise ValueError(f"kinds: expected a list of {', '.join(KINDS)}")
    for k in kinds:
        checks.one_of(k, "kinds", KINDS, what="grasp kind")
    if max_opening is not None:
        checks.positive(max_opening, "max_opening")
    checks.in_range(target_quality, "target_quality", 0.0, 1.0)
    found = []
    if "external" in kinds:
        found.append(_from_grasp(synthesize(shape.outer, mu=mu, max_opening=max_opening,
                                            target_quality=target_quality),
                                 "external", 0, shape, False))
    for k in range(len(shape.holes)):
        if "rim" in kinds:
            found.extend(_rim(shape, k, mu, target_quality, max_opening))
        if "internal" in kinds:
            found.append(_from_grasp(synthesize(shape.holes[k], mu=mu, max_opening=max_opening,
                                                target_quality=target_quality),
                                     "internal", k + 1, shape, True))
    if gripper is not None:
        cache = {}
        found = [_fitted(g, gripper, shape, cache) for g in found]
    grasps = [g for g in found if g.force_closure]
    if grasps:
        best = max(g.quality for g in grasps)
        tied = [g for g in grasps if g.quality >= best - 1e-6]
        return min(tied, key=lambda g: g.opening)
    if not found:
        raise ValueError("kinds: no grasp of these kinds exists on this shape (no holes)")
    return max(found, key=lambda g: g.quality)


def _fitted(g, gripper, shape, cache):
    """``g``, or not a grasp (``violated``) if the gripper does not fit it."""
    if g.kind == "external" or not g.force_closure:
        return g
    fits, why = gripper_fits(gripper, shape, g, samples=cache)
    return g if fits else replace(g, force_closure=False, status="violated", reason=why)


def with_holes(grasp, holes, *, gripper=None, max_opening: float | None = None):
    """The better of an outside grasp and the grasps across rims and inside holes.

    Parameters
    ----------
    grasp : Grasp
        The grasp chosen on the outer contour (:func:`~fcgrasp.synthesis.synthesize`
        or, with a gripper, :func:`~fcgrasp.synthesis.choice.grasp_for_gripper`).
    holes : sequence of Contour
        The object's holes (for a gripper: those its fingers can enter).
    gripper : Gripper, optional
        Its widest contact opening bounds the rim and internal grasps, and it
        must fit them (:func:`gripper_fits`).
    max_opening : float, optional
        A bound of its own on the rim and internal grasps' opening (a tracker's hard
        ``max_opening``); with a gripper, the smaller of the two.

    Returns
    -------
    Grasp or ShapeGrasp
        A rim or internal grasp when it is force closure and needs a smaller
        (pre-grasp) opening than the outside one -- the gripper's own order
        (:mod:`fcgrasp.synthesis.choice`): across the rim of a ring, not across
        the ring -- else ``grasp``.
    """
    holes = tuple(holes)
    if not holes:
        return grasp
    shape = Shape(grasp.contour, holes)
    limit = None if gripper is None else gripper.contact_opening
    if max_opening is not None:
        limit = max_opening if limit is None else min(limit, max_opening)
    inner = synthesize_shape(shape, mu=grasp.mu, kinds=("rim", "internal"), max_opening=limit,
                             target_quality=grasp.target_quality, gripper=gripper)
    if inner.force_closure and (not grasp.force_closure or inner.opening < grasp.opening):
        return inner
    return grasp
