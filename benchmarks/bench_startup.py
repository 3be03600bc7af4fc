"""Start-up of the ``fcgrasp`` command: wall time per command, warm and cold.

Run:  python3 benchmarks/bench_startup.py [--runs N] [--cold-runs M] [--no-cold]
                                           [--against OTHER/src]

Each command runs in a fresh process (``python3 -m fcgrasp ...``) on a small
input, so that its time is mostly start-up: Python, the imports, loading (warm)
or compiling (cold) the numba kernels, then a little work. Warm: the kernels'
cache is present (one unmeasured run first fills it); cold: ``NUMBA_CACHE_DIR``
points at a new empty folder for every run, so every kernel compiles and the
repository's own cache is untouched. Python caches bytecode as for an installed
package (``PYTHONDONTWRITEBYTECODE`` is unset for the runs). Medians of the runs;
the last column says whether the command printed its one-line compile notice.
The first rows are the floor every command that computes pays: Python, numpy,
numba, and numba's first call of a cached kernel (a one-line kernel: numba loads
its typing and lowering registries on the first call of a process). Every row runs
as the command line runs itself: BLAS on one thread (:data:`fcgrasp.cli.main.BLAS_THREADS`,
set for every row), and the kernel's row with the garbage collector off and the exit
without the interpreter's tear-down (:func:`fcgrasp.cli.main.run`), so that the floor is
the command's own floor.

The target (issue 11): ``synth contour.csv`` <= 0.5 s warm.

A second table splits the warm ``synth contour.csv`` into its parts, timed inside one
process (medians of ``--breakdown-runs``): numpy, numba, numba's first kernel load (its BLAS
check imports ``scipy.linalg.cython_blas``, which the command line loads by itself, not with
all of ``scipy.linalg``, whose usual import the row prints beside it; then numba installs
its typing and lowering registries),
each kernel's load from the cache, and the command's own work. The first five are the
floor of any command that calls a cached numba kernel; the line below the table sums them.
"""

from __future__ import annotations

import argparse
import os
import pathlib
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
CORNELL = ROOT.parent / "shared" / "data" / "cornell" / "pcd0100r.png"
TARGET_S = 0.5


def _inputs(folder: pathlib.Path) -> dict:
    """The commands' small inputs, written into ``folder``."""
    from PIL import Image

    from fcgrasp.shapes import phone_outline

    csv = folder / "contour.csv"
    np.savetxt(csv, phone_outline(), delimiter=",")
    if CORNELL.is_file():
        photo = CORNELL
    else:  # a drawn photo: a dark ellipse on light paper
        rng = np.random.default_rng(0)
        yy, xx = np.mgrid[:240, :320]
        img = np.full((240, 320, 3), 220.0) + rng.normal(0, 2, (240, 320, 3))
        img[((xx - 160) / 60.0) ** 2 + ((yy - 120) / 25.0) ** 2 <= 1] = (40, 40, 45)
        photo = folder / "photo.png"
        Image.fromarray(np.clip(img, 0, 255).astype(np.uint8)).save(photo)
    (folder / "tiny_kernel.py").write_text(
        "import numba\n\n\n@numba.njit(cache=True)\ndef f(x):\n    return x + 1\n")
    frames = folder / "frames"
    frames.mkdir()
    yy, xx = np.mgrid[:120, :160]
    for k in range(30):  # a silhouette moving right
        img = np.zeros((120, 160), np.uint8)
        img[((xx - 60 - k) / 40.0) ** 2 + ((yy - 60) / 20.0) ** 2 <= 1] = 255
        Image.fromarray(img).save(frames / f"f{k:02d}.png")
    return {"csv": csv, "photo": photo, "frames": frames}


#: The floor's kernel row, run as the command line runs: collector off, no tear-down at exit.
_TINY_CALL = ("import gc, os; gc.disable(); import tiny_kernel; tiny_kernel.f(1); "
              "os._exit(0)")


def _env(**extra) -> dict:
    """The runs' environment: bytecode cached as installed, BLAS on one thread (as the command
    line sets for itself before numpy loads, unless the environment says otherwise)."""
    from fcgrasp.cli.main import BLAS_THREADS

    env = dict(os.environ, **extra)
    env.pop("PYTHONDONTWRITEBYTECODE", None)  # as installed: bytecode cached
    for name in BLAS_THREADS:
        env.setdefault(name, "1")
    return env


