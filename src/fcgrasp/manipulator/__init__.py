"""The arm-hand manipulator of Section VII: reaching a grasp while it is being synthesised.

* :class:`ArmHand` -- a planar arm with a palm and two fingers (a kinematic
  tree), its forward kinematics and the fingertip Jacobians of eq. (22)
  (pure functions in :mod:`~fcgrasp.manipulator.kinematics`);
  :func:`default_robot` sizes and places one for an object; robot files
  (JSON/TOML) through :func:`load_robot`.
* :class:`ReachingLaw` -- the reaching law of eq. (23)-(28), bounded where
  ``A A^T -> 0``, with joint-speed and joint-position limits.
* :func:`reach` -- the synchronised simulation (the arm pursues the contacts
  while the synthesis moves them) and the sequential baseline;
  :func:`reach_moving` -- the same on a moving or deforming object, with the
  tracker in the loop. Results are :class:`ReachResult` values with a status
  (:mod:`~fcgrasp.manipulator.results`); a rigidly moving object is
  :func:`~fcgrasp.geometry.motion.rigid_motion` (re-exported here).
"""

from ..geometry.motion import rigid_motion
from .files import ROBOT_KEYS, load_robot, robot_from_dict
from .kinematics import fingertip_jacobians, fingertips, link_points, stacked_jacobian
from .reaching import METRICS, ReachingLaw, lyapunov, reaching_velocity
from .results import REACH_STATUSES, ReachResult, ReachRun
from .robot import ArmHand, default_robot
from .simulation import reach, reach_moving, reach_targets

__all__ = ["ArmHand", "default_robot", "load_robot", "robot_from_dict", "ROBOT_KEYS",
           "ReachingLaw", "METRICS", "reaching_velocity", "lyapunov", "reach", "reach_moving",
           "reach_targets", "rigid_motion", "ReachResult", "ReachRun", "REACH_STATUSES",
           "link_points", "fingertips", "fingertip_jacobians", "stacked_jacobian"]
