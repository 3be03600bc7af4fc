"""Contact points of a grasp: one value, one JSON form.

Every result that holds contacts -- a synthesised :class:`~fcgrasp.Grasp`, a
tracked frame, a reach run, an evaluated image -- gives them as a
:class:`Contacts` and writes them with :meth:`Contacts.to_json`, so that
``fcgrasp synth``, ``track``, ``reach`` and ``eval`` agree on the form.
Conventions (shapes, inward normals, radians inside, degrees in reports):
``docs/conventions.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Contacts", "CONTACT_KEYS"]

#: Keys of one contact in the JSON form.
CONTACT_KEYS = ("s", "fraction", "point", "normal", "theta_deg")


def _frozen(a) -> np.ndarray:
    arr = np.array(a, dtype=float)
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True)
class Contacts:
    """``n`` contacts on a contour of perimeter ``length``.

    Attributes
    ----------
    s : ndarray of shape (n,)
        Arc lengths in ``[0, length)``.
    points : ndarray of shape (n, 2)
    normals : ndarray of shape (n, 2)
        Unit inward normals.
    theta : ndarray of shape (n,)
        Force-closure errors of eq. (5)-(6), radians.
    length : float
        Perimeter ``L`` of the contour the arc lengths refer to.
    input_theta : ndarray of shape (n,), optional
        The errors by the input outline's own normals (radians), where the
        contour was fitted to one (:mod:`fcgrasp.synthesis.verify`).
    """

    s: np.ndarray
    points: np.ndarray
    normals: np.ndarray
    theta: np.ndarray
    length: float
    input_theta: np.ndarray | None = None

    def __post_init__(self):
        for name in ("s", "points", "normals", "theta"):
            object.__setattr__(self, name, _frozen(getattr(self, name)))
        object.__setattr__(self, "length", float(self.length))
        if self.input_theta is not None:
            object.__setattr__(self, "input_theta", _frozen(self.input_theta))

    @property
    def fractions(self) -> np.ndarray:
        """ndarray of shape (n,): ``s / L`` in ``[0, 1)``."""
        return self.s / self.length

    @property
    def opening(self) -> float:
        """float: ``|p1 - p2|`` of the first two contacts."""
        return float(math.hypot(*(self.points[0] - self.points[1])))

    def to_json(self) -> list:
        """list of dict: ``s``, ``fraction``, ``point``, ``normal``, ``theta_deg`` per contact,
        and ``input_theta_deg`` where the input outline's errors are known."""
        out = [{"s": float(self.s[i]), "fraction": float(self.s[i] / self.length),
                "point": [float(v) for v in self.points[i]],
                "normal": [float(v) for v in self.normals[i]],
                "theta_deg": math.degrees(float(self.theta[i]))}
               for i in range(self.s.shape[0])]
        if self.input_theta is not None:
            for c, t in zip(out, self.input_theta):
                c["input_theta_deg"] = math.degrees(float(t))
        return out
