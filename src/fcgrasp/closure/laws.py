"""Control laws that move a contact pair along the contour (Section IV).

Every law decreases the Lyapunov function ``V = (theta1**2 + theta2**2) / 2``
of eq. (7). They differ in how far they step along its descent direction:

``GradientLaw`` -- the paper's law (8)-(9) as written
    ``u = -lambda (A1^T e1 + A2^T e2)``, ``s <- s + dt u``. Along the flow,
    ``V_dot = -lambda |grad V|**2 < 0`` away from critical points; the
    sampled law keeps ``V`` decreasing when the step ``eta = lambda dt`` is
    below ``2 / lambda_max(J^T J)`` (about ``2 / (kappa + 1/d)**2``).
    The default gain ``lambda = R**2`` (``R = L / 2 pi``) with ``dt = 0.5``
    makes it scale-free; it is slow on flat faces, where ``grad V`` nearly
    vanishes.

``TanhLaw`` -- the normalised form of eq. (18) without constraints
    ``u = -lambda tanh(R grad V)`` elementwise: each component keeps the sign
    of the gradient, so ``V_dot = -lambda sum |g_i| tanh(R |g_i|) < 0``;
    the speed is bounded by ``lambda``. Measuring the gradient in units of
    ``R`` (the paper leaves the units free) makes it scale-free; default
    ``lambda = R`` with ``dt = 0.05``.

``LevenbergMarquardt`` -- the default
    A damped Gauss-Newton step on the residual ``e = (phi1, phi2)``:
    ``ds = -(J^T J + nu I)^-1 J^T e``, clipped to ``max_step R`` (solved as
    ``-R (K^T K + nu R**2 I)^-1 K^T e`` with the dimensionless ``K = R J``, so
    that no scale of the input under- or overflows). A step is
    accepted only if ``V`` decreases (then ``nu`` shrinks), otherwise it is
    rejected and ``nu`` grows; so ``V`` decreases at every accepted step and
    is a Lyapunov function of the sampled closed loop. Near a grasp it
    converges quadratically: a handful of iterations where the fixed-step
    gradient needs hundreds (``benchmarks/bench_synthesis.py``).

All laws wrap ``s`` modulo ``L`` (eq. (9)), stop at a target quality, on a
stall, on a collapse of the two contacts, or at an iteration cap. The loop
itself is compiled, in :mod:`fcgrasp._kernels.law`; a law here is the frozen
description of its parameters (``kernel_terms``: the kernel's code and its
parameters as ``coef * R**power``; see ``docs/conventions.md``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import checks
from .._kernels.law import (COLLAPSED, CONVERGED, GRADIENT, LM, MAX_ITER, STALLED, STATUS_NAMES,
                            TANH)

__all__ = ["GradientLaw", "TanhLaw", "LevenbergMarquardt", "LAWS", "get_law",
           "CONVERGED", "STALLED", "MAX_ITER", "COLLAPSED", "STATUS_NAMES"]


@dataclass(frozen=True)
class GradientLaw:
    """The paper's gradient law, eq. (8)-(9).

    Parameters
    ----------
    gain : float, optional
        ``lambda`` in length**2 per unit time; default ``R**2``.
    dt : float
        Sampling time ``Delta t``; the step is ``eta = lambda dt``.
    constraint_step : float
        Base step of the tanh-normalised constraint terms (eq. (18)) while a
        constraint is on, as a multiple of ``R`` (times the constraint's gain).
    """

    gain: float | None = None
    dt: float = 0.5
    constraint_step: float = 0.05
    name = "gradient"
    default_max_iter = 2000

    def __post_init__(self):
        if self.gain is not None:
            checks.positive(self.gain, "gain")
        checks.positive(self.dt, "dt")
        checks.positive(self.constraint_step, "constraint_step")

    def kernel_terms(self) -> tuple[int, np.ndarray, np.ndarray]:
        """The kernel's law code and its five parameters as ``coef * R**power``."""
        step, power = (self.dt, 2.0) if self.gain is None else (float(self.gain) * self.dt, 0.0)
        return GRADIENT, np.array([step, 0.0, 0.0, 0.0, self.constraint_step]), \
            np.array([power, 0.0, 0.0, 0.0, 1.0])


@dataclass(frozen=True)
class TanhLaw:
    """The tanh-normalised law of eq. (18) (force-closure term only).

    Parameters
    ----------
    gain : float, optional
        ``lambda`` in length per unit time; default ``R``.
    dt : float
        Sampling time ``Delta t``; a step is at most ``lambda dt``.

    Notes
    -----
    Sampled, a step is kept only if it lowers ``V`` by Armijo's part
    (:data:`fcgrasp._kernels.law.ARMIJO`) of what the gradient promises; otherwise it is
    halved until it does, down to the stall step, so that ``V`` falls at every sampled step
    (the fixed step would otherwise jump back and forth across a kink of ``max theta``).
    The gradient law's steps are kept the same way.
    """

    gain: float | None = None
    dt: float = 0.05
    name = "tanh"
    default_max_iter = 2000

    def __post_init__(self):
        if self.gain is not None:
            checks.positive(self.gain, "gain")
        checks.positive(self.dt, "dt")

    def kernel_terms(self) -> tuple[int, np.ndarray, np.ndarray]:
        """The kernel's law code and its five parameters as ``coef * R**power``."""
        step, power = (self.dt, 1.0) if self.gain is None else (float(self.gain) * self.dt, 0.0)
        return TANH, np.array([step, 1.0, 0.0, 0.0, step]), np.array([power, 1.0, 0.0, 0.0, power])


@dataclass(frozen=True)
class LevenbergMarquardt:
    """Damped Gauss-Newton (Levenberg-Marquardt) descent of ``V`` with backtracking.

    Parameters
    ----------
    damping : float
        Initial damping ``nu R**2`` (dimensionless).
    max_step : float
        Largest step, as a multiple of ``R``.
    constraint_step : float
        Largest step while a constraint is on, as a multiple of ``R``.
    """

    damping: float = 1e-2
    max_step: float = 1.0
    constraint_step: float = 0.5
    name = "lm"
    default_max_iter = 100

    def __post_init__(self):
        checks.positive(self.damping, "damping")
        checks.positive(self.max_step, "max_step")
        checks.positive(self.constraint_step, "constraint_step")

    def kernel_terms(self) -> tuple[int, np.ndarray, np.ndarray]:
        """The kernel's law code and its five parameters as ``coef * R**power``: the
        damping, its floor and ceiling (dimensionless: the kernel solves the normal
        equations of ``R J``), the largest force-closure and constraint steps (length)."""
        return LM, np.array([self.damping, 1e-9, 1e8, self.max_step, self.constraint_step]), \
            np.array([0.0, 0.0, 0.0, 1.0, 1.0])


#: Law classes by name.
LAWS = {"lm": LevenbergMarquardt, "gradient": GradientLaw, "tanh": TanhLaw}


def get_law(law):
    """A law instance from ``None`` (the default), a name or an instance.

    Raises
    ------
    ValueError
        For an unknown name; the message lists the valid ones.
    """
    if law is None:
        return LevenbergMarquardt()
    if isinstance(law, str):
        return LAWS[checks.one_of(law, "law", LAWS, what="law")]()
    if isinstance(law, (GradientLaw, TanhLaw, LevenbergMarquardt)):
        return law
    raise ValueError(f"law: expected a law name or instance, got {type(law).__name__}")