def _commands(files: dict) -> list:
    """(label, argv after ``python3``, runs numba) rows of the table."""
    fc = [sys.executable, "-m", "fcgrasp"]
    return [
        ("python3 -c pass", ["-c", "pass"], False),
        ("python3 -c 'import numpy'", ["-c", "import numpy"], False),
        ("python3 -c 'import numba'", ["-c", "import numba"], False),
        ("numba + one cached kernel's call", ["-c", _TINY_CALL], False),
        ("fcgrasp --help", fc[1:] + ["--help"], False),
        ("fcgrasp synth --help", fc[1:] + ["synth", "--help"], False),
        ("fcgrasp synth contour.csv", fc[1:] + ["synth", str(files["csv"])], True),
        (f"fcgrasp synth {files['photo'].name}", fc[1:] + ["synth", str(files["photo"])], True),
        ("fcgrasp demo", fc[1:] + ["demo", "--plot", "demo.png"], True),
        ("fcgrasp track frames/ (30)", fc[1:] + ["track", str(files["frames"])], True),
        ("fcgrasp reach contour.csv", fc[1:] + ["reach", str(files["csv"]), "--no-sequential"],
         True),
    ]


def _run(argv, cwd, cache=None, src=None) -> tuple:
    env = _env(MPLBACKEND="Agg")
    if cache is not None:
        env["NUMBA_CACHE_DIR"] = cache
    if src is not None:  # another tree's fcgrasp (--against)
        env["PYTHONPATH"] = os.pathsep.join([src] + [p for p in [os.environ.get("PYTHONPATH")]
                                                     if p])
    t0 = time.perf_counter()
    r = subprocess.run([sys.executable, *argv], cwd=cwd, env=env, capture_output=True,
                       text=True, timeout=900)
    wall = time.perf_counter() - t0
    if r.returncode not in (0, 1):
        raise RuntimeError(f"{' '.join(argv)} exited {r.returncode}: {r.stderr.strip()}")
    return wall, "compiling the kernels" in r.stderr


def _warm(argv, folder, runs, against):
    """Median warm times of this tree and of ``against`` (runs interleaved, so that the
    machine's load changes hit both alike)."""
    _run(argv, folder)  # fills the kernels' cache, and the OS's file cache
    if against:
        _run(argv, folder, src=against)
    ours, theirs = [], []
    for _ in range(runs):
        ours.append(_run(argv, folder)[0])
        if against:
            theirs.append(_run(argv, folder, src=against)[0])
    return statistics.median(ours), statistics.median(theirs) if against else None


def _cold(argv, folder, runs):
    times, notices = [], []
    for _ in range(runs):
        cache = tempfile.mkdtemp(prefix="numba-cold-", dir=folder)
        t, n = _run(argv, folder, cache)
        times.append(t)
        notices.append(n)
    return statistics.median(times), all(notices)


#: Run in a fresh process by :func:`_breakdown`: where the warm ``synth contour.csv`` goes,
#: timed inside the process (the collector off, as during the command line's start-up).
_BREAKDOWN = r"""
import contextlib, gc, io, json, sys, time
gc.disable()
t = [time.perf_counter()]
import numpy
t.append(time.perf_counter())
import numba
t.append(time.perf_counter())
if sys.argv[2] == "usual":
    import scipy.linalg.cython_blas  # numba's BLAS check, as numba would import it
else:
    from fcgrasp._kernels.cache import load_blas_module
    load_blas_module()  # as the command line loads it (fcgrasp._kernels.cache)
t.append(time.perf_counter())
from numba.core.registry import cpu_target
cpu_target.target_context.refresh()  # the rest of the first load: numba's registries
t.append(time.perf_counter())
import numba.core.caching as caching
loads, load = [], caching.Cache.load_overload
def timed(self, sig, ctx):
    t0 = time.perf_counter()
    try:
        return load(self, sig, ctx)
    finally:
        loads.append(time.perf_counter() - t0)
caching.Cache.load_overload = timed
from fcgrasp.cli.main import main
with contextlib.redirect_stdout(io.StringIO()):
    main(["synth", sys.argv[1]])
t.append(time.perf_counter())
print(json.dumps({"numpy": t[1] - t[0], "numba": t[2] - t[1], "scipy": t[3] - t[2],
                  "registries": t[4] - t[3], "loads": loads, "synth": t[5] - t[4]}), flush=True)
import os
os._exit(0)  # as the command line at its exit (fcgrasp.cli.main.run): no tear-down
"""


