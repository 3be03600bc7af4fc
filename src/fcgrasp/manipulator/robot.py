"""The planar arm-hand manipulator: :class:`ArmHand`, its validation and a default robot.

A thin frozen object over the pure functions of
:mod:`fcgrasp.manipulator.kinematics`. Lengths are in the object's units
(those of the contour), angles in radians (degrees only in robot files and
reports, ``docs/conventions.md``).

Why not a robotics library: roboticstoolbox-python does model branched planar
robots (``Robot2`` with ``ETS2`` links), but it pulls spatialmath, spatialgeometry,
pgraph, ansitable, rtb-data (robot meshes) and more for what is here two
cumulative sums and a cross product per joint; this module is small, batch-first
and tested against finite differences instead.
"""

from __future__ import annotations

import math
from dataclasses import KW_ONLY, InitVar, dataclass, field

import numpy as np

from .. import checks
from . import kinematics as kin

__all__ = ["ArmHand", "default_robot", "SINGULAR_RTOL", "DEFAULT_MAX_JOINT_SPEED"]

#: A posture is singular when ``sigma_min(J) / sigma_max(J)`` of the stacked
#: fingertip Jacobian ``J = [J1; J2]`` (4 x nq) is below this.
SINGULAR_RTOL = 1e-6
#: Default bound on every joint speed, rad/s.
DEFAULT_MAX_JOINT_SPEED = 2.0

_FIELD_NAMES = {"arm_lengths": "arm_lengths", "finger_lengths": "finger_lengths",
                "palm_offsets": "palm_offsets", "palm_width": "palm_width", "base": "base",
                "joint_limits": "joint_limits", "initial_posture": "initial_posture",
                "max_joint_speed": "max_joint_speed", "link_radius": "link_radius",
                "fingertip_radius": "fingertip_radius"}
#: Default link radius, as a fraction of the shortest finger link.
DEFAULT_LINK_RADIUS = 0.1


def _readonly(a) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


def _lengths(value, name) -> np.ndarray:
    if value is None:
        raise ValueError(f"{name}: missing; expected a list of positive link lengths")
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a list of positive link lengths, got "
                         f"{value!r}") from None
    if arr.ndim != 1 or arr.shape[0] < 1:
        raise ValueError(f"{name}: wrong shape {arr.shape}, expected (k,) with k >= 1 links")
    bad = ~np.isfinite(arr) | (arr <= 0)
    if bad.any():
        k = int(np.argmax(bad))
        raise ValueError(f"{name}: link {k + 1} has length {float(arr[k])!r}; every length "
                         "must be a positive finite number")
    return arr


