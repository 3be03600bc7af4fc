"""How much the Cornell score depends on the settings: the evaluation re-run with each one moved.

Run:  python3 benchmarks/bench_cornell.py [CORNELL_DIR]

CORNELL_DIR defaults to ../shared/data/cornell beside the repository (not shipped
with fcgrasp). Each row is ``fcgrasp eval cornell DIR`` with one setting changed
from the defaults (d_max = 100 px, centre 0.5 R, depth on, height threshold 8,
colour threshold 6 noise levels). The issue's target is >= 85% with a sensible
d_max; the spread of the rows says how much of a single number is luck.
"""

from __future__ import annotations

import os
import sys

import numpy as np

from fcgrasp.evaluation import evaluate_cornell

ROWS = (
    ("defaults", {}),
    ("height threshold 7", {"height_threshold": 7.0}),
    ("height threshold 10", {"height_threshold": 10.0}),
    ("colour threshold 5", {"colour_threshold": 5.0}),
    ("colour threshold 7", {"colour_threshold": 7.0}),
    ("d_max 80 px", {"max_opening": 80.0}),
    ("d_max 120 px", {"max_opening": 120.0}),
    ("centre 0.4 R", {"center": 0.4}),
    ("centre 0.6 R", {"center": 0.6}),
    ("no depth", {"use_depth": False}),
)


def main():
    folder = sys.argv[1] if len(sys.argv) > 1 else os.path.join(
        os.path.dirname(os.path.abspath(__file__)), "..", "..", "shared", "data", "cornell")
    if not os.path.isdir(folder):
        print(f"no Cornell photos at {folder}: pass the folder")
        return
    print(f"{'setting':22s} {'success':>8s} {'force closure':>14s} {'ms/image':>9s}"
          "   (target: success >= 85%, < 100 ms)")
    rates = []
    for name, options in ROWS:
        kw = {"max_opening": 100.0, **options}
        rep = evaluate_cornell(folder, progress=False, **kw)
        rates.append(rep.success_rate)
        print(f"{name:22s} {rep.success_rate:8.0%} {rep.force_closure_rate:14.0%} "
              f"{rep.median_ms:9.1f}", flush=True)
    moved = np.array(rates[1:-1])  # the one-setting moves, depth kept
    print(f"one setting moved (depth on): {moved.min():.0%} to {moved.max():.0%}, "
          f"mean {moved.mean():.1%}")


if __name__ == "__main__":
    main()
