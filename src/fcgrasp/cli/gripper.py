"""The gripper options of ``synth`` and ``eval``: the hand a grasp must fit.

``--jaw W`` (a parallel-jaw gripper with pads ``W`` wide) or ``--finger-radius R``
(round fingertips) makes ``--max-opening D`` the gripper's widest opening and
adds ``--clearance C`` per side; ``--gripper NAME|FILE`` takes a named gripper
(``cornell``, ``cornell-crops``) or a JSON/TOML file of its attributes, which
the other options then override. Without any of them ``--max-opening`` is the
plain constraint of Section V on the contacts' distance.
"""

from __future__ import annotations

from .common import UsageError, number

__all__ = ["add_gripper_options", "gripper_from_args", "RANK_CHOICES"]

RANK_CHOICES = ("auto", "lift", "quality")


def add_gripper_options(p, *, prefix: str = "") -> None:
    """Add the gripper group to a parser (``--max-opening`` itself is the caller's)."""
    g = p.add_argument_group("gripper (the hand the grasp must fit)")
    g.add_argument("--gripper", metavar="NAME|FILE",
                   help=prefix + "a named gripper (cornell, cornell-crops) or a JSON/TOML file "
                   "of kind, max_opening, jaw, clearance, jaw_depth, finger_radius")
    g.add_argument("--jaw", type=number, metavar="W",
                   help="parallel-jaw gripper: pad width W; --max-opening is then its widest "
                   "opening")
    g.add_argument("--clearance", type=number, metavar="C",
                   help="room left each side before closing (pre-grasp opening = contact "
                   "distance + 2 C; default 0)")
    g.add_argument("--jaw-depth", type=number, metavar="T",
                   help="how far each jaw's body reaches behind its pad (default: W)")
    g.add_argument("--finger-radius", type=number, metavar="R",
                   help="round fingertips of radius R (no contact in a crevice narrower "
                   "than them)")
    g.add_argument("--rank", choices=RANK_CHOICES, default="auto",
                   help="how grasps the gripper can execute are chosen: lift (the least grip "
                   "force that lifts the object, among stable squeezes), quality (the best "
                   "m); auto: lift for images, quality for contour files")


def gripper_from_args(args):
    """The :class:`~fcgrasp.gripper.Gripper` the options give, or ``None``.

    Raises
    ------
    UsageError
        Naming the option, for a combination that does not make a gripper.
    """
    given = {k: getattr(args, k, None) for k in ("jaw", "clearance", "jaw_depth",
                                                 "finger_radius")}
    name = getattr(args, "gripper", None)
    if name is None and given["jaw"] is None and given["finger_radius"] is None:
        for key in ("clearance", "jaw_depth"):
            if given[key] is not None:
                raise UsageError(f"--{key.replace('_', '-')}: needs a gripper (--jaw, "
                                 "--finger-radius or --gripper)")
        if getattr(args, "rank", "auto") != "auto":
            raise UsageError("--rank: needs a gripper (--jaw, --finger-radius or --gripper)")
        return None
    import os

    from ..gripper import NAMED_GRIPPERS, Gripper
    from ..gripper.model import FINGERTIPS, PARALLEL_JAW

    if given["jaw"] is not None and given["finger_radius"] is not None:
        raise UsageError("--finger-radius: give either --jaw or --finger-radius, not both")
    if name is not None and name not in NAMED_GRIPPERS and not os.path.isfile(name):
        raise UsageError(f"--gripper: no named gripper or file {name!r} (named: "
                         f"{', '.join(NAMED_GRIPPERS)})")
    base = (Gripper.named(name) if name in NAMED_GRIPPERS else Gripper.from_file(name)) \
        if name is not None else None
    attrs = {} if base is None else base.to_dict()
    if given["jaw"] is not None:
        attrs.update(kind=PARALLEL_JAW, jaw=given["jaw"], finger_radius=0.0)
    if given["finger_radius"] is not None:
        attrs.update(kind=FINGERTIPS, finger_radius=given["finger_radius"], jaw=0.0,
                     jaw_depth=0.0)
    for key in ("clearance", "jaw_depth"):
        if given[key] is not None:
            attrs[key] = given[key]
    if getattr(args, "max_opening", None) is not None:
        attrs["max_opening"] = args.max_opening
    if getattr(args, "opening_goal", None) is not None:
        raise UsageError("--opening-goal: not with a gripper (it closes on the object)")
    attrs.setdefault("max_opening", None)
    attrs.setdefault("kind", PARALLEL_JAW if attrs.get("jaw") else FINGERTIPS)
    if attrs["kind"] == PARALLEL_JAW and given["jaw_depth"] is None and base is not None \
            and given["jaw"] is not None:
        attrs["jaw_depth"] = 0.0  # a new pad width: the default depth follows it
    return Gripper(**attrs)
