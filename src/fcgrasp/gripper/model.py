"""The hand a grasp must fit: a parallel-jaw gripper or a hand of round fingertips.

A :class:`Gripper` is a plain frozen value; what it can execute on a contour
is :mod:`fcgrasp.gripper.fit`. Lengths are in the input's units (pixels for
an image). Conventions: ``docs/conventions.md``.
"""

from __future__ import annotations

import json
import math
import os
import dataclasses
from dataclasses import dataclass

import numpy as np

from .. import checks

__all__ = ["Gripper", "NAMED_GRIPPERS", "PARALLEL_JAW", "FINGERTIPS", "GRIP_FORCE"]

PARALLEL_JAW = "parallel_jaw"
FINGERTIPS = "fingertips"

#: Grippers sized for the shared data (``shared/data/README.md``), in their pixels.
NAMED_GRIPPERS = {
    "cornell": dict(kind=PARALLEL_JAW, max_opening=100.0, jaw=20.0, clearance=8.0),
    "cornell-crops": dict(kind=PARALLEL_JAW, max_opening=70.0, jaw=14.0, clearance=6.0),
}

_FILE_KEYS = {"name", "kind", "max_opening", "jaw", "clearance", "jaw_depth", "finger_radius",
              "grip_force"}

#: Default grip force per unit weight of the object: a common parallel-jaw gripper's
#: largest grip force over its rated payload's weight (Robotiq 2F-85: 235 N, 5 kg).
GRIP_FORCE = 235.0 / (5.0 * 9.81)


