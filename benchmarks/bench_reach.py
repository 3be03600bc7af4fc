"""Reaching with the hand it has (issue 14): synchronised vs sequential, clearance, wall time.

Shapes: ellipses, superellipses, stars, the phone and three MPEG-7 silhouettes
(``../shared/data/mpeg7``, skipped if absent), each with the default robot.
Prints one row per shape: status, time to grasp synchronised / sequential (simulated
seconds; each scheme at the candidate grasp it reaches first), the synchronised grasp's
synthesis time ``T_syn`` (the most the synchronised scheme can gain: with ``T_syn = 0`` the
two schemes are the same loop), whether the sequential baseline went for the same grasp,
the minimum clearance the reach reports, the minimum clearance checked
independently at every tick of the synchronised run (links, palm and fingers; and the
fingertips, which touch at the end: at least minus the tolerance), and the wall seconds
of the whole ``reach`` call (the grasp search, every candidate's simulation, both
schemes) per simulated second of the two runs reported; then a summary of the issue's
targets.

The independent check measures each capsule's segment against the *exact* shape: the
analytic curves sampled at 8192 points (their Fourier series are exact to 1e-14), the
phone's own outline points, the MPEG-7 silhouette's traced pixel outline -- not the
fitted contour's 512-point polygon the collision terms use -- by plain segment-to-edge
distances and crossing tests in numpy (not the compiled kernel).

The issue's targets are read on this first table: the reach a user gets,
``reach(contour, mu=MU)``, each scheme at its fastest candidate (the hand's straddle seeds
among them, often a grasp already at the reach's quality: ``T_syn = 0``, nothing to gain).

A second table is the paper's setting (Section VII, Fig. 8): ONE synthesis started at
arbitrary contact points -- for a hand, the contour points nearest the default robot's
initial fingertips (:func:`fcgrasp.tracking.nearest_arc_length`) -- run by
``reach(contour, mu=MU, start=...)`` with the default reach's law and constraints (the
hand's contact opening), the synchronised arm pursuing its moving contacts and the
sequential one waiting for its end, both on that grasp; the gain ``seq - sync`` is the
synthesis time melted into the reach. Same columns (``gain`` and ``start`` for ``seq
grasp``; the exact clearances over both runs); a start from which the synthesis gives the
hand no grasp is a row ``unreachable`` with that synthesis's status and reason.

    PYTHONPATH=src python3 benchmarks/bench_reach.py [--classes] [--paper]

``--classes``: instead of the shapes above, the first silhouette of every one of the 27
MPEG-7 classes (``Glas-1``, ``Heart-1``, ``apple-1``, ...): how the reach does on shapes
nobody chose for it (the three silhouettes above are all glasses, the first three files).
``--paper``: the second table alone.
"""

from __future__ import annotations

import argparse
import pathlib
import time

import numpy as np
from matplotlib.path import Path

import fcgrasp
from fcgrasp.manipulator import default_robot, reach
from fcgrasp.manipulator.clearance import capsules
from fcgrasp.shapes import ellipse, phone_outline, star, superellipse
from fcgrasp.tracking import nearest_arc_length

MU = 0.364
MPEG7 = pathlib.Path(__file__).resolve().parents[2] / "shared" / "data" / "mpeg7"
EXACT_POINTS = 8192


def shapes():
    """``name -> (contour, exact outline (M, 2))``."""
    analytic = {"ellipse 2x1.1": ellipse(2.0, 1.1), "ellipse 3x2 turned": ellipse(3.0, 2.0, angle=0.3),
                "superellipse 2x1": superellipse(2.0, 1.0), "superellipse 1.5x1 n=6":
                superellipse(1.5, 1.0, exponent=6.0), "star 5": star(), "star 6 r=2":
                star(lobes=6, radius=2.0, amplitude=0.15)}
    out = {name: (c, c.sample(EXACT_POINTS)) for name, c in analytic.items()}
    phone = phone_outline()
    out["phone"] = (fcgrasp.Contour.from_points(phone, harmonics=32), phone)
    if MPEG7.is_dir():
        _add_silhouettes(out, sorted(MPEG7.glob("*"))[:3])
    else:
        print(f"MPEG-7 silhouettes not found at {MPEG7}: skipped")
    return out


def _add_silhouettes(out, paths):
    """Add ``"mpeg7 NAME" -> (contour, traced outline)`` of each silhouette to ``out``."""
    from fcgrasp.images.pipeline import contour_from_image

    for path in paths:
        try:
            found = contour_from_image(str(path))
        except ValueError as exc:
            print(f"skip {path.name}: {exc}")
            continue
        out[f"mpeg7 {path.stem}"] = (found.contour, np.asarray(found.outline, dtype=float))