def _breakdown(csv, folder, runs) -> list:
    """The whole process's wall time and rows ``(what, seconds)`` of the warm
    ``synth contour.csv``, medians of ``runs``."""
    import json

    env = _env()
    out, walls = [], []
    usual = []
    for _ in range(runs):
        t0 = time.perf_counter()
        r = subprocess.run([sys.executable, "-c", _BREAKDOWN, str(csv), "own"], cwd=folder,
                           env=env, capture_output=True, text=True, timeout=900, check=True)
        walls.append(time.perf_counter() - t0)
        out.append(json.loads(r.stdout.strip().splitlines()[-1]))
        r = subprocess.run([sys.executable, "-c", _BREAKDOWN, str(csv), "usual"], cwd=folder,
                           env=env, capture_output=True, text=True, timeout=900, check=True)
        usual.append(json.loads(r.stdout.strip().splitlines()[-1])["scipy"])
    med = {k: statistics.median(o[k] for o in out)
           for k in ("numpy", "numba", "scipy", "registries", "synth")}
    n = len(out[0]["loads"])
    each = [statistics.median(o["loads"][i] for o in out) for i in range(n)]
    loads = sum(each)
    return statistics.median(walls), [("import numpy", med["numpy"]),
            ("import numba (after numpy)", med["numba"]),
            ("numba's BLAS check: scipy.linalg.cython_blas loaded by itself "
             f"(the usual import, all of scipy.linalg: {statistics.median(usual):.3f} s)",
             med["scipy"]),
            ("numba's first kernel load: its typing and lowering registries",
             med["registries"]),
            (f"{n} kernel loads (index, unpickle, bitcode parse and link; "
             f"{1e3 * min(each):.0f} to {1e3 * max(each):.0f} ms each)", loads),
            ("the command's own work (fcgrasp's imports, read, fit, synthesise, report)",
             med["synth"] - loads)]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0], allow_abbrev=False)
    ap.add_argument("--runs", type=int, default=5, help="warm runs per command (default 5)")
    ap.add_argument("--cold-runs", type=int, default=1,
                    help="cold runs per command (default 1: each compiles for ~20 s or more)")
    ap.add_argument("--no-cold", action="store_true", help="skip the cold runs")
    ap.add_argument("--breakdown-runs", type=int, default=5,
                    help="runs of the in-process breakdown of synth contour.csv (default 5)")
    ap.add_argument("--against", metavar="SRC",
                    help="also time another tree's fcgrasp (its src folder), warm, interleaved")
    args = ap.parse_args()
    against = os.path.abspath(args.against) if args.against else None
    with tempfile.TemporaryDirectory(prefix="fcgrasp-startup-") as tmp:
        folder = pathlib.Path(tmp)
        rows = []
        files = _inputs(folder)
        for label, argv, compiled in _commands(files):
            warm, other = _warm(argv, folder, args.runs, against)
            cold, notice = (None, None)
            if compiled and not args.no_cold:
                cold, notice = _cold(argv, folder, args.cold_runs)
            rows.append((label, warm, other, cold, notice))
            print(f"  {label}: warm {warm:.2f} s" + ("" if cold is None else
                                                     f", cold {cold:.1f} s"), file=sys.stderr)
        whole, parts = _breakdown(files["csv"], folder, args.breakdown_runs)
    print(f"\nStart-up per command (wall time of a whole run on a small input; medians of "
          f"{args.runs} warm / {args.cold_runs} cold runs; {os.cpu_count()} CPUs)\n")
    extra = f" {'warm, ' + os.path.basename(os.path.dirname(against)) + '/src':>16s} |" \
        if against else ""
    print(f"| {'command':32s} | {'warm':>7s} |{extra} {'cold':>8s} | notice when cold |")
    print(f"|{'-' * 34}|{'-' * 9}|{'-' * 18 + '|' if against else ''}{'-' * 10}|"
          "------------------|")
    for label, warm, other, cold, notice in rows:
        c = "" if cold is None else f"{cold:.1f} s"
        n = "" if notice is None else ("yes" if notice else "NO")
        o = f" {other:14.2f} s |" if against else ""
        print(f"| {label:32s} | {warm:5.2f} s |{o} {c:>8s} | {n:16s} |")
    synth = next(r[1] for r in rows if r[0] == "fcgrasp synth contour.csv")
    print(f"\ntarget: fcgrasp synth contour.csv <= {TARGET_S} s warm: measured {synth:.2f} s "
          f"({'met' if synth <= TARGET_S else 'not met'})")
    python = rows[0][1]
    floor = python + sum(t for what, t in parts[:5])
    print(f"\nWhere the warm synth contour.csv goes (timers inside one process, medians of "
          f"{args.breakdown_runs} runs, after the table):\n")
    print(f"| {'part':76s} | {'time':>7s} |")
    print(f"|{'-' * 78}|{'-' * 9}|")
    rest = whole - python - sum(t for _, t in parts)
    for what, t in ([("python start-up (python3 -c pass, above)", python)] + parts
                    + [("the rest: creating and ending the process, timing noise", rest)]):
        print(f"| {what:76s} | {t:5.3f} s |")
    print(f"| {'the whole process, these runs':76s} | {whole:5.3f} s |")
    print(f"\nfloor (python, numpy, numba and its kernels' loads, before any of fcgrasp's "
          f"work): {floor:.2f} s of {whole:.2f} s")


if __name__ == "__main__":
    main()
