"""The Cornell scores on both shared sets, beside the baseline, with each setting moved.

Run:  python3 benchmarks/bench_cornell.py [DATA_DIR] [--quick]

DATA_DIR defaults to ../shared/data beside the repository (not shipped with
fcgrasp). Each row runs ``fcgrasp eval cornell`` on ``cornell/`` (with depth,
gripper ``cornell``: 100 px opening, 20 px jaws, 8 px clearance) and on
``cornell-crops/`` (RGB only, gripper ``cornell-crops``: 70/14/6 px), with one
setting changed from the defaults, and prints fcgrasp's rate and the
principal-axis baseline's on the same masks in the same run, with the 95%
bootstrap interval of their difference. The policy's order of terms was chosen
on the crops (README); the photos are the held-out set. The spread of the rows
says how much of a single number is the setting. ``--quick``: the defaults and
the ``quality`` rank only.
"""

from __future__ import annotations

import os
import sys

import numpy as np

from fcgrasp.evaluation import evaluate_cornell
from fcgrasp.gripper import Gripper

SETS = (("cornell", "cornell", True), ("cornell-crops", "cornell-crops", False))


def _rows(name):
    g = Gripper.named(name)
    wide = Gripper.parallel_jaw(max_opening=g.max_opening, jaw=1.25 * g.jaw,
                                clearance=g.clearance)
    narrow = Gripper.parallel_jaw(max_opening=g.max_opening, jaw=0.75 * g.jaw,
                                  clearance=g.clearance)
    return (("defaults (rank lift)", {}),
            ("rank quality", {"rank": "quality"}),
            ("jaw +25%", {"gripper": wide}),
            ("jaw -25%", {"gripper": narrow}),
            ("opening -20%", {"gripper": Gripper.parallel_jaw(
                max_opening=0.8 * g.max_opening, jaw=g.jaw, clearance=g.clearance)}),
            ("height threshold 7", {"height_threshold": 7.0}),
            ("height threshold 10", {"height_threshold": 10.0}),
            ("colour threshold 5", {"colour_threshold": 5.0}),
            ("colour threshold 7", {"colour_threshold": 7.0}),
            ("mu 0.3", {"mu": 0.3}),
            ("mu 0.5", {"mu": 0.5}),
            ("grasp height 0.4", {"grasp_height": 0.4}),     # depth only
            ("grasp height 0.6", {"grasp_height": 0.6}),
            ("whole object (height 0)", {"grasp_height": 0.0}))


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    quick = "--quick" in sys.argv
    data = args[0] if args else os.path.join(os.path.dirname(os.path.abspath(__file__)), "..",
                                             "..", "shared", "data")
    print(f"{'set':14s} {'setting':22s} {'fcgrasp':>8s} {'baseline':>9s} {'difference 95%':>17s} "
          f"{'FC':>5s} {'ms':>6s}   (target: >= 85% and >= baseline + 15 points)")
    for folder, gname, depth in SETS:
        path = os.path.join(data, folder)
        if not os.path.isdir(path):
            print(f"{folder}: not found at {path}")
            continue
        ours = []
        rows = _rows(gname)
        for label, options in (rows[:2] if quick else rows):
            if "grasp_height" in options and not depth:
                continue    # the grasp height cuts objects by their depth
            kw = {"gripper": Gripper.named(gname), "use_depth": depth, **options}
            rep = evaluate_cornell(path, progress=False, **kw)
            lo, hi = rep.difference_interval
            ours.append(rep.success_rate)
            print(f"{folder:14s} {label:22s} {rep.success_rate:8.1%} {rep.baseline_rate:9.1%} "
                  f"[{lo:+6.1%}, {hi:+6.1%}] {rep.force_closure_rate:5.0%} "
                  f"{rep.median_ms:6.1f}", flush=True)
        moved = np.array(ours[2:])
        if moved.size:
            print(f"{folder:14s} {'settings moved':22s} {moved.min():.1%} to {moved.max():.1%}, "
                  f"mean {moved.mean():.1%}")


if __name__ == "__main__":
    main()
