"""The gripper a grasp must fit (:class:`Gripper`) and what it can execute (:mod:`.fit`)."""

from .fit import (axis_distance, boundary_samples, finger_fit, fingertip_fit, lift_force,
                  pad_fit, squeeze_stable)
from .model import FINGERTIPS, NAMED_GRIPPERS, PARALLEL_JAW, Gripper

__all__ = ["Gripper", "NAMED_GRIPPERS", "PARALLEL_JAW", "FINGERTIPS", "boundary_samples",
           "pad_fit", "fingertip_fit", "finger_fit", "squeeze_stable",
           "axis_distance", "lift_force"]
