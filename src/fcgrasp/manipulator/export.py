"""A reach's trajectory for another simulator: joint angles and fingertips per tick.

Columns (CSV, one row a tick) or arrays (NPZ): ``t`` (s), one joint angle per
joint in the robot file's order (radians; CSV header ``q_<joint>``), the
fingertip centres of finger 1 and finger 2 (``f1_x, f1_y, f2_x, f2_y``: by
*finger*, not by contact), and ``clearance`` (the smallest over the capsules,
``inf`` without collision terms). Conventions: ``docs/conventions.md``.
"""

from __future__ import annotations

import os

import numpy as np

__all__ = ["TRAJECTORY_SUFFIXES", "trajectory_arrays", "write_trajectory"]

#: Suffixes ``--trajectory`` writes.
TRAJECTORY_SUFFIXES = (".csv", ".npz")


def trajectory_arrays(result) -> dict:
    """``t (T,)``, ``q (T, nq)``, ``fingertips (T, 2, 2)`` (finger order), ``clearance (T,)``,
    ``joint_names (nq,)`` of the synchronised run."""
    run = result.synchronised
    tips = np.empty_like(run.fingertips)
    for contact, finger in enumerate(run.fingers):
        tips[:, finger] = run.fingertips[:, contact]
    clear = run.clearance if run.clearance is not None else np.full(run.t.shape, np.inf)
    return {"t": np.asarray(run.t), "q": np.asarray(run.q), "fingertips": tips,
            "clearance": np.asarray(clear), "joint_names": np.array(result.robot.joint_names)}


def write_trajectory(result, path) -> None:
    """Write :func:`trajectory_arrays` to ``path`` (``.csv`` or ``.npz``, by its suffix)."""
    path = os.fspath(path)
    suffix = os.path.splitext(path)[1].lower()
    if suffix not in TRAJECTORY_SUFFIXES:
        raise ValueError(f"trajectory: expected a .csv or .npz file, got {path!r}")
    a = trajectory_arrays(result)
    if suffix == ".npz":
        np.savez(path, **a)
        return
    header = ["t"] + [f"q_{n}" for n in a["joint_names"]] + ["f1_x", "f1_y", "f2_x", "f2_y",
                                                               "clearance"]
    table = np.column_stack([a["t"], a["q"], a["fingertips"].reshape(-1, 4), a["clearance"]])
    np.savetxt(path, table, delimiter=",", header=",".join(header), comments="", fmt="%.10g")
