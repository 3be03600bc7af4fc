"""Cheap start-up: a command loads only what it runs; the kernels' first compilation is told.

The start-up times themselves are measured in ``benchmarks/bench_startup.py``
(timing never in unit tests); here, which modules a command imports (one real
process) and how the compile notice and ``compile_ms`` behave.
"""

import dataclasses
import hashlib
import importlib
import json
import os
import pickle
import subprocess
import sys
import textwrap

import pytest

from common import call_cli

#: What a contour-file command must never import (the image, video and figure stacks, and
#: scipy.spatial: 65 ms of start-up for one nearest-point query).
HEAVY = ("skimage", "imageio", "imageio_ffmpeg", "PIL", "matplotlib", "scipy.ndimage",
         "scipy.spatial")

_PROBE = textwrap.dedent("""
    import contextlib, io, json, sys
    from fcgrasp.cli.main import main

    def run(*argv):
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            try:
                code = main(list(argv))
            except SystemExit as exc:  # --help
                code = exc.code
        return code, out.getvalue(), sorted(sys.modules)

    report = {}
    for name, argv in (("help", ["--help"]), ("synth_help", ["synth", "--help"]),
                       ("synth", ["synth", sys.argv[1], "--json", "-"])):
        code, text, modules = run(*argv)
        report[name] = {"code": code, "text": text, "modules": modules}
    # the kernel modules whose compiled kernels the synthesis ran
    report["kernels"] = sorted(
        name.rpartition(".")[2] for name, mod in list(sys.modules.items())
        if name.startswith("fcgrasp._kernels.")
        and any(getattr(v, "overloads", None) for v in vars(mod).values() if hasattr(v, "py_func")))
    print(json.dumps(report))
""")


def test_help_and_a_contour_file_never_import_the_image_stack(blob_csv):
    """One process, three commands in turn (each later one may only add modules).

    The kernels are cached first, in a process of their own: compiling a kernel also
    compiles the kernels it calls, so on a cold cache their modules show overloads too,
    while a cached kernel is loaded with its callees inside it (what the compile notice
    checks is the warm case).
    """
    env = dict(os.environ, MPLBACKEND="Agg")
    warm = subprocess.run([sys.executable, "-m", "fcgrasp", "synth", str(blob_csv),
                           "--json", "-"], capture_output=True, text=True, env=env, timeout=300)
    assert warm.returncode == 0, warm.stderr
    r = subprocess.run([sys.executable, "-c", _PROBE, str(blob_csv)], capture_output=True,
                       text=True, env=env, timeout=300)
    assert r.returncode == 0, r.stderr
    report = json.loads(r.stdout)
    top = report["help"]
    assert top["code"] == 0 and "synth" in top["text"] and "reach" in top["text"]
    assert not [m for m in top["modules"] if m.split(".")[0] in ("numpy", "numba")], \
        "fcgrasp --help loads no library"
    assert report["synth_help"]["code"] == 0 and "--depth-pattern" in report["synth_help"]["text"]
    synth = report["synth"]
    assert synth["code"] == 0
    assert json.loads(synth["text"])["force_closure"] is True
    for case in ("help", "synth_help", "synth"):
        loaded = set(report[case]["modules"])
        bad = [m for m in HEAVY if m in loaded or any(x.startswith(m + ".") for x in loaded)]
        assert not bad, f"{case} imported {bad}"
    # nor the batch engine or the gripper's modules (a contour file with no --gripper)
    unused = ("fcgrasp.batch.engine", "fcgrasp.synthesis.choice", "fcgrasp.gripper")
    assert not [m for m in unused if m in synth["modules"]]
    # the compile notice checks the cache of exactly the kernels synth runs
    assert sorted(_existing("synth")) == report["kernels"]


def _existing(command):
    """The kernel modules of ``command`` that exist (``KERNELS`` may name one being added)."""
    import importlib.util

    from fcgrasp._kernels.cache import KERNELS

    return [m for m in KERNELS[command]
            if importlib.util.find_spec(f"fcgrasp._kernels.{m}") is not None]


