"""The result of a grasp synthesis: a frozen value, failures included."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..closure.contacts import Contacts

__all__ = ["Grasp", "contour_report"]

#: The array fields, kept as given when read-only float64 arrays, else copied so.
_ARRAYS = ("s", "points", "normals", "theta", "start", "trajectory", "trajectory_theta")
#: The fields of the reported run's trajectory: a multi-start synthesis records them
#: on first use (the run again, from its start: the same iterations).
_TRAJECTORY = ("trajectory", "trajectory_theta", "trajectory_active")


_FLOAT = np.dtype(np.float64)
_BOOL = np.dtype(bool)


def _read_only(values: dict, names, dtype=_FLOAT) -> None:
    """Make ``values[name]`` read-only arrays of ``dtype`` (kept when they are already)."""
    for name in names:
        value = values[name]
        if not (type(value) is np.ndarray and value.dtype is dtype
                and not value.flags.writeable):  # else (other dtype objects too): a copy
            value = np.array(value, dtype=dtype)
            value.setflags(write=False)
            values[name] = value


def contour_report(contour) -> dict:
    """The JSON form of a contour: ``length``, ``harmonics`` and, for a contour fitted to an
    outline, ``fit_rms`` and ``fit_max`` (input units) and the same relative to ``R``
    (``fit_rms_r``, ``fit_max_r``); ``None`` for an exact shape."""
    out = {"length": float(contour.length), "harmonics": int(contour.harmonics),
           "fit_rms": None, "fit_max": None, "fit_rms_r": None, "fit_max_r": None}
    if contour.outline is not None:
        r = contour.scale
        out.update(fit_rms=float(contour.fit_residual), fit_max=float(contour.fit_max),
                   fit_rms_r=float(contour.fit_residual) / r, fit_max_r=float(contour.fit_max) / r)
    return out


@dataclass(frozen=True, init=False)
class Grasp:
    """Two contact points on a contour, with how they were found.

    A run that did not reach force closure is a ``Grasp`` too, with
    ``force_closure=False`` and the reason in ``status`` and ``reason``; a run
    whose contacts collapsed together is never force closure.

    Attributes
    ----------
    contour : Contour
    mu : float
        Friction coefficient; ``alpha = atan(mu)``.
    s : ndarray of shape (2,)
        Arc lengths of the contacts, in ``[0, L)``.
    points : ndarray of shape (2, 2)
        Contact points ``p1, p2`` (rows).
    normals : ndarray of shape (2, 2)
        Unit inward normals at the contacts (rows).
    theta : ndarray of shape (2,)
        Errors ``theta1, theta2`` of eq. (5)-(6), radians.
    quality : float
        ``m = (alpha - max theta) / alpha``; ``>= 0`` iff force closure.
    force_closure : bool
        The pair is a grasp: force closure, every hard constraint satisfied,
        contacts not collapsed.
    status : str
        ``"converged"`` (target quality reached), ``"stalled"`` (a local
        minimum or no more progress), ``"max_iter"``, ``"collapsed"`` (the
        contacts ran together), ``"violated"`` (a hard constraint, named in
        ``violated``, is not satisfied; for a multi-start search: no
        force-closure grasp satisfies it) or, for a multi-start search that
        found no grasp, ``"no_force_closure"``.
    reason : str
        One sentence on why the run stopped.
    iterations : int
        Control iterations of the reported run.
    law : str
        Name of the control law.
    start : ndarray of shape (2,)
        Start arc lengths of the reported run.
    trajectory : ndarray of shape (T, 2)
        ``s1, s2`` at every iteration, row 0 the start (``T = iterations + 1``).
    trajectory_theta : ndarray of shape (T, 2)
        ``theta1, theta2`` at every iteration.
    target_quality : float
    n_starts : int
        Starts run to find this grasp (1 for a single start).
    total_iterations : int
        Iterations over all starts.
    elapsed_s : float
        Wall time of the synthesis, seconds (the trajectory of a multi-start
        synthesis is recorded on first use, outside this time).
    input_theta : ndarray of shape (2,), optional
        The errors by the input outline's own normals (radians), the check a
        grasp passes before it is reported (:mod:`fcgrasp.synthesis.verify`);
        for an exact shape, ``theta``.
    violated : tuple of str
        Hard constraints the reported pair violates (with ``status ==
        "violated"``: the one that blocks every force-closure grasp).
    trajectory_active : ndarray of bool, shape (T, k)
        Which hard constraint was on (``kappa = 1``) at every iteration.
    constraints : tuple of dict
        ``name``, ``value``, ``limit``, ``holds`` of every constraint at the
        final pair.
    hard_constraints : tuple of str
        Names of the hard constraints, the columns of ``trajectory_active``.
    execution : Execution or None
        How the gripper executes the grasp, for a grasp chosen for a gripper
        (:func:`fcgrasp.synthesis.choice.grasp_for_gripper`).
    """

    contour: object = field(repr=False)
    mu: float
    s: np.ndarray
    points: np.ndarray
    normals: np.ndarray
    theta: np.ndarray
    quality: float
    force_closure: bool
    status: str
    reason: str
    iterations: int
    law: str
    start: np.ndarray
    trajectory: np.ndarray = field(repr=False)
    trajectory_theta: np.ndarray = field(repr=False)
    target_quality: float
    n_starts: int = 1
    total_iterations: int = 0
    elapsed_s: float = 0.0
    trajectory_active: np.ndarray = field(repr=False)
    constraints: tuple = ()
    hard_constraints: tuple = ()
    violated: tuple = ()
    input_theta: np.ndarray | None = field(default=None, repr=False)
    execution: object = field(default=None, repr=False)

    def __init__(self, contour, mu, s, points, normals, theta, quality, force_closure, status,
                 reason, iterations, law, start, trajectory, trajectory_theta, target_quality,
                 n_starts=1, total_iterations=0, elapsed_s=0.0, trajectory_active=None,
                 constraints=(), hard_constraints=(), violated=(), input_theta=None,
                 execution=None):
        # all fields in one assignment (a generated frozen __init__ sets them one by one)
        values = {
            "contour": contour, "mu": mu, "s": s, "points": points, "normals": normals,
            "theta": theta, "quality": quality, "force_closure": force_closure,
            "status": status, "reason": reason, "iterations": iterations, "law": law,
            "start": start, "trajectory": trajectory, "trajectory_theta": trajectory_theta,
            "target_quality": target_quality, "n_starts": n_starts,
            "total_iterations": total_iterations, "elapsed_s": elapsed_s,
            "trajectory_active": trajectory_active, "constraints": constraints,
            "hard_constraints": hard_constraints, "violated": violated,
            "input_theta": input_theta, "execution": execution}
        _read_only(values, _ARRAYS)
        if trajectory_active is None:
            values["trajectory_active"] = np.zeros((values["trajectory"].shape[0],
                                                    len(hard_constraints)), dtype=bool)
        _read_only(values, ("trajectory_active",), _BOOL)
        object.__setattr__(self, "__dict__", values)

    @classmethod
    def _of(cls, fields: dict) -> "Grasp":
        """A grasp of ``fields`` as they are: every field, the arrays read-only float64
        (bool for ``trajectory_active``); the :data:`_TRAJECTORY` fields may be left to
        ``fields["_trajectory"]``, a function returning them, called on first use."""
        self = cls.__new__(cls)
        object.__setattr__(self, "__dict__", fields)
        return self

    def __getattr__(self, name):
        # only for attributes not set: the deferred trajectory fields
        values = self.__dict__
        if name in _TRAJECTORY and "_trajectory" in values:
            values.update(zip(_TRAJECTORY, values["_trajectory"]()))
            del values["_trajectory"]
            return values[name]
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")

    @property
    def alpha(self) -> float:
        """float: half-angle of the friction cone, radians."""
        return math.atan(self.mu)

    @property
    def contacts(self) -> Contacts:
        """Contacts: the two contacts as one value (its ``to_json`` is the JSON form)."""
        return Contacts(s=self.s, points=self.points, normals=self.normals, theta=self.theta,
                        length=self.contour.length, input_theta=self.input_theta)

    @property
    def opening(self) -> float:
        """float: the finger opening ``|p1 - p2|``."""
        return float(np.linalg.norm(self.points[0] - self.points[1]))

    @property
    def fractions(self) -> np.ndarray:
        """ndarray of shape (2,): ``s / L``, in ``[0, 1)``."""
        return self.s / self.contour.length

    def plot(self, **kwargs):
        """Draw the synthesis like the paper's Fig. 5; see :func:`fcgrasp.plots.plot_synthesis`."""
        from ..plots import plot_synthesis

        return plot_synthesis(self, **kwargs)

    def to_dict(self) -> dict:
        """A JSON-ready summary (degrees for angles), as written by ``fcgrasp synth --json``."""
        return {
            "status": self.status,
            "violated": list(self.violated),
            "reason": self.reason,
            "force_closure": bool(self.force_closure),
            "quality": float(self.quality),
            "mu": float(self.mu),
            "alpha_deg": math.degrees(self.alpha),
            "law": self.law,
            "iterations": int(self.iterations),
            "starts": int(self.n_starts),
            "total_iterations": int(self.total_iterations),
            "target_quality": float(self.target_quality),
            "elapsed_ms": 1e3 * float(self.elapsed_s),
            "opening": self.opening,
            "contour": contour_report(self.contour),
            "contacts": self.contacts.to_json(),
            "constraints": [dict(c) for c in self.constraints],
            **({} if self.execution is None else {"gripper": self.execution.to_json()}),
        }
