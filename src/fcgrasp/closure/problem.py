"""What a control run solves: one description for synthesis, batches, tracking and brute force.

A :class:`Problem` holds the friction cone, the law, when to stop (target
quality, iteration cap, stall step), the minimal opening below which the
fingers have collapsed, and the constraints (hard and soft). It is built once
from the user's options, validated there, and turned into the compiled
kernels' :class:`fcgrasp._kernels.law.Problem` for a contour by
:meth:`Problem.kernel`. Lengths are multiples of the contour's scale
``R = L / 2 pi``, so one problem serves any contour, at any scale.
Conventions: ``docs/conventions.md``.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, replace

import numpy as np

from .. import checks
from .._kernels.law import Problem as KernelProblem
from .constraints import LowCurvature, MaxOpening, MinOpening, build_constraints, kernel_arrays
from .errors import friction_half_angle, quality_of
from .laws import get_law

__all__ = ["Problem", "MIN_OPENING", "STALL_STEP", "DEFAULT_TARGET_QUALITY", "MAX_ITER_LIMIT"]

#: Stop a run once its quality ``m`` reaches this value.
DEFAULT_TARGET_QUALITY = 0.99
#: Contacts closer than this (times ``R``) have collapsed together.
MIN_OPENING = 1e-3
#: The largest iteration cap: a run records its trajectory, 40 bytes an iteration.
MAX_ITER_LIMIT = 1_000_000
#: Steps shorter than this (times ``R``) mean no more progress.
STALL_STEP = {"lm": 1e-12, "gradient": 1e-9, "tanh": 1e-9}


@functools.lru_cache(maxsize=64)
def _law_terms(law) -> tuple:
    """A law's kernel terms, built once per law (laws are frozen and hashable)."""
    code, coef, power = law.kernel_terms()
    # kept writable (the kernels never write): read-only arrays compile to other kernels
    return int(code), np.ascontiguousarray(coef, dtype=float), np.ascontiguousarray(power,
                                                                                    dtype=float)


#: The kernel arrays of no hard constraint (never written).
_NO_CONSTRAINTS = (np.zeros(0, dtype=np.int64), np.zeros((0, 4)), np.zeros(0))
#: Hard constraints whose kernel arrays do not depend on the contour (frozen built-ins).
_CONTOUR_FREE_TYPES = (MaxOpening, MinOpening, LowCurvature)
#: Problems built from plain option values (no constraints), by those values: a call
#: with the same options reuses the problem and its cached kernel tuples.
_BUILT: dict = {}
_BUILT_MAX = 256


