"""Robot files: an :class:`~fcgrasp.manipulator.ArmHand` described in JSON or TOML.

A robot file is one object (JSON) or one table (TOML) with these keys; lengths
in the object's units, angles in degrees (``docs/conventions.md``)::

    {
      "arm_lengths": [5.4, 4.5, 2.4],             # required: base to wrist, positive
      "finger_lengths": [[1.5, 1.2], [1.5, 1.2]], # required: finger 1, finger 2
                                                  #   (one list: the same for both)
      "palm_width": 1.2,                          # or "palm_offsets": [[x, y], [x, y]]
      "base": [0.0, -12.0],                       # default [0, 0]
      "base_angle_deg": 90,                       # default 0 (the arm along +x)
      "joint_limits_deg": [[-170, 170], ...],     # one [low, high] per joint (null: no
                                                  #   bound); default none
      "initial_posture_deg": [70, -135, 65, 35, -35, -35, 35],
      "max_joint_speed_deg_s": 115,               # default 2 rad/s
      "link_radius": 0.12,                        # capsules of links, palm, fingers;
                                                  #   default 0.1 of the shortest finger link
      "fingertip_radius": 0.15                    # default the link radius
    }

The joints are ordered ``[arm, finger 1, finger 2]`` (eq. (22)). A missing,
non-positive or non-numeric length, a list of the wrong size, an unknown key,
limits that exclude the initial posture or a singular initial posture raise a
``ValueError`` that names the key.
"""

from __future__ import annotations

import json
import math
import numbers
import os

from .robot import DEFAULT_MAX_JOINT_SPEED, ArmHand, validate

__all__ = ["load_robot", "robot_from_dict", "ROBOT_KEYS", "ROBOT_SUFFIXES"]

#: Keys a robot file may have.
ROBOT_KEYS = ("arm_lengths", "finger_lengths", "palm_width", "palm_offsets", "base",
              "base_angle_deg", "joint_limits_deg", "initial_posture_deg",
              "max_joint_speed_deg_s", "link_radius", "fingertip_radius")
#: Suffixes read as robot files.
ROBOT_SUFFIXES = (".json", ".toml")

_NAMES = {"joint_limits": "joint_limits_deg", "initial_posture": "initial_posture_deg",
          "max_joint_speed": "max_joint_speed_deg_s"}
#: The deepest nesting a robot field may have (``joint_limits_deg``: a list of pairs).
_MAX_DEPTH = 2


def _depth(value) -> int:
    """How deeply ``value`` nests lists (0 for a number); iterative, so that no nesting can
    exhaust the stack. Stops counting past :data:`_MAX_DEPTH`."""
    deepest, stack = 0, [(value, 0)]
    while stack:
        v, d = stack.pop()
        deepest = max(deepest, d)
        if d > _MAX_DEPTH:
            break
        if isinstance(v, (list, tuple)):
            stack.extend((x, d + 1) for x in v)
        elif isinstance(v, dict):
            stack.extend((x, d + 1) for x in v.values())
    return deepest


def _numeric(value, name):
    """Reject booleans, strings and nested non-numbers before numpy turns them into floats."""
    if isinstance(value, bool) or isinstance(value, str):
        raise ValueError(f"{name}: expected numbers, got {value!r}")
    if isinstance(value, (list, tuple)):
        for v in value:
            _numeric(v, name)
        return
    if value is not None and not isinstance(value, numbers.Real):
        raise ValueError(f"{name}: expected numbers, got {value!r}")


