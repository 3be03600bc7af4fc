"""A grasp the gripper can execute, chosen the way it will be used: lifted off the table.

:func:`grasp_for_gripper` runs the multi-start search of
:func:`~fcgrasp.synthesis.synthesize` with the gripper's widest contact
opening as the hard ``max_opening`` constraint (eq. (10)-(14)), keeps the
force-closure grasps that hold on the input (:mod:`.verify`) and that the
gripper's pads or fingertips fit (:mod:`fcgrasp.gripper.fit`), and ranks them:

* ``rank="lift"`` (the default for outlines from images): a grasp that the
  object cannot turn out of first (a stable squeeze,
  :func:`fcgrasp.gripper.fit.squeeze_stable`: held across a local minimum of
  its width, not along a maximum), then one that stays force closure wherever
  the pads' centres land on their contacts (:func:`offset_quality`: the
  gripper offset across its chord by up to half its jaw, so that a grasp held
  by a bump of the outline narrower than the pad is not preferred), then one
  that the gripper's grip force can
  lift (:func:`fcgrasp.gripper.fit.lift_force` at most
  :attr:`Gripper.grip_force`: the chord inside both friction cones by the
  input's own normals, the centroid near the grasp axis, contacts long enough
  to resist the weight's torque about it), then the smaller pre-grasp opening
  (the least stroke and swept area of the jaws: across the object, not along
  it; openings within the contact tolerance are equal), then the smaller lift
  force; if the grip force lifts none, the least lift force. No weight or threshold of it was set on
  data: the order of these terms was chosen on the Cornell crops among a few
  alternatives (the README's table) and is reported on the Cornell photos;
* ``rank="quality"``: by ``m``, then the smaller opening, as
  :func:`~fcgrasp.synthesis.synthesize` does.

Conventions: ``docs/conventions.md``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np

from .. import checks
from ..closure.constraints import MaxOpening, build_constraints
from ..closure.errors import quality_of
from ..closure.problem import DEFAULT_TARGET_QUALITY, Problem
from ..geometry.contour import Contour
from ..gripper import (Gripper, axis_distance, boundary_samples, finger_fit, lift_force,
                       squeeze_stable)
from ..gripper.model import PARALLEL_JAW
from .starts import SEEDED_SPREAD, shape_seeds, spread_starts, start_fractions
from .synthesize import REFINE_THETA, _batch, synthesize
from .verify import CONTACT_DISTANCE, check_on_input

__all__ = ["grasp_for_gripper", "Execution", "RANKS", "contact_tolerance", "contact_samples",
           "centroid_chords", "offset_quality", "OFFSETS"]

RANKS = ("lift", "quality")

#: Contact tolerance of an exact shape, relative to ``R``.
EXACT_TOLERANCE = 1e-3
#: Directions of the chords through the centroid seeded with ``rank="lift"``.
CHORD_SEEDS = 16
#: The chords through the centroid run until the chord is inside half of both cones
#: (``m >= 1/2``), not to ``theta = 0``: on a tapered object (a cup, a bottle) a normal
#: chord exists only at its ends, and the lift force counts what the angle costs.
CHORD_TARGET = 0.5
#: The gripper's offsets across its chord, as fractions of its jaw (or fingertip) width,
#: under which :func:`offset_quality` asks a grasp to stay force closure: anywhere the
#: pad's centre may sit on its contact (half a jaw either side).
OFFSETS = (-0.5, -0.25, 0.25, 0.5)
#: Newton steps of :func:`offset_quality`.
OFFSET_STEPS = 8

def contact_tolerance(contour) -> float:
    """The distance below which two surfaces touch: the input check's contact limit
    (:data:`~fcgrasp.synthesis.verify.CONTACT_DISTANCE` fit tolerances) or, if larger,
    the fit's largest deviation from the input (where the surface is uncertain), or
    :data:`EXACT_TOLERANCE` ``R`` for an exact shape."""
    if contour.outline is None or not contour.fit_tolerance:
        return EXACT_TOLERANCE * contour.scale
    return max(CONTACT_DISTANCE * float(contour.fit_tolerance), float(contour.fit_max))


@dataclass(frozen=True)
class Execution:
    """How a gripper executes a grasp, and what it takes to lift the object with it.

    Attributes
    ----------
    gripper : Gripper
    opening : float
        Pre-grasp opening: contact distance + 2 clearances.
    rectangle : ndarray of shape (4, 2)
        The gripper's rectangle (:meth:`Gripper.rectangle`).
    fits : ndarray of bool, shape (2,)
        Each pad or fingertip fits where it touches.
    intrusion : ndarray of shape (2,)
        How far the object enters the jaw's strip or the fingertip's disk (0: none).
    contact_length : ndarray of shape (2,)
    axis_distance : float
        Distance of the centroid from the grasp axis.
    lift_force : float
        Grip force per unit weight that lifts the object (``inf``: it cannot).
    executable : bool
        Within the widest opening, and both fingers fit.
    rank : str
        The policy that chose the grasp.
    scale : float
        The contour's ``R`` (for the relative distances of the JSON).
    stable : bool
        Squeezing it is stable against the object turning in the fingers
        (:func:`fcgrasp.gripper.fit.squeeze_stable`).
    offset_quality : float
        The worst quality with the gripper offset across its chord
        (:func:`offset_quality`; ``>= 0``: force closure wherever the pads land).
    """

    gripper: Gripper
    opening: float
    rectangle: np.ndarray
    fits: np.ndarray
    intrusion: np.ndarray
    contact_length: np.ndarray
    axis_distance: float
    lift_force: float
    executable: bool
    rank: str
    scale: float
    stable: bool = True
    offset_quality: float = float("nan")

    def to_json(self) -> dict:
        """The JSON form (``gripper`` in ``synth --json``)."""
        g = self.gripper
        return {
            "name": g.name, "kind": g.kind, "opening": float(self.opening),
            "max_opening": g.max_opening, "jaw": g.jaw, "clearance": g.clearance,
            "jaw_depth": g.jaw_depth, "finger_radius": g.finger_radius,
            "rectangle": [[float(x), float(y)] for x, y in self.rectangle],
            "executable": bool(self.executable), "fits": [bool(f) for f in self.fits],
            "intrusion": [float(v) for v in self.intrusion],
            "score": {"rank": self.rank, "lift_force": _finite(self.lift_force),
                      "axis_distance": float(self.axis_distance), "stable": self.stable,
                      "offset_quality": _finite(self.offset_quality),
                      "axis_distance_r": float(self.axis_distance) / self.scale,
                      "contact_length": [float(v) for v in self.contact_length]},
        }


def centroid_chords(contour, directions, samples: int = 512) -> np.ndarray:
    """Start pairs on the chords through the area centroid, in the given directions.

    For each direction (an angle, radians) the line through the centroid leaves the
    contour at two extreme crossings (the first and last along the line): the
    grasp a person would try first across the object there. The control law
    then takes each to the nearest force-closure pair.

    Returns
    -------
    ndarray of shape (m, 2)
        Fractions of the perimeter, ``m <=`` the number of directions.
    """
    n = int(samples)
    pts = contour.sample(n) - contour.centroid
    out = []
    for phi in np.asarray(directions, dtype=float).reshape(-1):
        d = np.array([np.cos(phi), np.sin(phi)])
        side = pts[:, 0] * d[1] - pts[:, 1] * d[0]     # signed distance from the line
        nxt = np.roll(side, -1)
        k = np.nonzero((side <= 0) != (nxt <= 0))[0]
        if k.size < 2:
            continue
        t = side[k] / (side[k] - nxt[k])                 # crossing between samples k, k + 1
        along = (pts[k] + t[:, None] * (np.roll(pts, -1, axis=0)[k] - pts[k])) @ d
        f = (k + t) / n
        a, b = f[np.argmin(along)], f[np.argmax(along)]
        if abs(a - b) > 1e-9:
            out.append((a % 1.0, b % 1.0))
    return np.array(out, dtype=float).reshape(-1, 2)


def offset_quality(contour, s, *, width: float, alpha: float, tol: float,
                   offsets=OFFSETS) -> np.ndarray:
    """The worst quality of each pair when the gripper closes offset across its chord.

    A gripper placed ``delta`` across the chord (along its jaws) from the pair
    closes on the points where the offset line meets the contour near each
    contact: both contacts move the same way. For each ``delta`` in ``offsets
    * width`` each contact is carried there by Newton's method on its distance
    across the chord, ``(p(s) - p_i) . e = delta`` (``e`` the unit normal of the
    chord), and the pair's quality ``m`` (eq. (5)-(7), the fit's normals) is
    taken; the least over the offsets is returned. A pair whose offset line
    leaves the contour near a contact (the pad hangs over the object's edge:
    no crossing within ``tol``) scores ``-inf``.

    Parameters
    ----------
    contour : Contour
    s : ndarray of shape (B, 2)
        Arc lengths of the pairs.
    width : float
        The pad's width (or the fingertip's diameter).
    alpha : float
        Friction-cone half-angle, radians.
    tol : float
        Contact tolerance (:func:`contact_tolerance`).
    offsets : sequence of float
        Fractions of ``width``.

    Returns
    -------
    ndarray of shape (B,)
    """
    s = np.asarray(s, dtype=float).reshape(-1, 2)
    base = contour.point(s.reshape(-1)).reshape(-1, 2, 2)
    chord = base[:, 1] - base[:, 0]
    chord /= np.maximum(np.linalg.norm(chord, axis=1), 1e-300)[:, None]
    e = np.column_stack([-chord[:, 1], chord[:, 0]])[:, None, :]
    length = contour.length
    worst = np.full(s.shape[0], np.inf)
    for frac in offsets:
        delta = float(frac) * float(width)
        arc = s.copy()
        for step in range(OFFSET_STEPS + 1):
            f = contour.evaluate(np.mod(arc, length).reshape(-1))
            across = ((f.points.reshape(-1, 2, 2) - base) * e).sum(axis=2) - delta
            if step == OFFSET_STEPS or np.abs(across).max() <= 1e-3 * tol:
                break
            slope = (f.tangents.reshape(-1, 2, 2) * e).sum(axis=2)
            slope = np.where(np.abs(slope) > 1e-3, slope, np.copysign(1e-3, slope))
            arc = arc - np.clip(across / slope, -abs(delta) - tol, abs(delta) + tol)
        points = f.points.reshape(-1, 2, 2)
        normals = f.normals.reshape(-1, 2, 2)
        miss = np.abs(across).max(axis=1) > tol
        line = points[:, 1] - points[:, 0]
        line /= np.maximum(np.linalg.norm(line, axis=1), 1e-300)[:, None]
        cos = np.stack([(normals[:, 0] * line).sum(axis=1),
                        -(normals[:, 1] * line).sum(axis=1)], axis=1)
        theta = np.arccos(np.clip(cos, -1.0, 1.0)).max(axis=1)
        m = quality_of(theta, alpha)
        worst = np.minimum(worst, np.where(miss, -np.inf, m))
    return worst


def _merge(a, b):
    """Two batches of the same problem as one."""
    return type(a)(**{k: (getattr(a, k) if k == "constraint_names" else
                          np.concatenate([getattr(a, k), getattr(b, k)]))
                      for k in a.__dataclass_fields__})


def _finite(v):
    return float(v) if np.isfinite(v) else None


def contact_samples(contour, tol: float) -> np.ndarray:
    """The boundary a gripper's fit is checked on: the input outline (or, for an exact
    shape, the contour) sampled at most ``tol / 2`` apart (:func:`boundary_samples`).

    Returns
    -------
    ndarray of shape (M, 2)
    """
    pts = contour.outline.points if contour.outline is not None else None
    if pts is None:
        n = int(min(20000, max(1024, np.ceil(contour.length / (0.5 * tol)))))
        pts = contour.sample(n)
    return boundary_samples(pts, 0.5 * tol)


def _assess(contour, gripper, mu, s, theta, input_theta, samples, tol):
    """Execution arrays of pairs ``s (B, 2)``."""
    f = contour.evaluate(s.reshape(-1))
    points = f.points.reshape(-1, 2, 2)
    normals = f.normals.reshape(-1, 2, 2)
    fits, intrusion, length = finger_fit(gripper, samples, points, normals, tol=tol,
                                         alpha=float(np.arctan(mu)))
    opening = np.linalg.norm(points[:, 1] - points[:, 0], axis=1)
    dist = axis_distance(points, contour.centroid)
    worst = np.maximum(np.max(theta, axis=1), np.max(input_theta, axis=1))
    lift = lift_force(dist, length, worst, mu)
    # the curvature over each contact's patch (the fit's, at five points across it)
    offsets = np.linspace(-0.5, 0.5, 5)
    arc = s[..., None] + length.reshape(s.shape)[..., None] * offsets
    kappa = contour.evaluate(arc.reshape(-1)).curvature.reshape(arc.shape).mean(axis=-1)
    stable = squeeze_stable(kappa, opening)
    robust = offset_quality(contour, s, width=gripper.width, alpha=float(np.arctan(mu)),
                            tol=tol)
    return points, fits, intrusion, length, opening, dist, lift, stable, robust


def _execution(gripper, rank, scale, points, fits, intrusion, length, opening, dist, lift,
               stable, robust, k, ok):
    return Execution(gripper=gripper, opening=float(gripper.pregrasp_opening(opening[k])),
                     stable=bool(stable[k]), offset_quality=float(robust[k]),
                     rectangle=gripper.rectangle(points[k, 0], points[k, 1]),
                     fits=fits[k].copy(), intrusion=intrusion[k].copy(),
                     contact_length=length[k].copy(), axis_distance=float(dist[k]),
                     lift_force=float(lift[k]), executable=bool(ok), rank=rank, scale=scale)


def grasp_for_gripper(contour, *, mu: float, gripper: Gripper, rank: str = "lift",
                      starts=None, law=None, target_quality: float = DEFAULT_TARGET_QUALITY,
                      max_iter: int | None = None, constraints=None, **constraint_options):
    """The grasp a gripper can execute, ranked by ``rank`` (module docstring).

    Parameters
    ----------
    contour : Contour
    mu : float
    gripper : Gripper
    rank : {"lift", "quality"}
    starts : int or array_like of shape (B, 2), optional
        As in :func:`~fcgrasp.synthesis.synthesize`; default: its default search.
    law, target_quality, max_iter, constraints, **constraint_options
        As in :func:`~fcgrasp.synthesis.synthesize` (``max_opening`` is the gripper's).

    Returns
    -------
    Grasp
        With ``execution`` (:class:`Execution`). When no grasp of the search is
        executable, the best grasp without the gripper, ``force_closure=False``,
        ``status="violated"`` and ``violated`` naming what blocks: ``max_opening``
        (the gripper's opening), ``pad_fit`` or ``fingertip_fit``.
    """
    t0 = time.perf_counter()
    checks.instance(contour, "contour", Contour)
    checks.instance(gripper, "gripper", Gripper)
    checks.one_of(rank, "rank", RANKS, what="ranking")
    if "max_opening" in constraint_options and constraint_options["max_opening"] is not None:
        raise ValueError("max_opening: the gripper's max_opening applies; give one or the other")
    cons = build_constraints(constraints=constraints, **constraint_options)
    if gripper.contact_opening is not None:
        cons.append(MaxOpening(gripper.contact_opening))
    problem = Problem.build(mu=mu, law=law, target_quality=target_quality, max_iter=max_iter,
                            constraints=cons)
    if starts is None:
        fractions = [spread_starts(SEEDED_SPREAD), shape_seeds(contour, problem)]
        if rank == "lift":
            fractions.append(centroid_chords(contour, np.arange(CHORD_SEEDS) * np.pi
                                             / CHORD_SEEDS))
        fractions = np.vstack(fractions)
    else:
        fractions = start_fractions(None, starts)
    run = problem.refined(REFINE_THETA * problem.alpha)
    batch = _batch(contour, run, fractions * contour.length)
    refined = np.ones(fractions.shape[0], dtype=bool)
    if rank == "lift" and batch.force_closure.any():
        # each grasp's direction again, through the centroid, run only to CHORD_TARGET (not
        # refined: on near-parallel faces refining slides the pair off the centroid)
        pts = contour.point(batch.s[batch.force_closure].reshape(-1)).reshape(-1, 2, 2)
        chord = pts[:, 1] - pts[:, 0]
        phi = np.unique(np.round(np.mod(np.arctan2(chord[:, 1], chord[:, 0]), np.pi), 3))
        more = centroid_chords(contour, phi)
        if more.shape[0]:
            fractions = np.vstack([fractions, more])
            loose = Problem.build(mu=mu, law=law, target_quality=CHORD_TARGET,
                                  max_iter=max_iter, constraints=cons)
            batch = _merge(batch, _batch(contour, loose, more * contour.length))
            refined = np.concatenate([refined, np.zeros(more.shape[0], dtype=bool)])
    tol = contact_tolerance(contour)
    good = np.nonzero(batch.force_closure)[0]
    common = dict(mu=mu, law=law, target_quality=target_quality, max_iter=max_iter)
    fit_name = "pad_fit" if gripper.kind == PARALLEL_JAW else "fingertip_fit"
    if good.size:
        check = check_on_input(contour, batch.s[good], alpha=problem.alpha,
                               theta=batch.theta[good])
        good, input_theta = good[check.holds], check.theta[check.holds]
    if good.size:
        samples = contact_samples(contour, tol)
        arrays = _assess(contour, gripper, problem.mu, batch.s[good], batch.theta[good],
                         input_theta, samples, tol)
        points, fits, intrusion, length, opening, dist, lift, stable, robust = arrays
        ok = fits.all(axis=1)
        if ok.any():
            idx = np.nonzero(ok)[0]
            if rank == "lift":
                # stable squeezes first, then those force closure wherever the pads land,
                # then those the gripper's grip force lifts, then the smaller pre-grasp
                # opening, then the smaller lift force
                if stable[idx].any():
                    idx = idx[stable[idx]]
                if (robust[idx] >= 0).any():
                    idx = idx[robust[idx] >= 0]
                held = idx[lift[idx] <= gripper.grip_force]
                # openings closer than the contact tolerance are the same opening
                width = np.floor(opening[held] / tol)
                k = int(held[np.lexsort((lift[held], width))[0]] if held.size
                        else idx[np.argmin(lift[idx])])
            else:
                q = batch.quality[good[idx]]
                tied = idx[q >= q.max() - 1e-6]
                k = int(tied[np.argmin(opening[tied])])
            run_kw = dict(common) if refined[good[k]] else {**common,
                                                              "target_quality": CHORD_TARGET}
            g = synthesize(contour, start=batch.start[good[k]] / contour.length,
                           refine=bool(refined[good[k]]), constraints=cons, **run_kw)
            ex = _execution(gripper, rank, contour.scale, *arrays, k, True)
            return replace(g, execution=ex, n_starts=int(fractions.shape[0]),
                           total_iterations=int(batch.iterations.sum() + g.iterations),
                           elapsed_s=time.perf_counter() - t0)
        blocked = (fit_name,)
        why = (f"none of the {good.size} force-closure grasps within the gripper's opening "
               f"fits its {'pads' if gripper.kind == PARALLEL_JAW else 'fingertips'} "
               f"(the object stands up to {intrusion.max(axis=1).min():.3g} into the "
               f"{'jaw' if gripper.kind == PARALLEL_JAW else 'fingertip'})")
    else:
        blocked = ("max_opening",)
        why = (f"no force-closure grasp holds within the gripper's contact opening "
               f"{gripper.contact_opening:.4g} (max_opening - 2 clearance)"
               if gripper.contact_opening is not None else "no force-closure grasp")
    # the best grasp without the gripper, from the caller's starts when given
    free = synthesize(contour, starts=starts, constraints=build_constraints(
        constraints=constraints, **constraint_options), **common)
    f = contour.evaluate(free.s)
    fits, intrusion, length = finger_fit(gripper, contact_samples(contour, tol), f.points[None],
                                         f.normals[None], tol=tol, alpha=problem.alpha)
    theta = np.maximum(free.theta, free.input_theta if free.input_theta is not None
                       else free.theta)
    dist = axis_distance(f.points[None], contour.centroid)
    lift = lift_force(dist, length, theta.max()[None], problem.mu)
    kappa = contour.evaluate(free.s).curvature[None]
    stable = squeeze_stable(kappa, np.array([free.opening]))
    robust = offset_quality(contour, free.s[None], width=gripper.width, alpha=problem.alpha,
                            tol=tol)
    ex = _execution(gripper, rank, contour.scale, f.points[None], fits, intrusion, length,
                    np.array([free.opening]), dist, lift, stable, robust, 0, False)
    if not free.force_closure and blocked == ("max_opening",):
        blocked = free.violated or ()
        status, reason = free.status, free.reason
    else:
        status, reason = "violated", f"{why}; the best grasp without the gripper is reported"
    return replace(free, execution=ex, force_closure=False, status=status, reason=reason,
                   violated=tuple(blocked), elapsed_s=time.perf_counter() - t0)