@dataclass(frozen=True)
class Gripper:
    """A two-finger hand: what opening it has and what touches the object.

    Build one with :meth:`parallel_jaw`, :meth:`fingertips`, :meth:`named` or
    :meth:`from_file`.

    Attributes
    ----------
    kind : str
        ``"parallel_jaw"`` (two flat pads closing on each other) or
        ``"fingertips"`` (two round fingertips).
    max_opening : float or None
        Widest opening between the pads (fingertip surfaces); ``None``: no limit.
    jaw : float
        Pad width, across the closing direction (parallel jaw; 0 for fingertips).
    clearance : float
        Room left on each side of the object before closing: the pre-grasp
        opening is the contacts' distance plus ``2 * clearance``.
    jaw_depth : float
        How far each jaw's body extends behind its pad, along the closing
        direction (parallel jaw): the jaw occupies, before closing, the strip
        ``jaw`` wide from the pad's pre-grasp line outwards by this much.
        Default: ``jaw`` (a jaw as thick as it is wide).
    finger_radius : float
        Fingertip radius (fingertips; 0 for a parallel jaw).
    grip_force : float
        The largest grip force, in units of the object's weight: a grasp that
        needs more to lift the object (:func:`fcgrasp.gripper.fit.lift_force`)
        is ranked after those that need less. Default :data:`GRIP_FORCE`.
    name : str or None
    """

    kind: str
    max_opening: float | None
    jaw: float = 0.0
    clearance: float = 0.0
    jaw_depth: float = 0.0
    finger_radius: float = 0.0
    grip_force: float = GRIP_FORCE
    name: str | None = None

    def __post_init__(self):
        object.__setattr__(self, "grip_force", checks.positive(self.grip_force, "grip_force"))
        checks.one_of(self.kind, "kind", (PARALLEL_JAW, FINGERTIPS), what="gripper kind")
        if self.max_opening is not None:
            object.__setattr__(self, "max_opening", checks.positive(self.max_opening,
                                                                    "max_opening"))
        object.__setattr__(self, "clearance", checks.non_negative(self.clearance, "clearance"))
        if self.kind == PARALLEL_JAW:
            jaw = checks.positive(self.jaw, "jaw")
            object.__setattr__(self, "jaw", jaw)
            depth = self.jaw_depth if self.jaw_depth else jaw
            object.__setattr__(self, "jaw_depth", checks.positive(depth, "jaw_depth"))
            object.__setattr__(self, "finger_radius", 0.0)
        else:
            object.__setattr__(self, "finger_radius",
                               checks.positive(self.finger_radius, "finger_radius"))
            object.__setattr__(self, "jaw", 0.0)
            object.__setattr__(self, "jaw_depth", 0.0)
        if self.max_opening is not None and 2.0 * self.clearance >= self.max_opening:
            raise ValueError(f"clearance: two clearances ({2 * self.clearance:g}) leave no "
                             f"opening within max_opening = {self.max_opening:g}")
        if self.name is not None and not isinstance(self.name, str):
            raise ValueError(f"name: expected a string, got {type(self.name).__name__}")

    # --- construction -------------------------------------------------------------------
    @classmethod
    def parallel_jaw(cls, *, max_opening: float | None, jaw: float, clearance: float = 0.0,
                     jaw_depth: float | None = None, name: str | None = None) -> Gripper:
        """A parallel-jaw gripper: pads ``jaw`` wide, opening at most ``max_opening``."""
        return cls(kind=PARALLEL_JAW, max_opening=max_opening, jaw=jaw, clearance=clearance,
                   jaw_depth=jaw_depth or 0.0, name=name)

    @classmethod
    def fingertips(cls, *, radius: float, max_opening: float | None = None,
                   clearance: float = 0.0, name: str | None = None) -> Gripper:
        """Two round fingertips of ``radius``."""
        return cls(kind=FINGERTIPS, max_opening=max_opening, finger_radius=radius,
                   clearance=clearance, name=name)

    @classmethod
    def named(cls, name: str) -> Gripper:
        """One of :data:`NAMED_GRIPPERS` (``"cornell"``, ``"cornell-crops"``)."""
        checks.one_of(name, "gripper", tuple(NAMED_GRIPPERS), what="named gripper")
        return cls(name=name, **NAMED_GRIPPERS[name])

    @classmethod
    def from_file(cls, path) -> Gripper:
        """A gripper from a JSON or TOML file of the attributes (``kind``, ``max_opening``,
        ``jaw``, ``clearance``, ``jaw_depth``, ``finger_radius``, ``name``)."""
        path = os.fspath(path)
        try:
            with open(path, "rb") as f:
                raw = f.read(1 << 20)
        except OSError as exc:
            raise ValueError(f"gripper: cannot read {path!r} ({exc.strerror})") from None
        try:
            if path.lower().endswith(".toml"):
                import tomllib

                data = tomllib.loads(raw.decode("utf-8"))
            else:
                data = json.loads(raw.decode("utf-8"))
        except (ValueError, UnicodeDecodeError, RecursionError) as exc:
            raise ValueError(f"gripper: {path!r} is not valid JSON/TOML "
                             f"({str(exc).splitlines()[0][:80]})") from None
        if not isinstance(data, dict):
            raise ValueError(f"gripper: {path!r} must hold a table of attributes")
        unknown = sorted(set(data) - _FILE_KEYS)
        if unknown:
            raise ValueError(f"gripper: unknown key {unknown[0]!r} in {path!r} "
                             f"(expected {', '.join(sorted(_FILE_KEYS))})")
        data.setdefault("kind", PARALLEL_JAW if "jaw" in data else FINGERTIPS)
        data.setdefault("max_opening", None)
        return cls(**data)

    def scaled(self, factor: float) -> Gripper:
        """The same gripper with every length (opening, jaw, clearance, jaw depth, fingertip
        radius) times ``factor``: for an object drawn ``factor`` times as large."""
        k = checks.positive(factor, "factor")
        lengths = {f: getattr(self, f) * k for f in ("jaw", "clearance", "jaw_depth",
                                                     "finger_radius")}
        return dataclasses.replace(self, **lengths, max_opening=None if self.max_opening is None
                                   else self.max_opening * k)

    # --- what it does -------------------------------------------------------------------
    @property
    def contact_opening(self) -> float | None:
        """float or None: the widest contact distance, ``max_opening - 2 clearance``."""
        return None if self.max_opening is None else self.max_opening - 2.0 * self.clearance

    @property
    def width(self) -> float:
        """float: what touches the object, across the closing direction (pad width, or the
        fingertip's diameter)."""
        return self.jaw if self.kind == PARALLEL_JAW else 2.0 * self.finger_radius

    def pregrasp_opening(self, opening):
        """The opening before closing: the contacts' distance plus two clearances."""
        return np.asarray(opening, dtype=float) + 2.0 * self.clearance

    def rectangle(self, p1, p2) -> np.ndarray:
        """The gripper's rectangle for contacts ``p1, p2`` (the Cornell convention).

        Returns
        -------
        ndarray of shape (4, 2)
            Corners: edge 0 -> 1 along the closing direction (``p1 -> p2``), as
            long as the pre-grasp opening, centred on the contacts' midpoint;
            edges (1, 2) and (3, 0) are the jaws, :attr:`width` long.
        """
        p1 = np.asarray(p1, dtype=float)
        p2 = np.asarray(p2, dtype=float)
        d = p2 - p1
        dist = math.hypot(d[0], d[1])
        u = d / dist if dist > 0 else np.array([1.0, 0.0])
        v = np.array([-u[1], u[0]])
        m = 0.5 * (p1 + p2)
        hw, hj = 0.5 * float(self.pregrasp_opening(dist)), 0.5 * self.width
        return np.array([m - hw * u - hj * v, m + hw * u - hj * v, m + hw * u + hj * v,
                         m - hw * u + hj * v])

    def to_dict(self) -> dict:
        """The JSON form: every attribute."""
        return {"name": self.name, "kind": self.kind, "max_opening": self.max_opening,
                "jaw": self.jaw, "clearance": self.clearance, "jaw_depth": self.jaw_depth,
                "finger_radius": self.finger_radius, "grip_force": self.grip_force}
