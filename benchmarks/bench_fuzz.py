"""Fuzzed outlines through ``synthesize``, every reported grasp checked on the input (issue 11).

Run:  python3 benchmarks/bench_fuzz.py [--quick] [--n N] [--seed S] [--workers W]

N outlines (default 10,000; ``--quick`` 1,000), the kinds of ``tests/common.py`` in turn
(``FUZZ_KINDS``: smooth radial curves clean and noisy, sizes 1e-3..1e3, uniform and uneven
samplings of 30-5000 points; jagged and jittered star polygons, random triangles and regular
pentagons sampled along their edges; random mu in 0.2..1, either orientation), from a fixed
seed (outline i draws from ``default_rng([seed, i])``). Each is fitted
(``Contour.from_points``) and synthesized with the defaults, and counted by the test's own
check on the input (``FuzzCase.check``, independent of ``fcgrasp.synthesis.verify``):

* ``fc``: results reported as force closure; ``fail``: those that do not hold on the input
  (target 0); ``fail*``: the same with every polygon corner widened to two mean sample
  spacings (the library's normal window; how many failures are contacts near a corner);
* results that are not force closure, by status; refusals (``ValueError`` from the fit:
  ``ok`` if the test's own sweep confirms the input crosses itself); other exceptions by type;
* ``ms>=bf``: the default search's result against ``brute_force(contour, samples=1024)`` on
  the same fitted contour -- the reported quality when the result is force closure (it
  passed the library's input check, or, for a polygon with straight sides the fit does not
  follow, it is the exact search on the polygon: ``fcgrasp.synthesis.verify.polygon_grasp``),
  else none; brute force's best pair as it comes (no input
  check), none if it is not force closure; counted when ``ms >= bf - 1e-6`` (none >= none).
  ``miss``: brute force has a grasp that holds on the input (the test's check) and the
  multi-start result is worse: what a user lost;
* ``fit>=bf``: the search alone on the fit: the best force-closure quality of the default
  starts (``spread_starts(32)`` + ``shape_seeds``) run by ``run_starts`` to ``m >= 1 - 1e-6``,
  no input check, against the same brute force;
* ``ms/outline``: wall time of fit + synthesize (median, p90), in process, kernels warm.
"""

from __future__ import annotations

import argparse
import collections
import math
import multiprocessing
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests"))
from common import FUZZ_KINDS, brute_self_intersects, fuzz_case  # noqa: E402  (test helpers)

import fcgrasp  # noqa: E402
from fcgrasp.closure.problem import Problem  # noqa: E402
from fcgrasp.synthesis.synthesize import (DEFAULT_STARTS, run_starts, shape_seeds,  # noqa: E402
                                          spread_starts)

BASELINE = {  # the issue's measurement before the fix: 2000 outlines, 5841 force-closure results
    "jagged": "749 of 1122",
    "star_jitter": "32",
    "smooth": "4 (smooth, all)",
}
BASELINE_TOTAL = "785 of 5841 (13.4%)"
QUALITY_TIE = 1e-6


def one(args):
    """Fuzz outline ``i``: a dict of what happened."""
    seed, i = args
    kind = FUZZ_KINDS[i % len(FUZZ_KINDS)]
    rng = np.random.default_rng([seed, i])
    case = fuzz_case(rng, kind)
    out = {"kind": kind, "i": i}
    t0 = time.perf_counter()
    try:
        contour = fcgrasp.Contour.from_points(case.points)
        g = fcgrasp.synthesize(contour, mu=case.mu)
    except ValueError as e:
        out["refused"] = str(e)
        out["refused_ok"] = ("intersects itself" in str(e)
                             and brute_self_intersects(case.points))
        return out
    except Exception as e:  # noqa: BLE001  (counted by type: the point of the benchmark)
        out["error"] = f"{type(e).__name__}: {e}"[:200]
        return out
    out["time"] = time.perf_counter() - t0
    out["status"] = g.status
    out["reason_ok"] = bool(g.reason and g.reason.strip())
    out["fc"] = bool(g.force_closure)
    if g.force_closure:
        chk = case.check(g.points)
        out["holds"] = chk.holds
        if not chk.holds:
            out["detail"] = chk.describe()
        if case.polygon is not None:
            spacing = contour.outline.spacing
            out["holds_lenient"] = case.check(g.points, vertex_tol=2.0 * spacing).holds
        else:
            out["holds_lenient"] = chk.holds
    try:
        b = fcgrasp.brute_force(contour, mu=case.mu, samples=1024)
    except Exception as e:  # noqa: BLE001
        out["bf_error"] = f"{type(e).__name__}: {e}"[:200]
        return out
    ms_q = g.quality if g.force_closure else -math.inf
    bf_q = b.quality if b.force_closure else -math.inf
    out["ms_ge_bf"] = ms_q >= bf_q - QUALITY_TIE
    # the search alone: the default starts (spread + shape seeds) run to m >= 1 - 1e-6 on the
    # fit, no input check, against the same brute force
    starts = np.vstack([spread_starts(DEFAULT_STARTS),
                        shape_seeds(contour, Problem.from_options(mu=case.mu))])
    r = run_starts(contour, mu=case.mu, starts=starts, target_quality=1 - 1e-6)
    fit_q = r.quality[r.force_closure].max() if r.force_closure.any() else -math.inf
    out["fit_ge_bf"] = fit_q >= bf_q - QUALITY_TIE
    out["miss"] = bool(not out["ms_ge_bf"] and case.check(b.points).holds)
    return out