def robot_from_dict(doc, *, source: str = "robot") -> ArmHand:
    """An :class:`ArmHand` from a robot file's parsed content.

    Parameters
    ----------
    doc : dict
        The keys of :data:`ROBOT_KEYS` (module docstring).
    source : str
        Where it came from, for messages.

    Returns
    -------
    ArmHand

    Raises
    ------
    ValueError
        Naming the key (see the module docstring).

    Examples
    --------
    >>> from fcgrasp.manipulator import robot_from_dict
    >>> r = robot_from_dict({"arm_lengths": [2, 1.5, 1], "finger_lengths": [0.6, 0.5],
    ...                      "base": [0, -4], "base_angle_deg": 90,
    ...                      "initial_posture_deg": [20, -40, 20, 30, -30, -30, 30]})
    >>> r.nq, r.finger_lengths[1].tolist()
    (7, [0.6, 0.5])
    """
    if not isinstance(doc, dict):
        raise ValueError(f"{source}: expected an object of robot fields, got "
                         f"{type(doc).__name__}")
    unknown = sorted(set(doc) - set(ROBOT_KEYS))
    if unknown:
        raise ValueError(f"{unknown[0]}: unknown robot field; expected "
                         f"{', '.join(ROBOT_KEYS)}")
    for key in ROBOT_KEYS:
        if key in doc and _depth(doc[key]) > _MAX_DEPTH:
            raise ValueError(f"{key}: nested too deeply; expected a number, a list of numbers "
                             "or a list of [low, high] pairs")
    for key in ROBOT_KEYS:
        if key in doc:
            _numeric(doc[key], key)
    for key in ("arm_lengths", "finger_lengths"):
        if key not in doc:
            raise ValueError(f"{key}: missing; a robot file needs arm_lengths and "
                             "finger_lengths")
    fingers = doc["finger_lengths"]
    if isinstance(fingers, (list, tuple)) and fingers \
            and all(isinstance(v, numbers.Real) for v in fingers):
        fingers = [list(fingers), list(fingers)]  # one list: the same for both fingers
    base = doc.get("base", [0.0, 0.0])
    if not isinstance(base, (list, tuple)) or len(base) != 2:
        raise ValueError(f"base: expected [x, y], got {base!r}")
    angle = doc.get("base_angle_deg", 0.0)
    if not isinstance(angle, numbers.Real) or not math.isfinite(angle):
        raise ValueError(f"base_angle_deg: expected a number, got {angle!r}")
    speed = doc.get("max_joint_speed_deg_s", math.degrees(DEFAULT_MAX_JOINT_SPEED))
    limits = doc.get("joint_limits_deg")
    if isinstance(limits, (list, tuple)):  # null bounds are open
        limits = [[-math.inf if p[0] is None else p[0], math.inf if p[1] is None else p[1]]
                  if isinstance(p, (list, tuple)) and len(p) == 2 else p for p in limits]
    fields = validate(doc["arm_lengths"], fingers, palm_offsets=doc.get("palm_offsets"),
                      palm_width=doc.get("palm_width"),
                      base=[base[0], base[1], math.radians(angle)],
                      joint_limits=limits,
                      initial_posture=doc.get("initial_posture_deg"),
                      max_joint_speed=speed, link_radius=doc.get("link_radius"),
                      fingertip_radius=doc.get("fingertip_radius"),
                      names=_NAMES, scale=math.pi / 180.0)
    return ArmHand(fields["arm_lengths"], fields["finger_lengths"],
                   palm_offsets=fields["palm_offsets"], base=fields["base"],
                   joint_limits=fields["joint_limits"],
                   initial_posture=fields["initial_posture"],
                   max_joint_speed=fields["max_joint_speed"],
                   link_radius=fields["link_radius"],
                   fingertip_radius=fields["fingertip_radius"])


def load_robot(path) -> ArmHand:
    """Read a robot file (``.json`` or ``.toml``); see the module docstring.

    Parameters
    ----------
    path : str or path-like

    Returns
    -------
    ArmHand

    Raises
    ------
    ValueError
        If the file is missing, unreadable, not JSON/TOML, or describes no valid robot.
    """
    path = os.fspath(path)
    suffix = os.path.splitext(path)[1].lower()
    if suffix not in ROBOT_SUFFIXES:
        raise ValueError(f"robot: unsupported file type {suffix!r}, expected one of "
                         f"{', '.join(ROBOT_SUFFIXES)}")
    if not os.path.isfile(path):
        raise ValueError(f"robot: no such file {path!r}")
    try:
        with open(path, "rb") as fh:
            data = fh.read()
        text = data.decode("utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise ValueError(f"robot: cannot read {path!r} ({type(exc).__name__})") from None
    if suffix == ".json":
        try:
            doc = json.loads(text)
        except json.JSONDecodeError as exc:
            raise ValueError(f"robot: {path!r} is not valid JSON (line {exc.lineno}: "
                             f"{exc.msg})") from None
        except RecursionError:  # the parsers recurse per level of nesting
            raise ValueError(f"robot: {path!r} is nested too deeply to be a robot file") from None
    else:
        import tomllib

        try:
            doc = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise ValueError(f"robot: {path!r} is not valid TOML ({exc})") from None
        except RecursionError:
            raise ValueError(f"robot: {path!r} is nested too deeply to be a robot file") from None
    try:
        return robot_from_dict(doc, source=f"robot {path!r}")
    except ValueError as exc:
        raise ValueError(f"robot {os.path.basename(path)}: {exc}") from None
