"""What a run of the ``n``-finger law solves: fingers, cone, law, stopping rule, constraints.

The constraints of Section V carry over where they mean something for ``n`` contacts:
``MaxOpening`` bounds the hand's span (the largest distance between two contacts),
``MinOpening`` the spacing (the smallest distance between two contacts), and ``AvoidArc``
keeps every contact out of its arc. They are hard: the law never takes a step that breaks
one, so a run from a feasible start stays feasible. The soft preferences of the pair
(``NearCenter``, ``LowCurvature``) rank pairs by their midpoint and have no ``n``-finger
form here. Contacts closer than ``MIN_OPENING R`` have collapsed, whatever the constraints:
never a grasp. :meth:`FingerProblem.kernel` gives the compiled kernels'
:data:`fcgrasp._kernels.multi.MultiProblem`. Conventions: ``docs/conventions.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import checks
from .._kernels.multi import (AVOID_BIT, GRADIENT, LM, MAX_SPAN_BIT, MIN_SPACING_BIT,
                              MultiProblem)
from .constraints import AvoidArc, MaxOpening, MinOpening, build_constraints
from .errors import friction_half_angle
from .problem import MIN_OPENING
from .wrenches import MAX_FINGERS

__all__ = ["FingerProblem", "FINGER_LAWS", "TEMPERATURES", "COARSE_TEMPERATURES",
           "FINE_TEMPERATURES", "COARSE_SLOW", "COARSE_MAX_ITER", "SEARCH_COARSE_MAX_ITER",
           "DEFAULT_FINGER_MAX_ITER"]

#: The laws of the ``n``-finger loop (:func:`fcgrasp._kernels.multi.run_fingers`).
FINGER_LAWS = {"lm": LM, "gradient": GRADIENT}
#: Temperatures of the soft-min (Q2), one stage each: broad first (a smooth climb), then
#: close to the exact quality (its value at the end differs from epsilon by < T log 20).
TEMPERATURES = (0.03, 0.01, 0.003, 0.001, 0.0003)
#: A synthesis runs in two phases: the start through the coarse stages (a stage ends at a
#: relative decrease of ``V`` below ``COARSE_SLOW``, the phase after ``COARSE_MAX_ITER``
#: iterations), then on through the fine stages to the top of its basin (:data:`SLOW`). A
#: search of many starts takes every start through the coarse stages for at most
#: ``SEARCH_COARSE_MAX_ITER`` iterations, then the best few to the top by the exact
#: end-game of :mod:`fcgrasp._kernels.polish` instead of the fine stages.
COARSE_TEMPERATURES = TEMPERATURES[:1]
FINE_TEMPERATURES = TEMPERATURES[1:]
COARSE_SLOW = 1e-4
COARSE_MAX_ITER = 30
SEARCH_COARSE_MAX_ITER = 8
#: Iteration cap of a run, over all stages.
DEFAULT_FINGER_MAX_ITER = 2000
#: LM damping: start, floor, ceiling (dimensionless); the gradient law's ``eta``; the largest
#: step and the stall step (times ``R``).
NU0, NU_MIN, NU_MAX = 1.0, 1e-9, 1e9
ETA = 0.5
MAX_STEP = 0.3
STALL = 1e-12
#: An accepted step lowering ``V`` by less than this fraction ends a temperature's stage.
SLOW = 1e-6


@dataclass(frozen=True)
class FingerProblem:
    """An ``n``-finger control problem.

    Attributes
    ----------
    fingers : int
    mu, alpha : float
        Friction coefficient and ``atan(mu)`` (radians).
    law : str
        ``"lm"`` or ``"gradient"``.
    max_iter : int
    target : float
        A run stops once ``epsilon >= target`` (``inf``: at the top of its basin).
    constraints : tuple of Constraint
        ``MaxOpening`` (span), ``MinOpening`` (spacing), ``AvoidArc``.
    """

    fingers: int
    mu: float
    alpha: float
    law: str
    max_iter: int
    target: float
    constraints: tuple

    @classmethod
    def build(cls, *, fingers, mu, law=None, max_iter=None, target=None,
              constraints=()) -> "FingerProblem":
        """Validate the options and build the problem (``constraints`` as
        :func:`fcgrasp.closure.constraints.build_constraints` takes them)."""
        n = checks.integer(fingers, "fingers", low=2, high=MAX_FINGERS)
        alpha = friction_half_angle(mu)
        law = "lm" if law is None else checks.one_of(law, "law", FINGER_LAWS, what="law")
        max_iter = DEFAULT_FINGER_MAX_ITER if max_iter is None else checks.integer(
            max_iter, "max_iter", low=1)
        target = math.inf if target is None else checks.positive(target, "target_epsilon")
        cons = build_constraints(constraints=list(constraints))
        for c in cons:
            if not isinstance(c, (MaxOpening, MinOpening, AvoidArc)):
                raise ValueError(f"constraints: {c.name} ranks contact pairs and has no "
                                 f"form for {n} fingers; use max_opening, min_opening, avoid")
        return cls(fingers=n, mu=float(mu), alpha=alpha, law=law, max_iter=max_iter,
                   target=target, constraints=tuple(cons))

    @property
    def min_spacing(self) -> float:
        """float: the smallest distance allowed between two contacts (0 for none)."""
        return max([c.d_min for c in self.constraints if isinstance(c, MinOpening)],
                   default=0.0)

    @property
    def max_span(self) -> float:
        """float: the largest distance allowed between two contacts (``inf`` for none)."""
        return min([c.d_max for c in self.constraints if isinstance(c, MaxOpening)],
                   default=math.inf)

    @property
    def arcs(self) -> tuple:
        """tuple of AvoidArc: the avoided arcs, in the order of the mask's bits."""
        return tuple(c for c in self.constraints if isinstance(c, AvoidArc))

    def min_distance(self, contour) -> float:
        """float: the distance below which two contacts on ``contour`` have collapsed."""
        return MIN_OPENING * contour.scale

    def violated_names(self, mask: int) -> tuple:
        """The constraint names of the bits of a violation mask (collapse is not one)."""
        mask = int(mask)
        out = []
        if mask & MIN_SPACING_BIT:
            out.append("min_opening")
        if mask & MAX_SPAN_BIT:
            out.append("max_opening")
        if any(mask >> (AVOID_BIT + j) & 1 for j in range(len(self.arcs))):
            out.append("avoid")
        return tuple(out)

    def arc_array(self, contour) -> np.ndarray:
        """ndarray of shape (k, 2): the avoided arcs' start and span in arc length."""
        L = contour.length
        return np.array([[c.start * L, c.span * L] for c in self.arcs]).reshape(-1, 2)

    def kernel(self, contour, *, temps=TEMPERATURES, max_iter: int | None = None,
               slow: float = SLOW) -> tuple:
        """The kernels' :data:`fcgrasp._kernels.multi.MultiProblem` as a plain tuple."""
        return tuple(MultiProblem(
            FINGER_LAWS[self.law], ETA, NU0, NU_MIN, NU_MAX, MAX_STEP,
            np.ascontiguousarray(temps, dtype=float), float(self.alpha), float(MIN_OPENING),
            STALL, float(self.min_spacing), float(self.max_span), self.arc_array(contour),
            float(self.target), float(slow), int(self.max_iter if max_iter is None else max_iter)))

    def capacity_reason(self, contour) -> str | None:
        """Why ``fingers`` contacts cannot be held apart on ``contour``, or ``None``.

        ``n`` contacts pairwise at least ``d`` apart need ``n`` arcs of length ``>= d``
        between them (a chord is never longer than its arc): ``n d <= L``.
        """
        d = max(self.min_spacing, self.min_distance(contour))
        if self.fingers * d > contour.length:
            return (f"{self.fingers} fingers cannot be held {d:g} apart on a contour of "
                    f"perimeter {contour.length:g}")
        return None

    def constraint_reports(self, contour, points: np.ndarray, s: np.ndarray) -> tuple:
        """``name``, ``value``, ``limit``, ``holds`` per constraint at contacts ``points``."""
        n = points.shape[0]
        d = [float(np.hypot(*(points[i] - points[j]))) for i in range(n)
             for j in range(i + 1, n)]
        out = []
        for c in self.constraints:
            if isinstance(c, MaxOpening):
                out.append({"name": c.name, "value": max(d), "limit": float(c.d_max),
                            "holds": max(d) <= c.d_max})
            elif isinstance(c, MinOpening):
                out.append({"name": c.name, "value": min(d), "limit": float(c.d_min),
                            "holds": min(d) >= c.d_min})
            else:
                f = np.mod(np.asarray(s) / contour.length, 1.0)
                out.append({"name": c.name, "value": [float(v) for v in f],
                            "limit": [float(c.start), float(c.end)],
                            "holds": bool(not c.inside(f).any())})
        return tuple(out)
