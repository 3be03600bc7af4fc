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
from dataclasses import dataclass, field

import numpy as np

from .. import checks
from ..closure.contacts import Contacts
from ..geometry.contour import Contour

__all__ = ["finite_or_none", "FrameValues", "FrameRecord", "TrackFrame"]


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


@dataclass(frozen=True, init=False)
class TrackFrame(FrameValues):
    """The tracked grasp on one frame's contour.

    Attributes
    ----------
    index : int
        Frame number of the tracker, 0 for the contour it was built on.
    s : ndarray of shape (2,)
        Arc lengths of the contacts on this frame's contour, in ``[0, L)``.
    points : ndarray of shape (2, 2)
        Contact points (rows), world coordinates.
    normals : ndarray of shape (2, 2)
        Unit inward normals at the contacts (rows).
    theta : ndarray of shape (2,)
        Errors of eq. (5)-(6), radians.
    quality : float
        ``m = (alpha - max theta) / alpha`` at the end of the frame.
    force_closure : bool
        The pair is a grasp at the end of the frame: force closure, every hard
        constraint satisfied, contacts apart.
    status : str
        One of :data:`FRAME_STATUSES`.
    recovered : bool
        The pair was re-synthesised this frame (``status == "resynthesized"``).
    elapsed_s : float
        Wall time of the tracker's work on the frame (carry, control and any
        re-synthesis), seconds; contour extraction is not included.
    contour : Contour
        This frame's contour.
    mu : float
    iterations : int
        Control iterations run on the tracked pair this frame.
    arrival_quality : float
        Quality of the carried pair before control (NaN for a synthesised frame 0).
    control_status : str
        How the law stopped: ``"converged"`` (target quality), ``"max_iter"``
        (the frame's budget), ``"stalled"``, ``"collapsed"``, or ``"synthesis"``.
    reason : str
        One sentence on the frame.
    violated : tuple of str
        Hard constraints violated at the end of the frame.
    """

    index: int
    s: np.ndarray
    points: np.ndarray
    normals: np.ndarray
    theta: np.ndarray
    quality: float
    force_closure: bool
    status: str
    recovered: bool
    elapsed_s: float
    contour: object = field(repr=False)
    mu: float = 0.0
    iterations: int = 0
    arrival_quality: float = math.nan
    control_status: str = ""
    reason: str = ""
    violated: tuple = ()

    def __init__(self, index, s, points, normals, theta, quality, force_closure, status,
                 recovered, elapsed_s, contour, mu=0.0, iterations=0, arrival_quality=math.nan,
                 control_status="", reason="", violated=()):
        # all fields in one assignment: the generated frozen __init__ sets them one by one
        # (17 object.__setattr__ calls), which costs as much as the frame's control step
        object.__setattr__(self, "__dict__", {
            "index": index, "s": s, "points": points, "normals": normals, "theta": theta,
            "quality": quality, "force_closure": force_closure, "status": status,
            "recovered": recovered, "elapsed_s": elapsed_s, "contour": contour, "mu": mu,
            "iterations": iterations, "arrival_quality": arrival_quality,
            "control_status": control_status, "reason": reason, "violated": violated})

    @property
    def opening(self) -> float:
        """float: the finger opening ``|p1 - p2|``."""
        return float(math.hypot(*(self.points[0] - self.points[1])))

    def to_dict(self) -> dict:
        """A JSON-ready summary (degrees for angles; NaN as ``None``)."""
        return {"frame": int(self.index), "status": self.status, "reason": self.reason,
                "force_closure": bool(self.force_closure), "quality": float(self.quality),
                "recovered": bool(self.recovered), "iterations": int(self.iterations),
                "control_status": self.control_status,
                "arrival_quality": finite_or_none(self.arrival_quality),
                "opening": self.opening, "elapsed_ms": 1e3 * float(self.elapsed_s),
                "mu": float(self.mu), "alpha_deg": math.degrees(self.alpha),
                "contour": {"length": float(self.contour.length),
                            "harmonics": int(self.contour.harmonics)},
                "contacts": self.contacts(), "violated": list(self.violated)}
