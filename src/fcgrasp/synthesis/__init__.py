"""Grasp synthesis: the control loop from one or many starts, and a brute-force baseline."""

from .brute_force import brute_force
from .result import Grasp
from .synthesize import (DEFAULT_STARTS, DEFAULT_TARGET_QUALITY, StartsResult, run_starts,
                         spread_starts, synthesize)

__all__ = ["Grasp", "synthesize", "run_starts", "StartsResult", "spread_starts", "brute_force", "DEFAULT_STARTS",
           "DEFAULT_TARGET_QUALITY"]