def table(results, elapsed, workers):
    by = collections.defaultdict(list)
    for r in results:
        by[r["kind"]].append(r)
    statuses = sorted({r["status"] for r in results if "status" in r and not r["fc"]})
    head = (f"{'kind':<12} {'n':>6} {'fc':>6} {'fail':>6} {'fail%':>6} {'fail*':>6} "
            + " ".join(f"{s[:16]:>16}" for s in statuses)
            + f" {'refused ok/bad':>14} {'errors':>6} {'ms>=bf':>13} {'miss':>5} {'fit>=bf':>13} "
            f"{'ms/outline med':>14} {'p90':>6}  baseline fails")
    print(head)
    print("-" * len(head))
    rows = list(FUZZ_KINDS) + ["all"]
    for kind in rows:
        rs = results if kind == "all" else by[kind]
        if not rs:
            continue
        fc = [r for r in rs if r.get("fc")]
        fail = sum(not r["holds"] for r in fc)
        lenient = sum(not r["holds_lenient"] for r in fc)
        st = collections.Counter(r["status"] for r in rs if "status" in r and not r["fc"])
        ref_ok = sum(1 for r in rs if "refused" in r and r["refused_ok"])
        ref_bad = sum(1 for r in rs if "refused" in r and not r["refused_ok"])
        err = sum(1 for r in rs if "error" in r or "bf_error" in r)
        cmp_ = [r for r in rs if "ms_ge_bf" in r]
        ge = sum(r["ms_ge_bf"] for r in cmp_)
        miss = sum(r["miss"] for r in cmp_)
        fit_ge = sum(r["fit_ge_bf"] for r in cmp_)
        t = np.array([r["time"] for r in rs if "time" in r]) * 1e3
        pct = 100.0 * fail / len(fc) if fc else 0.0
        base = BASELINE_TOTAL if kind == "all" else BASELINE.get(kind, "-")
        print(f"{kind:<12} {len(rs):>6} {len(fc):>6} {fail:>6} {pct:>5.1f}% {lenient:>6} "
              + " ".join(f"{st.get(s, 0):>16}" for s in statuses)
              + f" {f'{ref_ok}/{ref_bad}':>14} {err:>6} "
              f"{f'{ge}/{len(cmp_)}':>9} {100.0 * ge / max(len(cmp_), 1):>3.0f}% {miss:>5} "
              f"{f'{fit_ge}/{len(cmp_)}':>9} {100.0 * fit_ge / max(len(cmp_), 1):>3.0f}% "
              f"{np.median(t):>14.1f} {np.percentile(t, 90):>6.1f}  {base}")
    print(f"\n{len(results)} outlines in {elapsed:.0f} s ({workers} worker(s)); "
          f"fail = reported force closure that does not hold on the input (target 0); "
          f"fail* = the same with polygon corners widened to 2 mean spacings")
    bad_reason = [r for r in results if "status" in r and not r["fc"] and not r["reason_ok"]]
    print(f"results that are not force closure without a reason: {len(bad_reason)}")
    errors = collections.Counter(r.get("error", r.get("bf_error", "")).split(":")[0]
                                 for r in results if "error" in r or "bf_error" in r)
    for name, count in errors.most_common():
        ex = next(r for r in results if r.get("error", r.get("bf_error", "")).startswith(name))
        print(f"error {name}: {count} (e.g. outline {ex['i']}: "
              f"{ex.get('error', ex.get('bf_error'))})")
    for r in [r for r in results if "refused" in r and not r["refused_ok"]][:5]:
        print(f"refused a simple outline: {r['kind']} {r['i']}: {r['refused']}")
    fails = [r for r in results if r.get("fc") and not r["holds"]]
    for r in fails[:8]:
        print(f"fails on input: {r['kind']} outline {r['i']}: {r['detail']}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="1,000 outlines")
    ap.add_argument("--n", type=int, default=None, help="number of outlines (default 10,000)")
    ap.add_argument("--seed", type=int, default=20240611)
    ap.add_argument("--workers", type=int, default=1)
    args = ap.parse_args(argv)
    n = args.n if args.n is not None else (1000 if args.quick else 10000)
    # warm the kernels (compile or load the cache) outside the timings
    one((args.seed + 1, 0))
    t0 = time.perf_counter()
    jobs = [(args.seed, i) for i in range(n)]
    if args.workers > 1:
        with multiprocessing.get_context("fork").Pool(args.workers) as pool:
            results = pool.map(one, jobs, chunksize=16)
    else:
        results = [one(j) for j in jobs]
    table(results, time.perf_counter() - t0, args.workers)


if __name__ == "__main__":
    main()
