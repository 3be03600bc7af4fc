"""What the pair tracker and the N-finger tracker share: a frame's derived values and the
tracker's record of frames.

:class:`fcgrasp.tracking.TrackFrame` and :class:`fcgrasp.tracking.multi.FingerTrackFrame`
differ in their fields (a pair's angles and ``m``; N contacts and ``epsilon``), not in how a
frame's contacts are read; :class:`fcgrasp.tracking.Tracker` and
:class:`fcgrasp.tracking.multi.FingerTracker` differ in their control step, not in how they
keep their frames.
"""

from __future__ import annotations

import math
import time

import numpy as np

from .. import checks
from ..closure.contacts import Contacts
from ..geometry.contour import Contour

__all__ = ["finite_or_none", "FrameValues", "FrameRecord"]


def finite_or_none(value):
    """``float(value)``, or ``None`` for a missing or non-finite value (JSON's ``null``)."""
    return None if value is None or not math.isfinite(value) else float(value)


class FrameValues:
    """A tracked frame's values derived from its fields (``mu``, ``s``, ``points``,
    ``normals``, ``theta``, ``contour``)."""

    __slots__ = ()

    @property
    def alpha(self) -> float:
        """float: half-angle of the friction cone, radians."""
        return math.atan(self.mu)

    @property
    def fractions(self) -> np.ndarray:
        """ndarray of shape (n,): ``s / L`` on this frame's contour."""
        return self.s / self.contour.length

    def contacts(self) -> list[dict]:
        """The contacts as in ``fcgrasp synth``'s JSON (``s``, ``fraction``, ``point``,
        ``normal``, ``theta_deg``; NaN angles are ``null`` once written)."""
        return Contacts(s=self.s, points=self.points, normals=self.normals, theta=self.theta,
                        length=self.contour.length).to_json()


class FrameRecord:
    """A tracker's frames (the last ``history`` of them), its problem and its budget
    (``_frames``, ``_history``, ``_count``, ``_problem``, ``_ipf``), and its update: the
    tracker's own ``_step(contour, t0)`` (carry, control, the grasp test) per frame."""

    __slots__ = ()

    def update(self, contour):
        """Carry the grasp to the next frame's contour and control it.

        Parameters
        ----------
        contour : Contour
            The new frame's contour, in the same world coordinates.

        Returns
        -------
        TrackFrame or FingerTrackFrame
            Also appended to :attr:`frames`.
        """
        t0 = time.perf_counter()
        if not isinstance(contour, Contour):
            checks.instance(contour, "contour", Contour)  # raises, naming the argument
        return self._append(self._step(contour, t0))

    @property
    def frames(self) -> list:
        """list: the frames so far (the last ``history`` of them)."""
        return self._frames

    @property
    def frame(self):
        """The latest frame."""
        return self._frames[-1]

    @property
    def mu(self) -> float:
        """float: the friction coefficient."""
        return self._problem.mu

    @property
    def problem(self):
        """The control problem of every frame (and of a re-synthesis)."""
        return self._problem

    @property
    def iterations_per_frame(self) -> int:
        """int: the control budget of a frame."""
        return self._ipf

    def _append(self, frame):
        self._frames.append(frame)
        if self._history is not None and len(self._frames) > self._history:
            del self._frames[0]
        self._count += 1
        return frame
