"""The grasps a reach may go for: those the hand it has can open to and touch.

The hand's widest opening (:attr:`ArmHand.max_opening`, from its finger
kinematics within the joint limits) and its fingertips, as a
:class:`~fcgrasp.gripper.Gripper` of round fingertips
(:meth:`hand_gripper`: radius the robot's ``fingertip_radius``, pre-contact
``clearance``), are hard constraints of the synthesis: the contact opening
``max_opening - 2 r - 2 clearance`` is the ``max_opening`` constraint of
eq. (10)-(14) of every start, and a force-closure pair is a candidate only if
it holds on the input (:func:`fcgrasp.synthesis.verify.check_on_input`) and
the fingertip fits where it touches (:func:`fcgrasp.gripper.fit.finger_fit`).
:func:`candidates` returns the distinct candidates, best quality first, each
as the single-start synthesis that finds it (its trajectory is what the arm
pursues): first the grasps of the hand's straddle seeds (:func:`straddle_seeds`:
the object's lateral extremes across the approach at four depths from its side
nearest the base), then those whose chord lies across the direction from the
arm's base to the object (the hand straddles the object from the side it comes
from), then by quality; :func:`fcgrasp.manipulator.reach` simulates each and
keeps the one reached first.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..closure.constraints import MaxOpening, build_constraints
from ..gripper import Gripper, finger_fit
from ..synthesis import DEFAULT_STARTS, run_starts, synthesize
from ..synthesis.choice import contact_samples, contact_tolerance, grasp_for_gripper
from ..synthesis.starts import start_fractions
from ..synthesis.verify import check_on_input

__all__ = ["hand_gripper", "candidates", "Candidates", "straddle_seed", "straddle_seeds",
           "STRADDLE_DEPTHS", "DISTINCT", "SEED_POINTS"]

#: Two candidates whose contacts are both nearer than this (times ``R``) are the same grasp.
DISTINCT = 0.05


def hand_gripper(robot, clearance: float) -> Gripper:
    """The robot's hand as a :class:`~fcgrasp.gripper.Gripper` of two round fingertips.

    ``max_opening`` is between the fingertip surfaces: the widest fingertip-centre
    distance less two radii.
    """
    radius = max(robot.fingertip_radius, 1e-12 * robot.scale)
    return Gripper.fingertips(radius=radius, max_opening=robot.max_opening
                              - 2.0 * robot.fingertip_radius, clearance=clearance,
                              name="robot hand")


@dataclass(frozen=True)
class Candidates:
    """Grasps a reach may go for.

    Attributes
    ----------
    grasps : tuple of Grasp
        Force closure within the hand's opening, fitting its fingertips, best first.
    rejected : tuple of dict
        Why the other force-closure pairs of the search were dropped
        (``fractions``, ``reason``).
    gripper : Gripper
    cap : float
        The contact opening allowed (the ``max_opening`` constraint).
    failure : Grasp or None
        Without candidates: :func:`~fcgrasp.synthesis.choice.grasp_for_gripper`'s
        verdict (its ``reason`` says what blocks), a grasp to aim at anyway.
    """

    grasps: tuple
    rejected: tuple
    gripper: Gripper
    cap: float
    failure: object = None


def _cap_constraints(options, cap):
    """The user's constraints with the hand's opening as ``max_opening`` (the smaller wins)."""
    opts = dict(options)
    cons = build_constraints(constraints=opts.pop("constraints", None),
                             max_opening=opts.pop("max_opening", None),
                             opening_goal=opts.pop("opening_goal", None),
                             min_opening=opts.pop("min_opening", None),
                             prefer_center=opts.pop("prefer_center", False),
                             prefer_flat=opts.pop("prefer_flat", False),
                             avoid=opts.pop("avoid", None))
    user = [c for c in cons if isinstance(c, MaxOpening)]
    others = [c for c in cons if not isinstance(c, MaxOpening)]
    d_max = min([cap] + [c.d_max for c in user])
    goal = next((c.goal for c in user if c.goal is not None), None)
    keep = MaxOpening(d_max) if goal is None else MaxOpening(d_max, goal=goal)
    return others + [keep], opts


def candidates(contour, robot, *, mu: float, law, clearance: float, count: int,
               options: dict) -> Candidates:
    """The distinct grasps the hand can execute: those of the straddle seeds, then more in
    straddle order, then by quality (module docstring), ``count`` in all (one more than the
    straddle seeds' when they are as many).

    ``options`` are :func:`fcgrasp.synthesize`'s (``start``, ``starts``,
    ``target_quality``, ``max_iter``, the constraints).
    """
    gripper = hand_gripper(robot, clearance)
    cap = float(gripper.contact_opening)
    cons, opts = _cap_constraints(options, cap)
    start = opts.pop("start", None)
    starts = opts.pop("starts", None)
    refine = opts.pop("refine", False)
    common = {k: v for k, v in opts.items() if k in ("target_quality", "max_iter")}
    if start is not None:
        fractions = np.atleast_2d(np.asarray(start, dtype=float))
    else:  # the search's starts and the pair the hand straddles the object at
        seeds = straddle_seeds(contour, robot)
        fractions = np.vstack([start_fractions(None, DEFAULT_STARTS if starts is None
                                               else starts), seeds])
    batch = run_starts(contour, mu=mu, starts=fractions, law=law, constraints=cons, **common)
    alpha = float(np.arctan(mu))
    good = np.nonzero(batch.force_closure)[0]
    rejected = []
    if good.size:
        check = check_on_input(contour, batch.s[good], alpha=alpha, theta=batch.theta[good])
        for i in good[~check.holds]:
            rejected.append({"fractions": _fr(contour, batch.s[i]),
                             "reason": "not force closure by the input outline's normals"})
        good = good[check.holds]
    if good.size:
        tol = contact_tolerance(contour)
        f = contour.evaluate(batch.s[good].reshape(-1))
        fits, intrusion, _ = finger_fit(gripper, contact_samples(contour, tol),
                                        f.points.reshape(-1, 2, 2), f.normals.reshape(-1, 2, 2),
                                        tol=tol, alpha=alpha)
        for i, depth in zip(good[~fits.all(axis=1)], intrusion[~fits.all(axis=1)]):
            rejected.append({"fractions": _fr(contour, batch.s[i]),
                             "reason": f"the fingertip (radius {gripper.finger_radius:.4g}) "
                                       f"does not fit: the object stands {depth.max():.3g} "
                                       "into it"})
        good = good[fits.all(axis=1)]
    # each depth the hand can straddle the object at is a candidate, then the straddle order
    seeded = good[good >= len(fractions) - len(seeds)] if start is None else good[:0]
    order = [(True, i) for i in seeded] + \
        [(False, i) for i in good[_straddle_order(contour, robot, batch.s[good],
                                                  batch.quality[good])]]
    chosen, from_seeds = [], 0
    for is_seed, i in order:
        if not is_seed and len(chosen) >= max(count, from_seeds + 1):
            break
        p = contour.point(batch.s[i])
        if not any(_same(p, contour.point(batch.s[j]), DISTINCT * contour.scale)
                   for j in chosen):
            chosen.append(i)
            from_seeds += is_seed
    grasps = []
    for i in chosen:
        g = synthesize(contour, mu=mu, law=law, start=batch.start[i] / contour.length,
                       refine=refine, constraints=cons, **common)
        if g.force_closure:
            grasps.append(g)
    failure = None
    if not grasps:  # the gripper's verdict, from the caller's start if one was given
        failure = grasp_for_gripper(contour, mu=mu, gripper=gripper, rank="quality", law=law,
                                    constraints=[c for c in cons if not isinstance(c, MaxOpening)],
                                    starts=None if start is None else fractions, **common)
        # its refined run found one the hand executes, within the caller's opening too (the
        # verdict's search drops max_opening for the hand's own): a candidate
        d_max = min(c.d_max for c in cons if isinstance(c, MaxOpening))
        if failure.force_closure and failure.opening < d_max:
            grasps, failure = [failure], None
    return Candidates(grasps=tuple(grasps), rejected=tuple(rejected), gripper=gripper, cap=cap,
                      failure=failure)


#: Points of the outline searched for the straddle seed.
SEED_POINTS = 1024


def straddle_seed(contour, robot) -> np.ndarray:
    """The start pair at which the hand straddles the object: its two extreme points
    across the direction from the arm's base to the object.

    There the outward normals are ``+-`` that lateral direction, opposite to each other
    (an antipodal pair when the extremes face each other), and both are on the object's
    convex hull, on either side of the hand's path: the grasp a hand coming from the base
    closes on without passing over the object (the widest part of a glass's bowl, not
    its stem behind it). A start of the search besides its spread starts.

    Returns
    -------
    ndarray of shape (1, 2)
        Perimeter fractions.
    """
    return straddle_seeds(contour, robot)[:1]  # the whole depth comes first


#: Depths (fractions of the object's extent along the approach, from its side nearest the
#: base) at which :func:`straddle_seeds` straddles the object.
STRADDLE_DEPTHS = (1.0, 0.75, 0.5, 0.25)


def straddle_seeds(contour, robot) -> np.ndarray:
    """Start pairs at which the hand straddles the part of the object nearest it.

    For each depth ``f`` of :data:`STRADDLE_DEPTHS`: the two extreme points across the
    approach of the outline's points within ``f`` of the object's extent along the
    approach, from its side nearest the base (``f = 1``: :func:`straddle_seed`). A hand
    that closes on the widest part of a star or a shield must pass its fingers beside the
    parts nearer it; a straddle of the near part only does not.

    Returns
    -------
    ndarray of shape (k, 2)
        Perimeter fractions, distinct pairs, ``f = 1`` first.
    """
    pts = contour.sample(SEED_POINTS)
    toward = contour.centroid - robot.base[:2]
    toward = toward / np.linalg.norm(toward)
    lateral = np.array([-toward[1], toward[0]])
    depth, side = pts @ toward, pts @ lateral
    lo, hi = depth.min(), depth.max()
    out = []
    for f in STRADDLE_DEPTHS:
        near = np.nonzero(depth <= lo + f * (hi - lo))[0]
        pair = (near[np.argmin(side[near])], near[np.argmax(side[near])])
        if pair[0] != pair[1] and pair not in out:
            out.append(pair)
    return np.array(out, dtype=float) / SEED_POINTS


def _straddle_order(contour, robot, s, quality):
    """Candidates the hand can straddle first: the chord across the direction from the
    base to the object (in steps of 0.1 of ``|cos|``), then by quality."""
    pts = contour.point(s.reshape(-1)).reshape(-1, 2, 2)
    chord = pts[:, 1] - pts[:, 0]
    chord = chord / np.linalg.norm(chord, axis=1, keepdims=True)
    toward = contour.centroid - robot.base[:2]
    toward = toward / np.linalg.norm(toward)
    along = np.round(np.abs(chord @ toward), 1)
    return np.lexsort((-quality, along))


def _fr(contour, s):
    return [float(v) for v in np.mod(np.asarray(s) / contour.length, 1.0)]


def _same(p, q, tol):
    straight = max(np.linalg.norm(p[0] - q[0]), np.linalg.norm(p[1] - q[1]))
    crossed = max(np.linalg.norm(p[0] - q[1]), np.linalg.norm(p[1] - q[0]))
    return min(straight, crossed) < tol