def _point_segment(p, a, b):
    """Distances of points p (..., 2) from segments a b (..., 2)."""
    ab = b - a
    den = np.sum(ab * ab, axis=-1)
    t = np.where(den > 0, np.sum((p - a) * ab, axis=-1) / np.where(den > 0, den, 1.0), 0.0)
    t = np.clip(t, 0.0, 1.0)
    return np.linalg.norm(p - (a + t[..., None] * ab), axis=-1)


def _cross(o, a, b):
    return (a[..., 0] - o[..., 0]) * (b[..., 1] - o[..., 1]) - \
        (a[..., 1] - o[..., 1]) * (b[..., 0] - o[..., 0])


def exact_clearances(robot, qs, outline):
    """Each capsule's clearance (T, C) from the closed polygon ``outline``; ``-inf`` where the
    segment crosses the boundary or has an end inside."""
    poly = Path(np.vstack([outline, outline[:1]]), closed=True)
    e0, e1 = outline, np.roll(outline, -1, axis=0)
    out = []
    for q in qs:
        _, a, b, radius, _ = capsules(robot, q)
        A, B = a[:, None, :], b[:, None, :]
        P0, P1 = e0[None], e1[None]
        d = np.minimum.reduce([_point_segment(A, P0, P1), _point_segment(B, P0, P1),
                               _point_segment(P0, A, B), _point_segment(P1, A, B)])
        d = d.min(axis=1)
        d1, d2 = _cross(P0, P1, A), _cross(P0, P1, B)
        d3, d4 = _cross(A, B, P0), _cross(A, B, P1)
        crossing = (((d1 > 0) != (d2 > 0)) & ((d3 > 0) != (d4 > 0))).any(axis=1)
        inside = poly.contains_points(a) | poly.contains_points(b)
        out.append(np.where(crossing | inside, -np.inf, d - radius))
    return np.array(out)


def classes():
    """``name -> (contour, traced outline)`` for the first silhouette of each MPEG-7 class."""
    out = {}
    if not MPEG7.is_dir():
        print(f"MPEG-7 silhouettes not found at {MPEG7}: nothing to run")
        return out
    names = sorted({p.name.rsplit("-", 1)[0] for p in MPEG7.glob("*-*")})
    _add_silhouettes(out, [min(MPEG7.glob(f"{name}-*"),
                               key=lambda p: int(p.stem.rsplit("-", 1)[1])) for name in names])
    return out


HEADER = (f"{'shape':24s} {'status':9s} {'sync s':>7s} {'seq s':>7s} {'faster':>6s} "
          f"{'T_syn':>5s} {{}} "
          f"{'min clear':>9s} {'exact links':>11s} {'exact tips':>10s} {'tol':>7s} "
          f"{'wall/sim':>8s}")


def _nan(v):
    return float("nan") if v is None else v


def user_table(items):
    """The reach a user gets, ``reach(contour, mu=MU)``: one row per shape, then the issue's
    targets (read on this table)."""
    print("the reach a user gets: reach(contour, mu) (its candidates, each scheme's fastest)")
    print(HEADER.format(f"{'seq grasp':>9s}"))
    reached = clear = faster = tied = slower = 0
    for name, (c, outline) in items.items():
        t0 = time.perf_counter()
        r = reach(c, mu=MU)
        wall = time.perf_counter() - t0
        sim = r.synchronised.t[-1] + (r.sequential.t[-1] if r.sequential is not None else 0.0)
        a, b = r.time_to_grasp_s, r.sequential_time_to_grasp_s
        mc = r.synchronised.min_clearance
        ex = exact_clearances(r.robot, r.synchronised.q, outline)
        links, tips = float(ex[:, :-2].min()), float(ex[:, -2:].min())
        ok_clear = r.reached and links > 0.0 and tips > -r.tolerance and mc is not None \
            and mc > 0.0
        quicker = a is not None and b is not None and a < b
        tied += r.reached and r.synchronised.synthesis_time_s == 0.0
        slower += a is not None and b is not None and a > b
        reached += r.reached
        clear += ok_clear
        faster += quicker
        own = "same" if r.sequential_grasp is r.grasp else "other"
        print(f"{name:24s} {r.status:9s} {_nan(a):7.2f} "
              f"{_nan(b):7.2f} {'yes' if quicker else 'no':>6s} "
              f"{r.synchronised.synthesis_time_s:5.2f} {own:>9s} "
              f"{_nan(mc):9.4f} {links:11.4f} {tips:10.4f} "
              f"{r.tolerance:7.4f} {wall / max(sim, 1e-9):8.2f}", flush=True)
    n = len(items)
    print(f"targets: reached {reached}/{n} (target {n}/{n}: {'met' if reached == n else 'NOT met'}); "
          f"min clearance > 0, exact, {clear}/{n} (target {n}/{n}: "
          f"{'met' if clear == n else 'NOT met'}); synchronised faster {faster}/{n} "
          f"(target >= 80%: {'met' if faster >= 0.8 * n else 'NOT met'}); of the others, "
          f"{tied} reached with T_syn = 0 (the two schemes are one loop), {slower} slower")
    print("(the issue's targets are read on this table: the reach a user gets)")