def validate(arm_lengths, finger_lengths, *, palm_offsets=None, palm_width=None, base=(0, 0, 0),
             joint_limits=None, initial_posture=None, max_joint_speed=DEFAULT_MAX_JOINT_SPEED,
             link_radius=None, fingertip_radius=None, names=None, scale=1.0):
    """Check and normalise the description of an arm-hand; see :class:`ArmHand`.

    ``names`` maps the argument names to the names the messages use (robot
    files use ``*_deg`` keys); ``scale`` converts the angle values given into
    radians (``pi / 180`` for degrees) and back for messages.

    Returns
    -------
    dict
        The normalised fields of :class:`ArmHand`.

    Raises
    ------
    ValueError
        Naming the field: missing or non-positive lengths, wrong sizes, limits
        that are empty or exclude the initial posture, a singular initial posture.
    """
    nm = dict(_FIELD_NAMES)
    nm.update(names or {})
    arm = _lengths(arm_lengths, nm["arm_lengths"])
    if finger_lengths is None:
        raise ValueError(f"{nm['finger_lengths']}: missing; expected two lists of positive "
                         "link lengths, one per finger")
    if isinstance(finger_lengths, (str, bytes)) or not hasattr(finger_lengths, "__len__") \
            or len(finger_lengths) != 2:
        raise ValueError(f"{nm['finger_lengths']}: expected two lists of link lengths (one per "
                         f"finger), got {finger_lengths!r}")
    fingers = tuple(_lengths(f, f"{nm['finger_lengths']}[{i}]")
                    for i, f in enumerate(finger_lengths))
    n, m1, m2 = arm.shape[0], fingers[0].shape[0], fingers[1].shape[0]
    nq = n + m1 + m2
    if palm_offsets is not None and palm_width is not None:
        raise ValueError(f"{nm['palm_width']}: give either palm_width or palm_offsets, not both")
    if palm_offsets is None:
        if palm_width is None:
            palm_width = 0.5 * float(min(fingers[0][0], fingers[1][0]))
        w = checks.positive(palm_width, nm["palm_width"])
        offsets = np.array([[0.0, 0.5 * w], [0.0, -0.5 * w]])
    else:
        offsets = checks.points(palm_offsets, nm["palm_offsets"], shape=(2, 2))
    base = (0.0, 0.0, 0.0) if base is None else base
    if np.shape(base) == (2,):
        base = (*base, 0.0)
    base = checks.points(base, nm["base"], shape=(3,))
    if joint_limits is None:
        limits = np.tile([-np.inf, np.inf], (nq, 1))
    else:
        try:
            limits = np.asarray(joint_limits, dtype=float) * scale
        except (TypeError, ValueError):
            raise ValueError(f"{nm['joint_limits']}: expected {nq} pairs [low, high], got "
                             f"{joint_limits!r}") from None
        if limits.shape != (nq, 2):
            raise ValueError(f"{nm['joint_limits']}: wrong shape {limits.shape}, expected "
                             f"({nq}, 2): one [low, high] per joint ({n} arm, {m1} + {m2} "
                             "finger joints)")
        if np.isnan(limits).any():
            raise ValueError(f"{nm['joint_limits']}: contains NaN")
        bad = limits[:, 0] >= limits[:, 1]
        if bad.any():
            k = int(np.argmax(bad))
            raise ValueError(f"{nm['joint_limits']}: joint {k + 1} has low >= high "
                             f"({joint_limits[k][0]!r}, {joint_limits[k][1]!r})")
    speed = checks.positive(max_joint_speed, nm["max_joint_speed"]) * scale
    if initial_posture is None:
        q0 = _default_posture(n, m1, m2)
    else:
        try:
            q0 = np.asarray(initial_posture, dtype=float) * scale
        except (TypeError, ValueError):
            raise ValueError(f"{nm['initial_posture']}: expected {nq} joint angles, got "
                             f"{initial_posture!r}") from None
        if q0.shape != (nq,):
            raise ValueError(f"{nm['initial_posture']}: wrong shape {q0.shape}, expected "
                             f"({nq},): {n} arm and {m1} + {m2} finger joint angles")
        if not np.isfinite(q0).all():
            raise ValueError(f"{nm['initial_posture']}: contains NaN or infinite values")
    outside = (q0 < limits[:, 0]) | (q0 > limits[:, 1])
    if outside.any():
        k = int(np.argmax(outside))
        raise ValueError(f"{nm['initial_posture']}: joint {k + 1} at {q0[k] / scale:.6g} is "
                         f"outside its limits [{limits[k, 0] / scale:.6g}, "
                         f"{limits[k, 1] / scale:.6g}]")
    rl, rt = _radii(link_radius, fingertip_radius, fingers, nm)
    ratio = singularity(kin.stacked_jacobian(q0, arm, fingers, offsets, base))
    if ratio < SINGULAR_RTOL:
        which = "the default posture" if initial_posture is None else "the posture"
        raise ValueError(f"{nm['initial_posture']}: {which} is singular (sigma_min / sigma_max "
                         f"of the fingertip Jacobian [J1; J2] is {ratio:.2g}; a straight arm "
                         "with straight fingers is); bend a joint")
    widest, _ = kin.widest_opening(fingers, offsets, (limits[n:n + m1], limits[n + m1:]))
    if widest <= 2.0 * rt:
        raise ValueError(f"{nm['finger_lengths']}: the fingers cannot open: their tips are at "
                         f"most {widest:.4g} apart within the finger joint limits, no more than "
                         f"two fingertip radii ({2.0 * rt:.4g})")
    return {"arm_lengths": arm, "finger_lengths": fingers, "palm_offsets": offsets,
            "base": base, "joint_limits": limits, "initial_posture": q0,
            "max_joint_speed": float(speed), "link_radius": rl, "fingertip_radius": rt,
            "max_opening": float(widest)}


def _radii(link_radius, fingertip_radius, fingers, nm):
    """The capsules' radius and the fingertips' (default: the link radius), checked."""
    if link_radius is None:
        link_radius = DEFAULT_LINK_RADIUS * float(min(f.min() for f in fingers))
    rl = checks.non_negative(link_radius, nm["link_radius"])
    rt = rl if fingertip_radius is None else checks.non_negative(fingertip_radius,
                                                                 nm["fingertip_radius"])
    if rt < rl:
        raise ValueError(f"{nm['fingertip_radius']}: {rt:g} is smaller than the link radius "
                         f"{rl:g}; the fingertip is what touches the object")
    return rl, rt


