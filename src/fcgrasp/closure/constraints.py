"""Unilateral constraints on a contact pair (Section V).

A constraint is a small object: an error ``e_c`` with its Lyapunov function
``V_c = e_c**2 / 2`` (or a sum of such squares), the gradient of ``V_c`` with
respect to ``(s1, s2)``, and an on/off value ``kappa_c`` with hysteresis: it
switches on when the constraint is *violated* and off only when it is
*released* (its error driven back to its goal), as eq. (12) does for the
finger opening. The control law of eq. (19)-(21)
(:func:`fcgrasp._kernels.law.run_pair`) sums the terms of the active
constraints with gains ordered by priority (eq. (20)) and switches the
force-closure term off while any constraint is on (eq. (21)); it never needs
to know which constraints exist.

Every error is made dimensionless with the contour's scale ``R = L / 2 pi``
(a squared length is divided by ``R**2``, a length by ``R``, a curvature
multiplied by ``R``), so that gains and tolerances are scale-free.

Built in:

``MaxOpening(d_max, goal=d_max / 2)``
    eq. (10)-(14): ``c = |p1 - p2| < d_max``; ``e_d = (c**2 - goal**2) / (2 R**2)``,
    on when ``c >= d_max`` until ``e_d <= 0``; ``de_d/ds = D / R**2`` with
    ``D = [(p1 - p2).tau1, -(p1 - p2).tau2]`` (eq. (14)).
``MinOpening(d_min, goal=1.5 d_min)``
    fingertips need room: ``c > d_min``; ``e = (goal**2 - c**2) / (2 R**2)``,
    on when ``c <= d_min`` until ``c >= goal / 1.005``.
``AvoidArc(start, end, margin=0.01)``
    no contact inside the arc ``[start, end)`` of perimeter fractions (which may
    wrap through 0); for each contact inside the arc widened by ``margin``,
    ``e_i`` = its arc-length distance to the nearer end of the widened arc
    over ``R``; on when a contact is inside ``[start, end)``, off when both are
    at least half the margin outside it.
``NearCenter(max_distance=None)``
    the midpoint of the contacts near the area centroid ``g``:
    ``e = |(p1 + p2)/2 - g| / R``. With ``max_distance`` it is a hard
    constraint (on at ``|.| >= max_distance`` until ``<= max_distance / 2``);
    without, a soft preference that only ranks grasps.
``LowCurvature(max_curvature=None)``
    flat spots are more stable: ``V = R**2 (kappa1**2 + kappa2**2) / 2``. With
    ``max_curvature`` a hard constraint (on at ``max |kappa| >= max_curvature``
    until ``<= max_curvature / 2``); without, a soft preference.

Adding a constraint: a dataclass with ``kind``, ``kernel_params`` and
``report``, and one branch in :func:`fcgrasp._kernels.constraints.constraint_terms`;
the law is untouched. Conventions: ``docs/conventions.md``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import checks
from .._kernels.constraints import (AVOID_ARC, LOW_CURVATURE, MAX_OPENING, MIN_OPENING,
                                    NEAR_CENTER, NPARAM, terms_batch, violations)

__all__ = ["Constraint", "MaxOpening", "MinOpening", "AvoidArc", "NearCenter", "LowCurvature",
           "constraint_terms", "check_priorities", "build_constraints", "kernel_arrays",
           "violated", "FC_GAIN", "GAIN_NAMES", "CONTOUR_FREE"]

#: Kinds whose kernel parameters do not depend on the contour (the others -- avoided
#: arcs in fractions of L, the centroid -- are rebuilt for each new contour).
CONTOUR_FREE = (MAX_OPENING, MIN_OPENING, LOW_CURVATURE)
#: Names of the built-in constraints.
GAIN_NAMES = ("max_opening", "min_opening", "avoid", "center", "flat")
#: The force-closure gain of eq. (19)-(20), the unit of the constraint gains.
FC_GAIN = 1.0
#: A driven error approaches its goal only asymptotically, so "until e <= 0" of
#: eq. (12) is read as "until within 0.5 % of the goal" for the openings (and
#: within half the margin of the arc's end for ``AvoidArc``): ``RELEASE`` of
#: :mod:`fcgrasp._kernels.constraints`, where the constraints are compiled.


def _check_gain(gain, name):
    g = checks.positive(gain, f"{name} gain")
    if g <= FC_GAIN:
        raise ValueError(f"{name} gain: {g:g} breaks the priority order of eq. (20); a "
                         f"constraint gain must exceed the force-closure gain {FC_GAIN:g}")
    return g


class Constraint:
    """Base of the constraints: see the module docstring.

    Subclasses define ``name``, ``kind``, ``gain`` (a multiple of the
    force-closure gain, > 1), ``hard`` and ``kernel_params(contour)``.
    """

    name = "constraint"
    kind = -1

    @property
    def hard(self) -> bool:
        return True

    def kernel_params(self, contour) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    def report(self, contour, s) -> dict:
        """``name``, ``value``, ``limit`` and ``holds`` at a contact pair (JSON-ready)."""
        raise NotImplementedError  # pragma: no cover - abstract


@dataclass(frozen=True)
class MaxOpening(Constraint):
    """Maximal finger opening ``d_max``, eq. (10)-(14).

    Parameters
    ----------
    d_max : float
        Largest opening ``|p1 - p2|`` of the hand.
    goal : float, optional
        The opening ``d`` of eq. (11) the constraint drives to; default ``d_max / 2``.
    gain : float
        ``lambda_d / lambda_theta`` (eq. (18), (20)); must exceed 1.
    """

    d_max: float
    goal: float | None = None
    gain: float = 4.0
    name = "max_opening"
    kind = MAX_OPENING

    def __post_init__(self):
        checks.positive(self.d_max, "max_opening")
        if self.goal is not None:
            g = checks.positive(self.goal, "opening goal")
            if g >= self.d_max:
                raise ValueError(f"opening goal: expected a value below d_max = {self.d_max:g}, "
                                 f"got {g:g}")
        _check_gain(self.gain, self.name)

    @property
    def target(self) -> float:
        return 0.5 * self.d_max if self.goal is None else float(self.goal)

    def kernel_params(self, contour):
        return np.array([self.d_max, self.target, 0.0, 0.0])

    def report(self, contour, s):
        c = float(np.linalg.norm(np.subtract(*contour.point(s))))
        return {"name": self.name, "value": c, "limit": float(self.d_max), "holds": c < self.d_max}


@dataclass(frozen=True)
class MinOpening(Constraint):
    """Minimal finger opening ``d_min``: fingertips need room.

    Parameters
    ----------
    d_min : float
    goal : float, optional
        Opening the constraint drives to once on; default ``1.5 d_min``.
    gain : float
        Must exceed 1.
    """

    d_min: float
    goal: float | None = None
    gain: float = 3.0
    name = "min_opening"
    kind = MIN_OPENING

    def __post_init__(self):
        checks.positive(self.d_min, "min_opening")
        if self.goal is not None and checks.positive(self.goal, "min opening goal") <= self.d_min:
            raise ValueError(f"min opening goal: expected a value above d_min = {self.d_min:g}, "
                             f"got {self.goal:g}")
        _check_gain(self.gain, self.name)

    @property
    def target(self) -> float:
        return 1.5 * self.d_min if self.goal is None else float(self.goal)

    def kernel_params(self, contour):
        return np.array([self.d_min, self.target, 0.0, 0.0])

    def report(self, contour, s):
        c = float(np.linalg.norm(np.subtract(*contour.point(s))))
        return {"name": self.name, "value": c, "limit": float(self.d_min), "holds": c > self.d_min}


@dataclass(frozen=True)
class AvoidArc(Constraint):
    """Keep both contacts out of the arc ``[start, end)`` (perimeter fractions).

    Parameters
    ----------
    start, end : float
        Fractions of the perimeter in ``[0, 1)``; ``end < start`` wraps through 0.
    margin : float
        Fraction of the perimeter a contact is pushed past the arc's ends.
    gain : float
        Must exceed 1.
    """

    start: float
    end: float
    margin: float = 0.01
    gain: float = 3.5
    name = "avoid"
    kind = AVOID_ARC

    def __post_init__(self):
        checks.fraction(self.start, "avoid start")
        checks.fraction(self.end, "avoid end")
        if self.start == self.end:
            raise ValueError(f"avoid: the arc {self.start:g}:{self.end:g} is empty")
        if not (0.0 < self.margin < 0.25):
            raise ValueError(f"avoid margin: expected a fraction in (0, 0.25), got {self.margin!r}")
        if self.span + 2 * self.margin >= 1.0:
            raise ValueError(f"avoid: the arc {self.start:g}:{self.end:g} (with its margin) "
                             "covers the whole contour")
        _check_gain(self.gain, self.name)

    @property
    def span(self) -> float:
        """float: length of the arc as a fraction of the perimeter."""
        return (self.end - self.start) % 1.0

    def kernel_params(self, contour):
        L = contour.length
        return np.array([self.start * L, self.span * L, self.margin * L, 0.0])

    def inside(self, fraction) -> np.ndarray:
        return np.mod(np.asarray(fraction) - self.start, 1.0) < self.span

    def report(self, contour, s):
        f = np.mod(np.asarray(s, dtype=float) / contour.length, 1.0)
        inside = self.inside(f)
        return {"name": self.name, "value": [float(v) for v in f],
                "limit": [float(self.start), float(self.end)], "holds": bool(not inside.any())}


@dataclass(frozen=True)
class NearCenter(Constraint):
    """Contacts whose midpoint is near the area centroid (centre of mass).

    Parameters
    ----------
    max_distance : float, optional
        Hard limit on ``|(p1 + p2)/2 - centroid|``; without it a soft preference.
    gain : float
        Must exceed 1 (used when hard).
    """

    max_distance: float | None = None
    gain: float = 2.0
    name = "center"
    kind = NEAR_CENTER

    def __post_init__(self):
        if self.max_distance is not None:
            checks.positive(self.max_distance, "center max_distance")
        _check_gain(self.gain, self.name)

    @property
    def hard(self) -> bool:
        return self.max_distance is not None

    def kernel_params(self, contour):
        g = contour.centroid
        return np.array([g[0], g[1], -1.0 if self.max_distance is None else self.max_distance,
                         0.0])

    def report(self, contour, s):
        mid = contour.point(s).mean(axis=0)
        v = float(np.linalg.norm(mid - contour.centroid))
        lim = None if self.max_distance is None else float(self.max_distance)
        return {"name": self.name, "value": v, "limit": lim,
                "holds": True if lim is None else v < lim}


@dataclass(frozen=True)
class LowCurvature(Constraint):
    """Contacts on flat spots: small ``|kappa|`` at both contacts.

    Parameters
    ----------
    max_curvature : float, optional
        Hard limit on ``max(|kappa1|, |kappa2|)`` (1 / length); without it a
        soft preference.
    gain : float
        Must exceed 1 (used when hard).
    """

    max_curvature: float | None = None
    gain: float = 2.0
    name = "flat"
    kind = LOW_CURVATURE

    def __post_init__(self):
        if self.max_curvature is not None:
            checks.positive(self.max_curvature, "max_curvature")
        _check_gain(self.gain, self.name)

    @property
    def hard(self) -> bool:
        return self.max_curvature is not None

    def kernel_params(self, contour):
        return np.array([-1.0 if self.max_curvature is None else self.max_curvature, 0.0, 0.0,
                         0.0])

    def report(self, contour, s):
        v = float(np.max(np.abs(contour.curvature(s))))
        lim = None if self.max_curvature is None else float(self.max_curvature)
        return {"name": self.name, "value": v, "limit": lim,
                "holds": True if lim is None else v < lim}


def check_priorities(constraints) -> None:
    """Validate a list of constraints: types, gains (eq. (20)) and compatibility.

    Raises
    ------
    ValueError
        For a non-constraint, a gain at or below the force-closure gain, more
        than one opening limit of a kind, or a minimal opening not below the
        maximal one.
    """
    maxo = [c for c in constraints if isinstance(c, MaxOpening)]
    mino = [c for c in constraints if isinstance(c, MinOpening)]
    for c in constraints:
        if not isinstance(c, Constraint):
            raise ValueError(f"constraints: expected constraint objects, got {type(c).__name__}")
        _check_gain(c.gain, c.name)
    if len(maxo) > 1 or len(mino) > 1:
        raise ValueError("constraints: give at most one max_opening and one min_opening")
    if maxo and mino:
        if mino[0].d_min >= maxo[0].d_max:
            raise ValueError(f"min_opening: {mino[0].d_min:g} must be below max_opening "
                             f"{maxo[0].d_max:g}")
        if mino[0].target >= maxo[0].d_max or maxo[0].target <= mino[0].d_min:
            raise ValueError("opening goal: the goals of min_opening and max_opening must lie "
                             f"between {mino[0].d_min:g} and {maxo[0].d_max:g}")


def kernel_arrays(constraints, contour):
    """Kind codes ``(k,)``, parameters ``(k, 4)`` and gains ``(k,)`` of the hard constraints."""
    hard = [c for c in constraints if c.hard]
    kinds = np.array([c.kind for c in hard], dtype=np.int64)
    params = np.zeros((len(hard), NPARAM))
    for i, c in enumerate(hard):
        params[i] = c.kernel_params(contour)
    gains = np.array([c.gain for c in hard], dtype=float)
    return kinds, params, gains


def constraint_terms(contour, constraint, s):
    """Evaluate a constraint at contact pairs.

    Parameters
    ----------
    contour : Contour
    constraint : Constraint
    s : array_like of shape (..., 2)

    Returns
    -------
    V : ndarray of shape (...)
        The constraint's Lyapunov function (dimensionless).
    grad : ndarray of shape (..., 2)
        ``dV/d(s1, s2)``.
    violated : ndarray of bool, shape (...)
        Where the constraint switches on (``kappa = 1``).
    released : ndarray of bool, shape (...)
        Where it switches off again.
    """
    arr = np.asarray(s, dtype=float)
    if arr.ndim == 0 or arr.shape[-1] != 2:
        raise ValueError(f"s: wrong shape {arr.shape}, expected (..., 2)")
    shape = arr.shape[:-1]
    out = terms_batch(constraint.kind, constraint.kernel_params(contour),
                      np.ascontiguousarray(arr.reshape(-1, 2)), contour.curve)
    return (out[:, 0].reshape(shape), out[:, 1:3].reshape(shape + (2,)),
            out[:, 3].astype(bool).reshape(shape), out[:, 4].astype(bool).reshape(shape))


def violated(constraints, contour, s) -> np.ndarray:
    """Which hard constraints each pair violates.

    Parameters
    ----------
    constraints : sequence of Constraint
        Soft ones are ignored.
    contour : Contour
    s : ndarray of shape (B, 2)

    Returns
    -------
    ndarray of bool, shape (B, k)
        Column ``i``: the ``i``-th hard constraint.
    """
    kinds, params, _ = kernel_arrays(constraints, contour)
    return violations(np.ascontiguousarray(s, dtype=float), contour.curve, kinds, params)


def build_constraints(*, constraints=None, max_opening=None, opening_goal=None,
                      min_opening=None, prefer_center=False, prefer_flat=False, avoid=None):
    """The list of constraints from :func:`fcgrasp.synthesize`'s keyword arguments.

    Returns
    -------
    list of Constraint
        Validated by :func:`check_priorities`.
    """
    if constraints is None:
        constraints = []
    elif isinstance(constraints, Constraint) or not isinstance(constraints, (list, tuple)):
        raise ValueError(f"constraints: expected a list of constraint objects, got "
                         f"{type(constraints).__name__}")
    out = list(constraints)
    if opening_goal is not None and max_opening is None:
        raise ValueError("opening_goal: needs max_opening")
    if max_opening is not None:
        out.append(MaxOpening(max_opening, goal=opening_goal))
    if min_opening is not None:
        out.append(MinOpening(min_opening))
    if avoid is not None and not isinstance(avoid, (list, tuple)):
        raise ValueError(f"avoid: expected a list of (start, end) fractions, got "
                         f"{type(avoid).__name__}")
    for item in avoid or []:
        try:
            f0, f1 = item
        except (TypeError, ValueError):
            raise ValueError(f"avoid: expected (start, end) fractions, got {item!r}") from None
        out.append(AvoidArc(f0, f1))
    if prefer_center:
        out.append(NearCenter())
    if prefer_flat:
        out.append(LowCurvature())
    check_priorities(out)
    return out