@dataclass(frozen=True)
class Problem:
    """A control problem: cone, law, stopping rule and constraints.

    Attributes
    ----------
    mu : float
        Coulomb friction coefficient.
    alpha : float
        ``atan(mu)``, radians.
    law : law instance
        :mod:`fcgrasp.closure.laws`.
    target_quality : float
        A run stops at ``m >= target_quality``.
    max_iter : int
        Iteration cap of a run.
    constraints : tuple of Constraint
        Hard and soft, in the order given.
    target : float
        ``alpha (1 - target_quality)``: the largest error at which a run stops.
    good : float
        Once the error is below this, a step that fails to halve ``V`` also
        stops a run (see :func:`fcgrasp._kernels.law.run_pair`); ``target``
        unless refined.
    """

    mu: float
    alpha: float
    law: object
    target_quality: float
    max_iter: int
    constraints: tuple
    target: float
    good: float

    def __post_init__(self):
        # derived once (the problem is frozen); kept out of the fields
        hard = tuple(c for c in self.constraints if c.hard)
        object.__setattr__(self, "_hard", hard)
        object.__setattr__(self, "_soft", tuple(c for c in self.constraints if not c.hard))
        object.__setattr__(self, "_hard_names", tuple(c.name for c in hard))
        object.__setattr__(self, "_contour_free",
                           all(type(c) in _CONTOUR_FREE_TYPES for c in hard))
        object.__setattr__(self, "_kernels", {})
        object.__setattr__(self, "_refined", {})

    @classmethod
    def build(cls, *, mu, law=None, target_quality=DEFAULT_TARGET_QUALITY, max_iter=None,
              constraints=()) -> "Problem":
        """Validate the options and build the problem.

        Parameters
        ----------
        mu : float
        law : str or law instance, optional
        target_quality : float
            In ``[0, 1)``.
        max_iter : int, optional
            Default: the law's.
        constraints : sequence of Constraint
            Already validated (:func:`fcgrasp.closure.constraints.build_constraints`).
        """
        key = None
        if (not constraints and type(mu) is float and (law is None or type(law) is str)
                and type(target_quality) is float and (max_iter is None or type(max_iter) is int)):
            key = (mu, law, target_quality, max_iter)
            built = _BUILT.get(key)
            if built is not None:
                return built
        alpha = friction_half_angle(mu)
        law = get_law(law)
        tq = checks.in_range(target_quality, "target_quality", 0.0, 1.0)
        max_iter = law.default_max_iter if max_iter is None else checks.integer(
            max_iter, "max_iter", low=1)
        if max_iter > MAX_ITER_LIMIT:
            raise ValueError(f"max_iter: at most {MAX_ITER_LIMIT} iterations (a run records "
                             f"every iteration), got {max_iter}")
        target = alpha * (1.0 - tq)
        problem = cls(mu=float(mu), alpha=alpha, law=law, target_quality=tq, max_iter=max_iter,
                      constraints=tuple(constraints), target=target, good=target)
        if key is not None and len(_BUILT) < _BUILT_MAX:
            _BUILT[key] = problem
        return problem

    @classmethod
    def from_options(cls, *, mu, law=None, target_quality=DEFAULT_TARGET_QUALITY,
                     max_iter=None, **constraint_options) -> "Problem":
        """:meth:`build` with the constraint keywords of :func:`fcgrasp.synthesize`."""
        return cls.build(mu=mu, law=law, target_quality=target_quality, max_iter=max_iter,
                         constraints=build_constraints(**constraint_options))

    @property
    def hard(self) -> tuple:
        """tuple of Constraint: the constraints the grasp must satisfy."""
        return self._hard

    @property
    def soft(self) -> tuple:
        """tuple of Constraint: the preferences that only rank grasps."""
        return self._soft

    @property
    def hard_names(self) -> tuple:
        """tuple of str: names of the hard constraints (the bits of a violation mask)."""
        return self._hard_names

    def unconstrained(self) -> "Problem":
        """The same problem without constraints."""
        return replace(self, constraints=())

    def refined(self, theta: float) -> "Problem":
        """The same problem run on to ``max theta <= theta`` (radians): every run ends at the
        best grasp of its basin (or where the law stalls), so that qualities compare."""
        theta = float(theta)
        out = self._refined.get(theta)
        if out is None:
            out = self._refined[theta] = replace(self, target=theta, good=theta)
        return out

    def min_distance(self, contour) -> float:
        """float: the opening below which contacts on ``contour`` have collapsed."""
        return MIN_OPENING * contour.scale

    def quality(self, theta_max):
        """``m = (alpha - theta_max) / alpha`` (arrays broadcast)."""
        return quality_of(theta_max, self.alpha)

    def kernel(self, contour, *, max_iter: int | None = None) -> tuple:
        """The compiled kernels' problem on ``contour``: the fields of
        :data:`fcgrasp._kernels.law.Problem` as a plain tuple.

        Parameters
        ----------
        contour : Contour
            For the constraints' parameters that depend on it (avoided arcs,
            the centroid); the law's parameters are scaled inside the kernel.
        max_iter : int, optional
            Override the iteration cap (the tracker's budget per frame).

        Notes
        -----
        Without constraints that depend on the contour, the tuple is built once
        per problem and iteration cap (the kernels never write its arrays).
        """
        if self._contour_free:
            out = self._kernels.get(max_iter)
            if out is None:
                out = self._kernel(contour, max_iter)
                if len(self._kernels) < 16:  # a few iteration caps (a tracker's budgets)
                    self._kernels[max_iter] = out
            return out
        return self._kernel(contour, max_iter)

    def _kernel(self, contour, max_iter) -> tuple:
        code, coef, power = _law_terms(self.law)
        ckind, cparam, cgain = (kernel_arrays(self.constraints, contour) if self.hard
                                else _NO_CONSTRAINTS)
        return tuple(KernelProblem(code, coef, power, float(self.target),
                             float(self.good), float(self.alpha), float(MIN_OPENING),
                             float(STALL_STEP[self.law.name]),
                             int(self.max_iter if max_iter is None else max_iter),
                             ckind, cparam, cgain))

    def describe_theta(self, theta_max: float) -> str:
        """``max theta X deg <= alpha Y deg`` (or ``>``), for reasons."""
        fc = theta_max <= self.alpha
        return (f"max theta {math.degrees(theta_max):.2f} deg {'<=' if fc else '>'} alpha "
                f"{math.degrees(self.alpha):.2f} deg")