def _default_posture(n, m1, m2) -> np.ndarray:
    """A bent arm and an open hand: a non-singular posture for any link lengths."""
    arm = np.full(n, math.radians(20.0))
    arm[0] = 0.0
    f1 = np.full(m1, math.radians(-25.0))
    f1[0] = math.radians(40.0)
    f2 = -np.full(m2, math.radians(-25.0))
    f2[0] = math.radians(-40.0)
    return np.concatenate([arm, f1, f2])


def singularity(jacobian) -> float:
    """``sigma_min / sigma_max`` of a stacked fingertip Jacobian (4, nq); 0 when singular."""
    sv = np.linalg.svd(np.asarray(jacobian, dtype=float), compute_uv=False)
    if sv[0] == 0.0:
        return 0.0
    return float(sv[-1] / sv[0]) if sv.shape[0] >= 4 else 0.0


@dataclass(frozen=True)
class ArmHand:
    """A planar arm of revolute joints carrying a palm with two fingers (Section VII, Fig. 8).

    Parameters
    ----------
    arm_lengths : array_like of shape (n,)
        Arm link lengths, base to wrist (positive).
    finger_lengths : pair of array_like of shapes (m1,), (m2,)
        Link lengths of finger 1 and finger 2, palm to tip (positive).
    palm_offsets : array_like of shape (2, 2), optional
        Where the fingers are attached, in the palm frame (``x`` along the last
        arm link, ``y`` to its left). Default ``(0, +w/2)`` for finger 1 and
        ``(0, -w/2)`` for finger 2, with ``w = palm_width``.
    base : array_like of shape (3,) or (2,)
        Base pose ``(x, y, angle)`` (angle in radians, default 0).
    joint_limits : array_like of shape (nq, 2), optional
        ``[low, high]`` per joint, radians; default none (``-inf, inf``).
    initial_posture : array_like of shape (nq,), optional
        Joint angles at the start of a reach, radians; default a bent arm
        with an open hand. It must be inside the limits and not singular.
    max_joint_speed : float
        Bound on every ``|q_dot_j|``, rad/s.
    palm_width : float, optional
        Distance between the finger attachments (instead of ``palm_offsets``);
        default half the shorter first finger link.

    Raises
    ------
    ValueError
        Naming the field, for missing or non-positive lengths, wrong sizes,
        bad limits, or an initial posture outside the limits or singular.

    Notes
    -----
    ``q = [q_arm, q_finger1, q_finger2]`` (eq. (22)); kinematics conventions in
    :mod:`fcgrasp.manipulator.kinematics`.

    Examples
    --------
    >>> import math
    >>> from fcgrasp.manipulator import ArmHand
    >>> robot = ArmHand([2.0, 1.5, 1.0], ([0.6, 0.5], [0.6, 0.5]), palm_width=0.4,
    ...                 base=(0.0, -4.0, math.pi / 2),
    ...                 initial_posture=[0.3, -0.5, 0.2, 0.5, -0.4, -0.5, 0.4])
    >>> robot.nq, robot.fingertips().shape, robot.jacobians().shape
    (7, (2, 2), (2, 2, 7))
    """

    arm_lengths: np.ndarray
    finger_lengths: tuple
    _: KW_ONLY
    palm_offsets: np.ndarray = None
    base: np.ndarray = (0.0, 0.0, 0.0)
    joint_limits: np.ndarray = None
    initial_posture: np.ndarray = None
    max_joint_speed: float = DEFAULT_MAX_JOINT_SPEED
    link_radius: float | None = None
    fingertip_radius: float | None = None
    palm_width: InitVar[float | None] = None
    _scale: float = field(default=0.0, init=False, repr=False, compare=False)
    _opening: float = field(default=0.0, init=False, repr=False, compare=False)

    def __post_init__(self, palm_width):
        fields = validate(self.arm_lengths, self.finger_lengths, palm_offsets=self.palm_offsets,
                          palm_width=palm_width, base=self.base, joint_limits=self.joint_limits,
                          initial_posture=self.initial_posture,
                          max_joint_speed=self.max_joint_speed, link_radius=self.link_radius,
                          fingertip_radius=self.fingertip_radius)
        object.__setattr__(self, "_opening", fields.pop("max_opening"))
        for key, value in fields.items():
            if key == "finger_lengths":
                value = tuple(_readonly(v) for v in value)
            elif isinstance(value, np.ndarray):
                value = _readonly(value)
            object.__setattr__(self, key, value)
        object.__setattr__(self, "_scale", float(self.arm_lengths.sum() + max(
            np.linalg.norm(self.palm_offsets[i]) + self.finger_lengths[i].sum()
            for i in range(2))))

    def __eq__(self, other):
        if not isinstance(other, ArmHand):
            return NotImplemented
        return all(np.array_equal(getattr(self, k), getattr(other, k))
                   for k in ("arm_lengths", "palm_offsets", "base", "joint_limits",
                             "initial_posture")) \
            and all(np.array_equal(a, b) for a, b in zip(self.finger_lengths,
                                                          other.finger_lengths)) \
            and self.max_joint_speed == other.max_joint_speed \
            and self.link_radius == other.link_radius \
            and self.fingertip_radius == other.fingertip_radius

    __hash__ = None

    # ---------------------------------------------------------------- sizes
    @property
    def n_arm(self) -> int:
        """int: number of arm joints ``n``."""
        return int(self.arm_lengths.shape[0])

    @property
    def n_finger(self) -> tuple[int, int]:
        """(int, int): number of joints of each finger."""
        return tuple(int(f.shape[0]) for f in self.finger_lengths)

    @property
    def nq(self) -> int:
        """int: number of joints, ``n + m1 + m2``."""
        return self.n_arm + sum(self.n_finger)

    @property
    def joint_names(self) -> list[str]:
        """list of str: ``arm1 .. armN, finger1.1 .., finger2.1 ..``."""
        names = [f"arm{k + 1}" for k in range(self.n_arm)]
        for i, m in enumerate(self.n_finger):
            names += [f"finger{i + 1}.{k + 1}" for k in range(m)]
        return names

    @property
    def scale(self) -> float:
        """float: the robot's length ``l``: arm plus the longer finger (with its palm offset).

        Gains and tolerances of the reaching law are multiples of powers of it.
        """
        return self._scale

    def chain_reach(self, i: int) -> float:
        """float: the farthest fingertip ``i`` (0 or 1) can be from the base."""
        return float(self.arm_lengths.sum() + np.linalg.norm(self.palm_offsets[i])
                     + self.finger_lengths[i].sum())

    @property
    def max_opening(self) -> float:
        """float: the widest the hand opens, ``|f1 - f2|`` at most within the finger joint
        limits (:func:`~fcgrasp.manipulator.kinematics.widest_opening`)."""
        return self._opening

    @property
    def contact_opening(self) -> float:
        """float: the widest contact distance the hand can close on: ``max_opening`` less
        the two fingertip radii (the fingertips' centres stand ``fingertip_radius`` off)."""
        return self._opening - 2.0 * self.fingertip_radius

    # ----------------------------------------------------------- kinematics
    def _args(self):
        return self.arm_lengths, self.finger_lengths, self.palm_offsets, self.base

    def _q(self, q):
        return self.initial_posture if q is None else q

    def link_points(self, q=None):
        """Joint positions; see :func:`fcgrasp.manipulator.kinematics.link_points`.

        ``q`` defaults to the initial posture.
        """
        return kin.link_points(self._q(q), *self._args())

    def fingertips(self, q=None) -> np.ndarray:
        """ndarray of shape (..., 2, 2): fingertips ``f1, f2`` at ``q`` (default ``q0``)."""
        return kin.fingertips(self._q(q), *self._args())

    def jacobians(self, q=None) -> np.ndarray:
        """ndarray of shape (..., 2, 2, nq): ``J1, J2`` of eq. (22) at ``q``."""
        return kin.fingertip_jacobians(self._q(q), *self._args())

    def stacked_jacobian(self, q=None) -> np.ndarray:
        """ndarray of shape (..., 4, nq): ``[J1; J2]`` at ``q``."""
        return kin.stacked_jacobian(self._q(q), *self._args())

    def singularity(self, q=None) -> float:
        """float: ``sigma_min / sigma_max`` of ``[J1; J2]`` at ``q``; 0 when singular."""
        return singularity(self.stacked_jacobian(q))

    def clip(self, q) -> np.ndarray:
        """Joint angles clipped into the joint limits."""
        return np.clip(q, self.joint_limits[:, 0], self.joint_limits[:, 1])

    def unreachable(self, targets) -> str:
        """Why fingertips cannot be at ``targets`` (2, 2) at once; ``""`` if no bound forbids it.

        Checks the necessary conditions only: each target within its chain's
        reach from the base, and their distance within the hand's opening.
        Joint limits and postures are left to the simulation.
        """
        t = np.asarray(targets, dtype=float)
        for i in range(2):
            d = float(np.linalg.norm(t[i] - self.base[:2]))
            if d > self.chain_reach(i):
                return (f"contact {i + 1} is {d:.4g} from the base, beyond the reach "
                        f"{self.chain_reach(i):.4g} of its finger")
        opening = float(np.linalg.norm(t[0] - t[1]))
        if opening > self.max_opening:
            return (f"the grasp opening {opening:.4g} exceeds the hand's widest opening "
                    f"{self.max_opening:.4g}")
        return ""

    def replace(self, **changes) -> "ArmHand":
        """A copy with some fields changed (validated again)."""
        kw = {"arm_lengths": self.arm_lengths, "finger_lengths": self.finger_lengths,
              "palm_offsets": self.palm_offsets, "base": self.base,
              "joint_limits": self.joint_limits, "initial_posture": self.initial_posture,
              "max_joint_speed": self.max_joint_speed, "link_radius": self.link_radius,
              "fingertip_radius": self.fingertip_radius}
        kw.update(changes)
        if "palm_width" in changes:
            kw.pop("palm_offsets")
        return ArmHand(**kw)

    def to_dict(self) -> dict:
        """The robot as a robot file's JSON object (degrees; ``null`` for an open joint
        bound), see :mod:`fcgrasp.manipulator.files`."""
        def fl(a):
            return [float(v) for v in a]

        limits = None
        if np.isfinite(self.joint_limits).any():
            limits = [[math.degrees(lo) if math.isfinite(lo) else None,
                       math.degrees(hi) if math.isfinite(hi) else None]
                      for lo, hi in self.joint_limits]
        out = {"arm_lengths": fl(self.arm_lengths),
               "finger_lengths": [fl(f) for f in self.finger_lengths],
               "palm_offsets": [fl(o) for o in self.palm_offsets],
               "base": fl(self.base[:2]), "base_angle_deg": math.degrees(self.base[2]),
               "initial_posture_deg": [math.degrees(v) for v in self.initial_posture],
               "max_joint_speed_deg_s": math.degrees(self.max_joint_speed),
               "link_radius": float(self.link_radius),
               "fingertip_radius": float(self.fingertip_radius)}
        if limits is not None:
            out["joint_limits_deg"] = limits
        return out