_GC_PROBE = textwrap.dedent("""
    import contextlib, gc, io, json, sys
    from fcgrasp.cli.main import main

    with contextlib.redirect_stdout(io.StringIO()):
        main(["synth", sys.argv[1]])  # from Python: the collector is left alone
    python = [gc.isenabled(), gc.get_freeze_count()]
    sys.argv = ["fcgrasp", "synth", sys.argv[1]]
    with contextlib.redirect_stdout(io.StringIO()):
        main()  # a command line: off while it starts up, on for the work, all frozen at the end
    print(json.dumps({"python": python, "command_line": [gc.isenabled(), gc.get_freeze_count()]}))
""")


def test_a_command_line_freezes_its_start_up_and_python_calls_leave_the_collector(blob_csv):
    r = subprocess.run([sys.executable, "-c", _GC_PROBE, str(blob_csv)], capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    report = json.loads(r.stdout)
    assert report["python"] == [True, 0]
    enabled, frozen = report["command_line"]
    assert enabled and frozen > 100_000


_REGISTRY_PROBE = textwrap.dedent("""
    import contextlib, gc, io, json, sys
    from fcgrasp.cli.main import main

    seen = []  # at each collection: were numba's registries (numba.np.arraymath) loaded?
    gc.callbacks.append(lambda phase, info: phase == "start" and seen.append(
        "numba.np.arraymath" in sys.modules))
    sys.argv = ["fcgrasp", "synth", sys.argv[1]]
    with contextlib.redirect_stdout(io.StringIO()):
        code = main()
    print(json.dumps({"code": code, "seen": seen}))
""")


def test_a_command_line_loads_numbas_registries_before_the_collector_is_on(blob_csv):
    """Numba's first compiled call of a process builds its registries (about 10^5 objects):
    a command line does it while it starts up, with the collector off, not during the work,
    where the collector walked them ~150 times per run."""
    r = subprocess.run([sys.executable, "-c", _REGISTRY_PROBE, str(blob_csv)],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    report = json.loads(r.stdout)
    assert report["code"] == 0
    assert report["seen"] and all(report["seen"]), report["seen"]


_FIRST_CALL_PROBE = textwrap.dedent("""
    import json, sys
    import numpy as np
    import numba
    from fcgrasp._kernels.cache import load_registries
    from fcgrasp.geometry.polygon import self_intersects

    before = "numba.np.arraymath" in sys.modules
    loaded = load_registries()
    after = {m for m in sys.modules if m.startswith(("numba", "scipy"))}
    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    simple = self_intersects(square)  # a cached kernel's first call in this process
    new = sorted(m for m in sys.modules if m.startswith(("numba", "scipy")) and m not in after)
    print(json.dumps({"before": before, "loaded": loaded, "simple": not simple,
                      "after": "numba.np.arraymath" in after, "new": new}))
""")


def test_load_registries_does_what_the_first_call_would_do():
    """In a fresh process: the registries are not loaded by importing numba and the kernels;
    :func:`load_registries` loads them, and the first kernel call then loads nothing more."""
    r = subprocess.run([sys.executable, "-c", _FIRST_CALL_PROBE], capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout) == {"before": False, "loaded": True, "simple": True,
                                    "after": True, "new": []}


_EXIT_PROBE = textwrap.dedent("""
    import atexit, sys, tempfile
    from fcgrasp.cli.main import run

    kept = tempfile.TemporaryDirectory()  # its clean-up is a weakref.finalize at exit
    print(kept.name, flush=True)
    atexit.register(lambda: print("atexit ran", flush=True))
    sys.argv = ["fcgrasp"] + sys.argv[1:]
    run()
    print("never here")
""")


@pytest.mark.parametrize("args, code", [(["synth", "{csv}"], 0),
                                        (["synth", "{csv}", "--json", "-"], 0),
                                        (["synth", "{csv}", "--mu", "-1"], 2)])
def test_the_entry_point_exits_with_the_code_after_the_clean_up(blob_csv, args, code):
    """:func:`fcgrasp.cli.main.run` skips the interpreter's tear-down only: the exit code,
    every line of output, the ``atexit`` handlers and the temporary folders' clean-up stay."""
    argv = [a.format(csv=blob_csv) for a in args]
    r = subprocess.run([sys.executable, "-c", _EXIT_PROBE, *argv], capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == code, r.stderr
    lines = r.stdout.splitlines()
    folder = lines[0]
    assert lines[-1] == "atexit ran" and "never here" not in r.stdout
    assert not os.path.exists(folder), "the temporary folder's finalizer ran"
    if code == 0 and "--json" in args:
        assert json.loads("\n".join(lines[1:-1]))["force_closure"] is True
    elif code == 0:
        assert "force closure" in lines[1]
    else:
        assert r.stderr.startswith("fcgrasp: error: --mu")



def test_a_profiled_or_imported_entry_point_is_not_cut_short(blob_csv):
    """Under a profiler the command ends as Python does (the profile prints); importing
    ``fcgrasp.__main__`` runs nothing."""
    r = subprocess.run([sys.executable, "-m", "cProfile", "-m", "fcgrasp", "synth", str(blob_csv)],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert "force closure" in r.stdout and "function calls" in r.stdout
    r = subprocess.run([sys.executable, "-c", "import fcgrasp.__main__; print('after')"],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0 and r.stdout == "after\n", r.stderr

def test_namespaces_keep_every_public_name():
    import fcgrasp
    import fcgrasp.batch
    import fcgrasp.images
    import fcgrasp.io

    for package in (fcgrasp, fcgrasp.io, fcgrasp.images, fcgrasp.batch):
        for name in package.__all__:
            assert getattr(package, name) is not None, f"{package.__name__}.{name}"
            assert name in dir(package)
        with pytest.raises(AttributeError, match="no attribute 'nope'"):
            getattr(package, "nope")
    ns = {}
    exec("from fcgrasp import *; from fcgrasp.io import *; from fcgrasp.images import *; "
         "from fcgrasp.batch import *", ns)
    assert callable(ns["synthesize"]) and callable(ns["contour_from_image"])
    from fcgrasp.batch.engine import run
    from fcgrasp.batch.job import grasp_item

    assert ns["run"] is run and fcgrasp.batch.grasp_item is grasp_item
    assert callable(fcgrasp.synthesize) and fcgrasp.shapes.ellipse is not None
    from fcgrasp.images.pipeline import contour_from_image
    from fcgrasp.synthesis.synthesize import synthesize

    assert fcgrasp.synthesize is synthesize and fcgrasp.contour_from_image is contour_from_image


def test_help_defaults_match_the_library():
    from fcgrasp.cli.common import PLOT_SUFFIXES, SEGMENTATION_DEFAULTS
    from fcgrasp.images import photo

    assert SEGMENTATION_DEFAULTS == {"height_threshold": photo.HEIGHT_THRESHOLD,
                                     "colour_threshold": photo.COLOUR_THRESHOLD}
    from matplotlib.figure import Figure

    supported = {f".{k}" for k in Figure().canvas.get_supported_filetypes()}
    assert set(PLOT_SUFFIXES) <= supported


# --- the compile notice ---------------------------------------------------------------------

_FAKE = """
__version__ = "9.9"


class Dispatcher:
    def __init__(self, func, folder):
        self.py_func = func
        self.stats = type("Stats", (), {"cache_path": folder})()


def kernel(x):
    return x


kernel = Dispatcher(kernel, FOLDER)
"""


@pytest.fixture
def fake_kernels(tmp_path, monkeypatch):
    """A module with one duck-typed compiled kernel whose cache folder is ``tmp_path/cache``."""
    cache = tmp_path / "cache"
    cache.mkdir()
    src = tmp_path / "fakekern.py"
    src.write_text(_FAKE.replace("FOLDER", repr(str(cache))))
    monkeypatch.syspath_prepend(str(tmp_path))
    module = importlib.import_module("fakekern")
    yield module, src, cache
    sys.modules.pop("fakekern", None)


def _index(module, cache, version, stamp):
    k = module.kernel.py_func
    tag = f"py{sys.version_info[0]}{sys.version_info[1]}{sys.abiflags}"
    path = cache / f"fakekern.{k.__qualname__}-{k.__code__.co_firstlineno}.{tag}.nbi"
    path.write_bytes(pickle.dumps(version) + pickle.dumps((stamp, {})))
    return path


def test_a_kernel_is_cached_only_with_a_fresh_index(fake_kernels):
    from fcgrasp._kernels.cache import module_cached as _module_cached

    module, src, cache = fake_kernels
    assert not _module_cached(module)  # no index
    digest = hashlib.sha256(src.read_bytes()).digest()
    index = _index(module, cache, "9.9", digest)
    assert _module_cached(module)
    _index(module, cache, "9.8", digest)  # another compiler version
    assert not _module_cached(module)
    _index(module, cache, "9.9", b"\x00" * 32)  # another source
    assert not _module_cached(module)
    st = os.stat(src)
    _index(module, cache, "9.9", (st.st_mtime, st.st_size))  # the older index format
    assert _module_cached(module)
    index.write_bytes(b"garbage")
    assert not _module_cached(module)


def test_the_real_kernels_are_cached_after_a_run():
    from fcgrasp._kernels.cache import KERNELS, cold_kernels
    from fcgrasp.shapes import ellipse
    from fcgrasp.synthesis import synthesize

    synthesize(ellipse(3.0, 2.0), mu=0.364, starts=4)
    assert cold_kernels("synth") == ()
    assert set(KERNELS) == {"synth", "synth_image", "demo", "eval", "track", "reach", "fingers",
                            "fingers_image"}
    for command in KERNELS:
        assert set(_existing(command)) >= {"curve", "grasp", "brute", "polygon"}


def _timed_synthesize(monkeypatch, slow_first: float):
    """Count the synthesis calls; the first one takes ``slow_first`` s longer (a compilation)."""
    import time

    import fcgrasp.synthesis

    real, calls = fcgrasp.synthesis.synthesize, []

    def synthesize(*args, **kwargs):
        calls.append(1)
        if len(calls) == 1:
            time.sleep(slow_first)
            return dataclasses.replace(real(*args, **kwargs), elapsed_s=slow_first)
        return real(*args, **kwargs)

    monkeypatch.setattr(fcgrasp.synthesis, "synthesize", synthesize)
    return calls


@pytest.mark.parametrize("command", ["synth", "demo"])
def test_cold_kernels_a_notice_and_the_grasp_time_apart(capsys, monkeypatch, blob_csv, tmp_path,
                                                        command):
    import fcgrasp.cli.compiling as compiling

    monkeypatch.setattr(compiling, "cold_kernels", lambda command: ("law",))
    # a 1 s "compilation", split at its half: the real grasp's own time varies by tens of ms
    # on a busy machine, and a compile time not split out would be 0 (the grasp's, >= 1 s)
    calls = _timed_synthesize(monkeypatch, 1.0)
    out = tmp_path / "g.json"
    args = [command, blob_csv] if command == "synth" else [command, "--plot", tmp_path / "d.png"]
    code, stdout, err = call_cli(capsys, *args, "--json", out)
    assert code == 0, err
    assert len(calls) == 2  # again on the compiled kernels
    notice, = err.strip().splitlines()
    assert notice.startswith("fcgrasp: compiling the kernels")
    doc = json.loads(out.read_text())
    assert doc["compile_ms"] >= 500 and doc["elapsed_ms"] < 500
    calls.clear()  # the summary, with the first synthesis slow again
    code, stdout, err = call_cli(capsys, *args)
    assert "time = 1000" not in stdout and "s compiling the kernels, once)" in stdout


def test_more_fingers_say_when_their_kernels_compile(capsys, monkeypatch, blob_csv):
    import fcgrasp.cli.compiling as compiling

    asked = []
    monkeypatch.setattr(compiling, "cold_kernels",
                        lambda command: asked.append(command) or ("polish",))
    code, stdout, err = call_cli(capsys, "synth", blob_csv, "--fingers", "3")
    assert code == 0 and asked == ["fingers"]
    assert err.strip().startswith("fcgrasp: compiling the kernels")
    assert set(_existing("fingers")) >= {"multi", "tuples", "polish"}

def test_warm_kernels_no_notice_one_synthesis(capsys, monkeypatch, blob_csv, tmp_path):
    import fcgrasp.cli.compiling as compiling

    monkeypatch.setattr(compiling, "cold_kernels", lambda command: ())
    calls = _timed_synthesize(monkeypatch, 0.0)
    code, stdout, err = call_cli(capsys, "synth", blob_csv, blob_csv.with_name("x.csv"),
                                 "--jsonl", "-")
    assert err == "" and len(calls) == 1
    assert json.loads(stdout.splitlines()[0])["compile_ms"] == 0.0


def test_a_batch_measures_its_first_input_twice_when_cold(capsys, monkeypatch, tmp_path,
                                                          write_csv):
    import fcgrasp.cli.compiling as compiling
    from fcgrasp.shapes import ellipse

    monkeypatch.setattr(compiling, "cold_kernels", lambda command: ("law",))
    calls = _timed_synthesize(monkeypatch, 0.3)
    paths = [write_csv(tmp_path / f"e{k}.csv", ellipse(3.0 + k, 2.0).sample(100))
             for k in range(3)]
    code, stdout, err = call_cli(capsys, "synth", *paths, "--jsonl", "-")
    assert code == 0, err
    lines = [json.loads(x) for x in stdout.splitlines()]
    assert len(calls) == 4
    assert lines[0]["compile_ms"] >= 250 and lines[0]["elapsed_ms"] < 250
    assert [x["compile_ms"] for x in lines[1:]] == [0.0, 0.0]


_BLAS_PROBE = textwrap.dedent("""
    import json, sys
    import numpy as np
    import numba
    from fcgrasp._kernels.cache import load_registries

    load_registries()
    package_after_load = "scipy.linalg" in sys.modules
    @numba.njit
    def dot(a, b):  # a kernel whose BLAS call goes through scipy.linalg.cython_blas
        return np.dot(a, b)
    a = np.arange(9.0).reshape(3, 3) / 7.0
    same_product = bool(np.allclose(dot(a, a), a @ a, rtol=1e-14, atol=0.0))
    import scipy.linalg
    import scipy.linalg.cython_blas as blas
    solved = scipy.linalg.solve(np.array([[2.0, 1.0], [1.0, 3.0]]), np.array([3.0, 5.0]))
    print(json.dumps({"package_after_load": package_after_load, "same_product": same_product,
                      "attribute": scipy.linalg.cython_blas is blas
                                   is sys.modules["scipy.linalg.cython_blas"],
                      "solved": solved.tolist(), "finders_left": sum(
                          type(f).__name__ == "_Attach" for f in sys.meta_path)}))
""")


def test_numbas_blas_check_loads_cython_blas_alone_and_scipy_linalg_still_works():
    """The registries' BLAS check finds ``scipy.linalg.cython_blas`` loaded by itself, so
    ``scipy.linalg`` (0.09 s) is not imported by it; a BLAS call in a kernel still works, and a
    later ``import scipy.linalg`` is the usual package with the module as its attribute."""
    r = subprocess.run([sys.executable, "-c", _BLAS_PROBE], capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stderr
    report = json.loads(r.stdout)
    assert report == {"package_after_load": False, "same_product": True, "attribute": True,
                      "solved": pytest.approx([0.8, 1.4], rel=1e-14), "finders_left": 0}


_MEANWHILE_PROBE = textwrap.dedent("""
    import os, shutil, sys, tempfile
    from fcgrasp._kernels.cache import load_blas_module

    assert load_blas_module()

    class Meanwhile:  # a finder during whose search scipy.linalg is imported (another thread's)
        def find_spec(self, name, path=None, target=None):
            if name == "fcgrasp_probe_module":
                import scipy.linalg  # noqa: F401
            return None

    last = next(f for f in sys.meta_path if getattr(f, "__name__", "") == "PathFinder")
    sys.meta_path.insert(sys.meta_path.index(last), Meanwhile())
    folder = tempfile.mkdtemp()
    with open(os.path.join(folder, "fcgrasp_probe_module.py"), "w") as f:
        f.write("X = 1\\n")
    sys.path.insert(0, folder)
    try:
        import fcgrasp_probe_module
    finally:
        shutil.rmtree(folder)
    import scipy.linalg
    print(fcgrasp_probe_module.X, scipy.linalg.cython_blas is sys.modules["scipy.linalg.cython_blas"])
""")


def test_an_import_under_way_while_scipy_linalg_is_imported_still_finds_its_module():
    """The finder that attaches the BLAS module leaves ``sys.meta_path`` without changing the
    list an import under way is going through (another thread's): its later finders are
    still asked."""
    r = subprocess.run([sys.executable, "-c", _MEANWHILE_PROBE], capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["1", "True"]


_LOOKED_UP_PROBE = textwrap.dedent("""
    import importlib.util, sys
    from fcgrasp._kernels.cache import load_blas_module

    assert load_blas_module()
    importlib.util.find_spec("scipy.linalg")   # looked up, not imported (a lazy loader's check)
    looked_up = "scipy.linalg" in sys.modules
    import scipy.linalg
    print(looked_up, getattr(scipy.linalg, "cython_blas", None) is
          sys.modules["scipy.linalg.cython_blas"],
          sum(type(f).__name__ == "_Attach" for f in sys.meta_path))
""")


def test_scipy_linalg_looked_up_before_it_is_imported_still_gets_its_blas_module():
    """``importlib.util.find_spec("scipy.linalg")`` imports nothing: the package imported
    afterwards still has ``cython_blas`` as its attribute, and the finder is gone then."""
    r = subprocess.run([sys.executable, "-c", _LOOKED_UP_PROBE], capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["False", "True", "0"]


def test_load_blas_module_leaves_an_imported_scipy_linalg_alone():
    """With ``scipy.linalg`` already imported there is nothing to save: nothing is loaded."""
    r = subprocess.run([sys.executable, "-c", textwrap.dedent("""
        import sys, scipy.linalg
        from fcgrasp._kernels.cache import load_blas_module
        print(load_blas_module(), sum(type(f).__name__ == "_Attach" for f in sys.meta_path))
    """)], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["False", "0"]


_IMAGE_KERNELS_PROBE = textwrap.dedent("""
    import contextlib, io, json, sys
    from fcgrasp.cli.main import main

    with contextlib.redirect_stdout(io.StringIO()):
        code = main(["synth", sys.argv[1]])
    used = set()
    for name, module in list(sys.modules.items()):
        if name.startswith("fcgrasp._kernels.") and module is not None:
            for v in vars(module).values():
                if getattr(v, "signatures", None) and \\
                        getattr(getattr(v, "py_func", None), "__module__", None) == name:
                    used.add(name.rpartition(".")[2])
    print(json.dumps({"code": code, "used": sorted(used)}))
""")


def test_the_compile_notice_of_an_image_synth_counts_the_kernels_it_runs(tmp_path):
    """``synth`` on an image runs the segmentation's mask kernels too: its notice
    (``KERNELS["synth_image"]``) checks every kernel module the run compiles or loads."""
    from PIL import Image, ImageDraw

    from fcgrasp._kernels.cache import KERNELS

    image = Image.new("RGB", (160, 120), (235, 232, 228))
    ImageDraw.Draw(image).ellipse((40, 35, 120, 85), fill=(40, 60, 90))
    path = tmp_path / "blob.png"
    image.save(path)
    r = subprocess.run([sys.executable, "-c", _IMAGE_KERNELS_PROBE, str(path)],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    report = json.loads(r.stdout)
    assert report["code"] == 0
    assert "masks" in report["used"]
    assert set(report["used"]) <= set(_existing("synth_image")), report["used"]


_LAYER_PROBE = textwrap.dedent("""
    import sys
    folder, stamped = sys.argv[1], sys.argv[2] == "1"
    if stamped:
        from fcgrasp._kernels.layer import install
        assert install(folder)
    sys.path.insert(0, folder)
    import caller
    print(caller.twice_plus(1.0))
""")


@pytest.mark.parametrize("stamped", [False, True])
def test_a_kernel_recompiles_when_a_kernel_it_calls_from_another_file_changes(tmp_path,
                                                                            stamped):
    """Numba's cache knows only the file that defines a kernel: a caller's cached code keeps
    an edited callee's old body (the premise, ``stamped=False``); with the layer's stamp
    (:mod:`fcgrasp._kernels.layer`) the caller recompiles with the new one."""
    folder = tmp_path / "layer"
    folder.mkdir()
    (folder / "callee.py").write_text(textwrap.dedent("""
        import numba
        @numba.njit(cache=True)
        def plus(x):
            return x + 1.0
    """))
    (folder / "caller.py").write_text(textwrap.dedent("""
        import numba
        from callee import plus
        @numba.njit(cache=True)
        def twice_plus(x):
            return 2.0 * plus(x)
    """))
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}

    def run():
        r = subprocess.run([sys.executable, "-c", _LAYER_PROBE, str(folder),
                            "1" if stamped else "0"], capture_output=True, text=True,
                           timeout=300, env=env)
        assert r.returncode == 0, r.stderr
        return float(r.stdout.split()[-1])

    assert run() == 4.0
    assert list((folder / "__pycache__").glob("caller.twice_plus-*.nbi")), "cached"
    (folder / "callee.py").write_text((folder / "callee.py").read_text().replace("1.0", "10.0"))
    assert run() == (22.0 if stamped else 4.0)


def test_the_layer_digest_changes_with_any_kernel_source_of_the_layer(tmp_path):
    from fcgrasp._kernels.layer import LAYER_FOLDER, layer_digest

    for name in ("a.py", "b.py"):
        (tmp_path / name).write_text("# numba.njit kernels\nx = 1\n")
    first = layer_digest(str(tmp_path))
    assert layer_digest(str(tmp_path)) == first
    (tmp_path / "b.py").write_text("# numba.njit kernels\nx = 2\n")
    second = layer_digest(str(tmp_path))
    assert second != first
    (tmp_path / "notes.txt").write_text("not a source")
    (tmp_path / "helper.py").write_text("y = 1  # no kernel here\n")
    assert layer_digest(str(tmp_path)) == second
    (tmp_path / "helper.py").write_text("y = 2  # no kernel here\n")
    assert layer_digest(str(tmp_path)) == second
    (tmp_path / "__init__.py").write_text("Curve = None  # the kernels' named tuples\n")
    assert layer_digest(str(tmp_path)) != second
    import fcgrasp._kernels.law as law

    stamp = law.run_batch._cache._impl._locator.get_source_stamp()
    assert stamp[1] == layer_digest(LAYER_FOLDER)


_WARM_PROBE = textwrap.dedent("""
    import json, sys
    import fcgrasp.gripper
    from fcgrasp.cli.compiling import warm_up_image

    gripper = fcgrasp.gripper.Gripper.parallel_jaw(max_opening=100.0, jaw=20.0, clearance=8.0)
    warm_up_image(mu=0.364, gripper=gripper, holes=True)
    print(json.dumps(sorted(
        name.rpartition(".")[2] for name, mod in list(sys.modules.items())
        if name.startswith("fcgrasp._kernels.")
        and any(getattr(v, "overloads", None) for v in vars(mod).values() if hasattr(v, "py_func")))))
""")


def test_the_image_warm_up_runs_every_kernel_of_eval():
    """eval (and track on frames) compile before the first image: the drawn ring reaches the
    segmentation's, the gripper's and the rim's kernels, every module eval's notice checks."""
    r = subprocess.run([sys.executable, "-c", _WARM_PROBE], capture_output=True, text=True,
                       env=dict(os.environ, MPLBACKEND="Agg"), timeout=600)
    assert r.returncode == 0, r.stderr
    ran = set(json.loads(r.stdout))
    assert set(_existing("eval")) <= ran, set(_existing("eval")) - ran
