"""Speed of grasp synthesis by control, against the paper and a brute-force search.

Run:  python3 benchmarks/bench_synthesis.py [--quick]

Prints, on the same contours (an exact ellipse and a phone-like EFD outline with
H = 16, 32, 64):
1. microseconds per control iteration, one pair and per pair in a batch;
2. time from a random start to force closure (alpha = 20 deg, m >= 0.5), median and p90;
3. the multi-start best grasp against a brute-force search over all pairs of N = 256 and
   1024 arc-length samples, with the speed ratio;
4. the same under the maximal-opening constraint on the pen of Fig. 6 (10 x 1, d_max = 3),
   against the unconstrained run and the brute force filtered by opening;
5. the in-process cost of one ``fcgrasp.synthesize`` call (single start, 32 starts, the
   default search) next to its compiled kernels alone, on the H = 32 phone and the ellipse.
6. three fingers (issue 16) on the phone, the triangle and a star: single random starts to
   force closure, the multi-start grasp (its exact end-game), the search of the last stop
   (the fine soft-min stages instead) and the brute force over all triples of N = 128
   samples, with qualities and the time ratio.
The paper's figure is 1/2500 s = 400 us per iteration (Matlab, Intel i3 2.13 GHz).
Timings are wall-clock medians on this machine (in process, compiled kernels warmed up).
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

import fcgrasp
from fcgrasp._kernels.grasp import run_assess, run_checked, run_one
from fcgrasp._kernels.law import CONVERGED, TRAJECTORY_COLUMNS, run_batch, run_pair, with_fields
from fcgrasp.closure.constraints import MaxOpening
from fcgrasp.closure.problem import Problem
from fcgrasp.synthesis.starts import default_starts, spread_starts
from fcgrasp.synthesis.synthesize import REFINE_THETA
from fcgrasp.shapes import ellipse, pen, phone_outline

MU = 0.364
PAPER_US_PER_ITER = 1e6 / 2500
EMPTY = np.empty((0, 5))


def problem(c, law, target_quality, constraints=()):
    """The compiled problem of a run on contour ``c``: the one synthesis uses."""
    return Problem.build(mu=MU, law=law, target_quality=target_quality,
                         constraints=constraints).kernel(c)


def polygon(vertices, per_edge):
    """Points along the edges of a polygon, ``per_edge`` per edge."""
    v = np.asarray(vertices, dtype=float)
    t = np.arange(per_edge) / per_edge
    return np.vstack([v[i] + np.outer(t, v[(i + 1) % len(v)] - v[i]) for i in range(len(v))])


def contours():
    pts = phone_outline()
    out = {"ellipse 3x2 (exact)": ellipse(3.0, 2.0)}
    for h in (16, 32, 64):
        out[f"phone EFD H={h}"] = fcgrasp.Contour.from_points(pts, harmonics=h)
    return out


def polygons():
    k = np.arange(5)
    return {"triangle, 180 points": fcgrasp.Contour.from_points(
                polygon([[0, 0], [4, 0], [1, 3]], 60)),
            "pentagon, 200 points": fcgrasp.Contour.from_points(
                polygon(np.column_stack([np.cos(2 * np.pi * k / 5), np.sin(2 * np.pi * k / 5)]),
                        40))}


#: The calls of section 5: label, keywords of ``synthesize``, target (us, H = 32 phone).
CALLS = (("single start (0.1, 0.6)", {"start": (0.1, 0.6)}, 15.0),
         ("32 starts", {"starts": 32}, 100.0),
         ("default (16 + seeds)", {}, None))


def median_us(fn, loops, inner=20):
    """Median over ``loops`` of the mean microseconds of ``inner`` calls of ``fn``."""
    fn()
    times = np.empty(loops)
    for k in range(loops):
        t = time.perf_counter()
        for _ in range(inner):
            fn()
        times[k] = (time.perf_counter() - t) / inner * 1e6
    return float(np.median(times))


def kernels_only(c, kw):
    """The compiled calls ``synthesize(c, mu=MU, **kw)`` makes, as a function: the run(s)
    and the check of the reported pair on the input outline (if any; one call with the run
    for a single start)."""
    base = Problem.build(mu=MU)
    outline, curve, length = c.outline, c.curve, c.length
    window = outline.window(c.scale) if outline is not None else 0.0
    if "start" in kw:
        kp = base.kernel(c)
        traj = np.empty((base.max_iter + 1, TRAJECTORY_COLUMNS))
        rows = np.empty((6, 2))
        a, b = np.asarray(kw["start"]) * length

        if outline is None:
            return lambda: run_one(a, b, curve, kp, traj, rows)
        polygon = outline.polygon()
        return lambda: run_checked(a, b, curve, kp, traj, rows, polygon, window)
    kp = base.refined(REFINE_THETA * base.alpha).kernel(c)
    fractions = spread_starts(kw["starts"]) if "starts" in kw else default_starts(c, base)
    s0 = np.ascontiguousarray(fractions * length)

    def batch():
        rows = run_assess(s0, curve, kp)[0]
        if outline is not None:
            outline.check(c, rows[:1, 0], window)
    return batch


def call_cost(c, loops):
    """Per call of :data:`CALLS`: median microseconds in process and of its kernels alone."""
    return {label: (median_us(lambda: fcgrasp.synthesize(c, mu=MU, **kw), loops),
                    median_us(kernels_only(c, kw), loops), target)
            for label, kw, target in CALLS}


def per_iteration(c, rng, n_batch):
    curve = c.curve
    # one pair: the paper's gradient law with a tiny step never stops, so the loop
    # runs exactly n iterations (one pair evaluation each)
    n = 200_000
    g = with_fields(problem(c, fcgrasp.GradientLaw(dt=1e-9), 0.5), target=0.0, good=0.0,
                    stall=0.0, max_iter=n)
    run_pair(0.3, 0.5 * c.length, curve, with_fields(g, max_iter=10), EMPTY)
    t = time.perf_counter()
    a, b, st, it = run_pair(0.3, 0.5 * c.length, curve, g, EMPTY)
    one_gradient = (time.perf_counter() - t) / it * 1e6
    # one pair, LM, one Python call per run (includes the call)
    lm = problem(c, "lm", 0.99)
    starts = rng.uniform(0, c.length, (n_batch, 2))
    t = time.perf_counter()
    total = 0
    for a, b in starts:
        total += run_pair(a, b, curve, lm, EMPTY)[3]
    one_lm = (time.perf_counter() - t) / total * 1e6
    # batch
    t = time.perf_counter()
    _, _, iters = run_batch(starts, curve, lm)
    batch_lm = (time.perf_counter() - t) / iters.sum() * 1e6
    return one_gradient, one_lm, batch_lm


def time_to_fc(c, law, rng, n, constraints=()):
    """Per random start: wall time of one in-process run to m >= 0.5."""
    s = problem(c, law, 0.5, constraints)
    curve = c.curve
    starts = rng.uniform(0, c.length, (n, 2))
    times, iters, ok = [], [], []
    for a, b in starts:
        t = time.perf_counter_ns()
        r = run_pair(a, b, curve, s, EMPTY)
        times.append((time.perf_counter_ns() - t) / 1e3)
        iters.append(r[3])
        ok.append(r[2] == CONVERGED)
    times, iters, ok = np.array(times), np.array(iters), np.array(ok)
    return {"success": ok.mean(), "median_us": np.median(times[ok]) if ok.any() else np.nan,
            "p90_us": np.percentile(times[ok], 90) if ok.any() else np.nan,
            "median_iter": np.median(iters[ok]) if ok.any() else np.nan}


def best_of(fn, repeats):
    times = []
    out = None
    for _ in range(repeats):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return out, float(np.median(times))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer starts and repeats")
    args = ap.parse_args()
    n = 200 if args.quick else 1000
    reps = 3 if args.quick else 15
    rng = np.random.default_rng(2026)
    shapes = contours()
    # warm up every kernel (compilation or cache load)
    w = shapes["ellipse 3x2 (exact)"]
    fcgrasp.synthesize(w, mu=MU)
    fcgrasp.brute_force(w, mu=MU, samples=16)
    for law in ("gradient", "tanh"):
        fcgrasp.synthesize(w, mu=MU, law=law)

    print("1. Time per control iteration (us); paper: %.0f us (Matlab, i3 2.13 GHz)" %
          PAPER_US_PER_ITER)
    print(f"{'contour':22s} {'one pair, gradient':>19s} {'one pair, LM (call)':>20s} "
          f"{'batch, LM, per pair':>20s} {'paper':>7s}")
    print(f"{'':22s} {'(in-loop)':>19s} {'(one call per run)':>20s} {'(2 cores)':>20s}")
    for name, c in shapes.items():
        g1, l1, b1 = per_iteration(c, rng, n)
        print(f"{name:22s} {g1:19.3f} {l1:20.3f} {b1:20.3f} {PAPER_US_PER_ITER:7.0f}")
    print("   target: <= 0.5 us per iteration for one pair on H = 32")

    print()
    print(f"2. From a random start to force closure, alpha = 20 deg, m >= 0.5 ({n} starts, "
          "in process)")
    print(f"{'contour':22s} {'law':9s} {'success':>8s} {'median us':>10s} {'p90 us':>9s} "
          f"{'median iter':>12s} {'paper us':>9s}")
    for name, c in shapes.items():
        for law in ("lm", "gradient", "tanh"):
            r = time_to_fc(c, law, rng, n)
            paper = r["median_iter"] * PAPER_US_PER_ITER
            print(f"{name:22s} {law:9s} {r['success']:8.1%} {r['median_us']:10.1f} "
                  f"{r['p90_us']:9.1f} {r['median_iter']:12.0f} {paper:9.0f}")
    print("   target: median <= 20 us (default law); 'paper us' = median iterations x 400 us")

    print()
    print("3. Best grasp: multi-start (32 spread starts, LM, refined) against brute force")
    print(f"{'contour':22s} {'method':24s} {'quality m':>10s} {'opening':>8s} {'time ms':>9s} "
          f"{'BF1024 / this':>14s}")
    for name, c in shapes.items():
        bf256, t256 = best_of(lambda: fcgrasp.brute_force(c, mu=MU, samples=256), reps)
        bf1024, t1024 = best_of(lambda: fcgrasp.brute_force(c, mu=MU, samples=1024), reps)
        ms, tms = best_of(lambda: fcgrasp.synthesize(c, mu=MU), reps)
        rows = [("multi-start (synthesize)", ms, tms), ("brute force N=256", bf256, t256),
                ("brute force N=1024", bf1024, t1024)]
        for label, g, t in rows:
            print(f"{name:22s} {label:24s} {g.quality:10.6f} {g.opening:8.4f} {t * 1e3:9.3f} "
                  f"{t1024 / t:14.1f}")
        # refined runs stop at theta <= 1e-9 alpha: compare to 1e-9
        verdict = "yes" if ms.quality >= bf1024.quality - 1e-9 else "NO"
        print(f"{'':22s} multi-start at least as good as N=1024 (to 1e-9): {verdict}; "
              f"m difference {ms.quality - bf1024.quality:+.1e}; {t1024 / tms:.0f}x faster")
    print("   target: multi-start m >= brute force N=1024 and >= 10x faster")

    print()
    print("3b. Polygons (fitted; corners rounded by the fit): multi-start against brute force on "
          "the same contour, and the grasp checked on the input polygon")
    print(f"{'contour':22s} {'mu':>5s} {'multi-start m':>14s} {'BF1024 m':>9s} {'status':>16s} "
          f"{'on input':>9s}")
    for name, c in polygons().items():
        for mu in (0.2, 0.364):
            runs = fcgrasp.synthesis.run_starts(c, mu=mu, starts=fcgrasp.synthesis.DEFAULT_STARTS)
            g = fcgrasp.synthesize(c, mu=mu)
            bf = fcgrasp.brute_force(c, mu=mu, samples=1024)
            best = max(float(runs.quality[runs.force_closure].max(initial=-np.inf)), g.quality)
            print(f"{name:22s} {mu:5.3f} {best:14.4f} {bf.quality:9.4f} {g.status:>16s} "
                  f"{'yes' if g.force_closure else 'no':>9s}")
    print("   multi-start m: the best force-closure quality on the fitted contour (before the "
          "input check); 'on input': the reported grasp holds on the polygon itself")

    print()
    print("5. In-process cost of one fcgrasp.synthesize(contour, mu=0.364, ...) call (us, "
          "median), against its compiled kernels alone (the run(s) and the input check)")
    print(f"{'contour':22s} {'call':24s} {'in process':>11s} {'kernels':>8s} {'Python':>7s} "
          f"{'target':>7s}")
    loops = 40 if args.quick else 200
    for name in ("phone EFD H=32", "ellipse 3x2 (exact)"):
        for label, (full, kern, target) in call_cost(shapes[name], loops).items():
            goal = f"{target:7.0f}" if target is not None and name.startswith("phone") else ""
            print(f"{name:22s} {label:24s} {full:11.1f} {kern:8.1f} {full - kern:7.1f} {goal:>7s}")
    print("   target (H = 32 phone): single start <= 15 us, 32 starts <= 100 us; the kernels "
          "of 32 starts run on all cores")
    print()

    exact_pen = pen(10.0, 1.0)
    pens = {f"exact pen (H={exact_pen.harmonics})": exact_pen,
            "EFD pen (H=32)": fcgrasp.Contour.from_points(exact_pen.sample(600), harmonics=32)}
    d_max = 3.0
    for name, c in pens.items():
        print()
        print(f"4. {name}, 10 x 1, maximal opening d_max = {d_max:g} (Fig. 6)")
        print(f"{'run':40s} {'success':>8s} {'median us':>10s} {'p90 us':>9s} "
              f"{'median iter':>12s}")
        for label, cons in (("random start, unconstrained", ()),
                            (f"random start, d_max = {d_max:g}", (MaxOpening(d_max),))):
            r = time_to_fc(c, "lm", rng, n, cons)
            print(f"{label:40s} {r['success']:8.1%} {r['median_us']:10.1f} {r['p90_us']:9.1f} "
                  f"{r['median_iter']:12.0f}")
        print(f"{'best grasp':40s} {'quality m':>10s} {'opening':>8s} {'time ms':>9s} "
              f"{'BF1024 / this':>14s}")
        free, tf = best_of(lambda: fcgrasp.synthesize(c, mu=MU), reps)
        held, th = best_of(lambda: fcgrasp.synthesize(c, mu=MU, max_opening=d_max), reps)
        b256, t256 = best_of(lambda: fcgrasp.brute_force(c, mu=MU, samples=256,
                                                         max_opening=d_max), reps)
        b1024, t1024 = best_of(lambda: fcgrasp.brute_force(c, mu=MU, samples=1024,
                                                           max_opening=d_max), reps)
        for label, g, t in (("multi-start, unconstrained", free, tf),
                            (f"multi-start, d_max = {d_max:g}", held, th),
                            (f"brute force N=256, opening < {d_max:g}", b256, t256),
                            (f"brute force N=1024, opening < {d_max:g}", b1024, t1024)):
            print(f"{label:40s} {g.quality:10.6f} {g.opening:8.4f} {t * 1e3:9.3f} "
                  f"{t1024 / t:14.1f}")
    fingers_section(rng, 100 if args.quick else 400, reps)


def last_stop_search(c, fingers):
    """The default search of the last stop, for comparison: 2 spread starts and the 6 best
    tuples of the turning samples (by this stop's faster seed search), every start
    through the coarse stage (at most 30 iterations), the best one on through the four
    fine temperatures of the soft-min; its epsilon."""
    from fcgrasp._kernels.multi import COLLAPSED, VIOLATED
    from fcgrasp._kernels.polish import fingers_batch
    from fcgrasp.closure.fingers import (COARSE_SLOW, COARSE_TEMPERATURES, FINE_TEMPERATURES,
                                         FingerProblem)
    from fcgrasp.synthesis.multi import spread_tuples
    from fcgrasp.synthesis.multi_brute import finger_seeds

    p = FingerProblem.build(fingers=fingers, mu=MU)
    cen = np.ascontiguousarray(c.centroid)
    s0 = np.ascontiguousarray(np.vstack([spread_tuples(2, fingers),
                                         finger_seeds(c, p, count=6)]) * c.length)
    none = np.empty((s0.shape[0], 0, fingers + 3))
    coarse = p.kernel(c, temps=COARSE_TEMPERATURES, slow=COARSE_SLOW, max_iter=30)
    fa, st, _, eps, mask = fingers_batch(s0, c.curve, cen, coarse, none, False)
    best = int(np.argmax(np.where((st != COLLAPSED) & (st != VIOLATED) & (mask == 0), eps,
                                  -np.inf)))
    fine = p.kernel(c, temps=FINE_TEMPERATURES, max_iter=p.max_iter - 30)
    _, st, _, eps, mask = fingers_batch(np.ascontiguousarray(fa[best:best + 1]), c.curve,
                                        cen, fine, none[:1], False)
    return float(eps[0]) if st[0] != COLLAPSED and mask[0] == 0 else -math.inf


def fingers_section(rng, n, reps):
    """6. Three fingers (issue 16): random start to force closure, the multi-start best grasp,
    the search of the last stop and the brute force over all triples of N = 128 samples."""
    from fcgrasp._kernels.multi import CONVERGED as FC, run_fingers
    from fcgrasp.closure.fingers import FingerProblem
    from fcgrasp.synthesis.multi import synthesize_fingers
    from fcgrasp.synthesis.multi_brute import brute_force_fingers
    from fcgrasp.shapes import star

    shapes = {"phone EFD H=32": fcgrasp.Contour.from_points(phone_outline(), harmonics=32),
              "triangle, 180 points": polygons()["triangle, 180 points"],
              "star 5 lobes": star(amplitude=0.2, lobes=5)}
    print()
    print(f"6. Three fingers, mu = {MU}: Ferrari-Canny epsilon (L1, unit forces, torque / R); "
          f"times: medians of {reps} calls")
    print(f"{'contour':22s} {'to FC: success':>14s} {'median us':>10s} {'median it':>10s} "
          f"{'multi eps':>10s} {'ms':>6s} {'last stop eps':>13s} {'ms':>6s} {'BF128 eps':>10s} "
          f"{'ms':>7s} {'BF / multi':>11s} {'eps >= BF':>9s}")
    for name, c in shapes.items():
        p = FingerProblem.build(fingers=3, mu=MU, target=1e-9)  # stop at force closure
        kp = p.kernel(c)
        cen = np.ascontiguousarray(c.centroid)
        out = np.empty(3)
        empty = np.empty((0, 6))
        times, oks, its = [], [], []
        for s0 in rng.uniform(0.0, c.length, (n, 3)):
            t = time.perf_counter()
            st, it, eps, mask = run_fingers(s0, c.curve, cen, kp, empty, out)
            times.append(time.perf_counter() - t)
            oks.append(st == FC and eps > 0 and mask == 0)
            its.append(it)
        oks = np.array(oks)
        old, to = best_of(lambda: last_stop_search(c, 3), reps)
        multi, tm = best_of(lambda: synthesize_fingers(c, fingers=3, mu=MU), reps)
        brute, tb = best_of(lambda: brute_force_fingers(c, fingers=3, mu=MU, samples=128),
                            max(1, reps // 5))
        print(f"{name:22s} {oks.mean():14.1%} {1e6 * np.median(np.array(times)[oks]):10.1f} "
              f"{np.median(np.array(its)[oks]):10.0f} {multi.epsilon:10.4f} {1e3 * tm:6.2f} "
              f"{old:13.4f} {1e3 * to:6.2f} {brute.epsilon:10.4f} {1e3 * tb:7.1f} "
              f"{tb / tm:11.1f} {'yes' if multi.epsilon >= brute.epsilon else 'NO':>9s}")
    print(f"   brute force: all C(128, 3) = {math.comb(128, 3)} triples; target: multi eps >= "
          "BF128 eps and >= 100x faster. 'to FC': single random starts (all of them, "
          "collapsed ones included) to epsilon > 0")


if __name__ == "__main__":
    main()