def default_robot(contour=None, *, size: float | None = None, center=None) -> ArmHand:
    """A 3-link arm with two 2-link fingers, sized and placed for an object.

    The robot is scaled by the object's size ``D`` (the larger side of its
    bounding box) and placed below it (``-y``; for an image in pixels, whose
    ``y`` grows downwards, that is above it on the screen): the base ``2 D``
    under the box's centre, facing ``+y``; arm links ``0.9, 0.75, 0.4 D``, palm
    width ``0.2 D``, finger links ``0.4, 0.35 D`` -- fingers as long as the
    object is wide, so that the hand can straddle it with the palm outside;
    capsule radius ``0.01 D``, fingertip radius ``0.025 D``. It starts with the
    palm facing the object ``1.15 D`` under its centre and the hand spread open
    (joint angles 56.25, -150.07, 93.82 deg; fingers 80, -60 and -80, 60 deg),
    the fingertips ``0.75 D`` below the centre and ``0.61 D`` to either side,
    clear of the bounding box. The hand opens ``1.7 D`` (fingertip centres);
    each fingertip reaches ``2.9 D`` from the base (every point of the bounding
    box is within ``2.55 D``). Joint limits: arm +-170 deg, fingers +-160 deg.
    The same object in other units or moved gives the same robot in those
    units, moved with it.

    Parameters
    ----------
    contour : Contour, optional
        The object; without it ``size`` and ``center`` (default 4 and the origin).
    size : float, optional
        ``D``, overriding the object's.
    center : array_like of shape (2,), optional
        Centre of the object, overriding the box's.

    Returns
    -------
    ArmHand
    """
    if contour is not None:
        pts = contour.sample(512)
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        d = float((hi - lo).max())
        c = 0.5 * (lo + hi)
    else:
        d, c = 4.0, np.zeros(2)
    if size is not None:
        d = checks.positive(size, "size")
    if center is not None:
        c = checks.points(center, "center", shape=(2,))
    deg = math.radians
    arm = np.array([0.9, 0.75, 0.4]) * d
    finger = np.array([0.4, 0.35]) * d
    limits = [[-170, 170]] * 3 + [[-160, 160]] * 4
    q0 = [deg(56.25), deg(-150.07), deg(93.82), deg(80), deg(-60), deg(-80), deg(60)]
    return ArmHand(arm, (finger, finger.copy()), palm_width=0.2 * d,
                   base=(c[0], c[1] - 2.0 * d, math.pi / 2),
                   joint_limits=np.radians(limits), initial_posture=q0,
                   link_radius=0.01 * d, fingertip_radius=0.025 * d)