def nearest_start(contour, robot):
    """Perimeter fractions of the contour points nearest the robot's initial fingertips
    (finger 1's first): the paper's arbitrary start for a hand."""
    s = nearest_arc_length(contour, robot.fingertips())
    return tuple(float(v) for v in np.mod(s / contour.length, 1.0))


def paper_table(items):
    """Section VII's comparison: one synthesis from the contour points nearest the default
    robot's fingertips, both schemes on it; one row per shape, then a summary."""
    print("paper's setting (Section VII): one synthesis from the contour points nearest the "
          "fingertips, both schemes on it; gain = seq - sync; exact clearances over both runs")
    print(HEADER.format(f"{'gain':>5s} {'start':>11s}"))
    faster = reached = clear = no_grasp = 0
    excess = []
    nan = float("nan")
    for name, (c, outline) in items.items():
        robot = default_robot(c)  # the robot reach(contour) places for the object
        start = nearest_start(c, robot)
        t0 = time.perf_counter()
        r = reach(c, mu=MU, robot=robot, start=start)
        wall = time.perf_counter() - t0
        sync, seq = r.synchronised, r.sequential
        sim = sync.t[-1] + seq.t[-1]
        if r.status == "unreachable":  # no grasp from this start: reach's verdict is that
            no_grasp += 1               # start's own synthesis (its runs aim at its pair)
            print(f"{name:24s} {r.status:11s} {'':35s}{start[0]:5.3f},{start[1]:5.3f}\n"
                  f"  {name}: {r.reason}", flush=True)
            continue
        a, b = r.time_to_grasp_s, r.sequential_time_to_grasp_s
        ex = np.vstack([exact_clearances(r.robot, run.q, outline) for run in (sync, seq)])
        links, tips = float(ex[:, :-2].min()), float(ex[:, -2:].min())
        mc = None if sync.min_clearance is None or seq.min_clearance is None else \
            min(sync.min_clearance, seq.min_clearance)
        quicker = a is not None and b is not None and a < b
        reached += r.reached
        faster += quicker
        clear += r.reached and links > 0.0 and tips > -r.tolerance and mc is not None \
            and mc > 0.0
        gain = b - a if a is not None and b is not None else nan
        t_syn = sync.synthesis_time_s
        if a is not None and b is not None:
            excess.append(gain - t_syn)
        print(f"{name:24s} {r.status:9s} {_nan(a):7.2f} {_nan(b):7.2f} "
              f"{'yes' if quicker else 'no':>6s} {t_syn:5.2f} {gain:5.2f} "
              f"{start[0]:5.3f},{start[1]:5.3f} {_nan(mc):9.4f} {links:11.4f} {tips:10.4f} "
              f"{r.tolerance:7.4f} {wall / max(sim, 1e-9):8.2f}", flush=True)
        for run in (sync, seq):
            if not run.reached:
                print(f"  {name}, {run.scheme}: {run.status}, {run.reason}")
    n = len(items)
    spread = f"gain - T_syn in [{min(excess):+.2f}, {max(excess):+.2f}] s" if excess else ""
    print(f"paper's setting: synchronised faster {faster}/{n} (reached {reached}/{n}, "
          f"{no_grasp} without a grasp from the start; min clearance > 0 on both runs, exact, "
          f"{clear}/{n}; {spread} where both schemes reached); Section VII's comparison, "
          "not the issue's target (read on the first table: the reach a user gets)")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--classes", action="store_true",
                        help="the first silhouette of every MPEG-7 class instead")
    parser.add_argument("--paper", action="store_true",
                        help="only the paper's setting (one synthesis from the points nearest "
                             "the fingertips)")
    args = parser.parse_args()
    items = classes() if args.classes else shapes()
    if not args.paper:
        user_table(items)
        print()
    paper_table(items)


if __name__ == "__main__":
    main()
