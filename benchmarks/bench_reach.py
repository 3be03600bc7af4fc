"""Reaching with the hand it has (issue 14): synchronised vs sequential, clearance, wall time.

Shapes: ellipses, superellipses, stars, the phone and three MPEG-7 silhouettes
(``../shared/data/mpeg7``, skipped if absent), each with the default robot.
Prints one row per shape: status, time to grasp synchronised / sequential (simulated
seconds), the minimum clearance, wall seconds per simulated second.

    PYTHONPATH=src python3 benchmarks/bench_reach.py
"""

from __future__ import annotations

import pathlib
import time

import fcgrasp
from fcgrasp.manipulator import reach
from fcgrasp.shapes import ellipse, phone_outline, star, superellipse

MU = 0.364
MPEG7 = pathlib.Path(__file__).resolve().parents[2] / "shared" / "data" / "mpeg7"


def shapes():
    out = {"ellipse 2x1.1": ellipse(2.0, 1.1), "ellipse 3x2 turned": ellipse(3.0, 2.0, angle=0.3),
           "superellipse 2x1": superellipse(2.0, 1.0), "superellipse 1.5x1 n=6":
           superellipse(1.5, 1.0, exponent=6.0), "star 5": star(), "star 6 r=2":
           star(lobes=6, radius=2.0, amplitude=0.15),
           "phone": fcgrasp.Contour.from_points(phone_outline(), harmonics=32)}
    if MPEG7.is_dir():
        from fcgrasp.io.inputs import load_contour

        for path in sorted(MPEG7.glob("*"))[:3]:
            try:
                out[f"mpeg7 {path.stem}"] = load_contour(str(path))
            except ValueError as exc:
                print(f"skip {path.name}: {exc}")
    else:
        print(f"MPEG-7 silhouettes not found at {MPEG7}: skipped")
    return out


def main():
    rows, faster, reached, clear = [], 0, 0, 0
    print(f"{'shape':26s} {'status':10s} {'sync s':>7s} {'seq s':>7s} {'min clear':>9s} "
          f"{'wall/sim':>8s}")
    items = shapes()
    for name, c in items.items():
        t0 = time.perf_counter()
        r = reach(c, mu=MU)
        wall = time.perf_counter() - t0
        sim = r.synchronised.t[-1] + (r.sequential.t[-1] if r.sequential is not None else 0.0)
        a, b = r.time_to_grasp_s, r.sequential_time_to_grasp_s
        mc = r.synchronised.min_clearance
        reached += r.reached
        clear += mc is not None and mc > 0
        faster += a is not None and b is not None and a < b
        print(f"{name:26s} {r.status:10s} {a if a is not None else float('nan'):7.2f} "
              f"{b if b is not None else float('nan'):7.2f} "
              f"{mc if mc is not None else float('nan'):9.4f} {wall / max(sim, 1e-9):8.2f}",
              flush=True)
    n = len(items)
    print(f"reached {reached}/{n}, min clearance > 0 {clear}/{n}, synchronised faster "
          f"{faster}/{n} (target >= 80%)")


if __name__ == "__main__":
    main()
