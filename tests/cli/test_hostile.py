"""No hangs, no tracebacks: each command line of issue 11's list, refused or ended cleanly.

Usage errors run in process and must be refused before any work (the ``no_work``
fixture fails a test whose command starts reading or computing); signals and a
closed standard output need a real process.
"""

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from common import call_cli
from fcgrasp.shapes import star


def _one_line(code, out, err, *words, exit_code=2):
    assert code == exit_code, (out, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "Traceback" not in err
    for w in words:
        assert w in lines[0], lines[0]
    return lines[0]


# --- bounded work -----------------------------------------------------------------------------

@pytest.mark.parametrize("value", ["10000000000", "1000001", "1e10", "1e30"])
def test_max_iter_is_bounded_and_named(capsys, blob_csv, no_work, value):
    line = _one_line(*call_cli(capsys, "synth", blob_csv, "--max-iter", value), "--max-iter")
    assert "1000000" in line


@pytest.mark.parametrize("args, flag", [
    (["--starts", "1000000000"], "--starts"),
    (["--iterations-per-frame", "10000000000"], "--iterations-per-frame"),
])
def test_other_counts_are_bounded(capsys, blob_csv, no_work, args, flag):
    command = "track" if flag == "--iterations-per-frame" else "synth"
    _one_line(*call_cli(capsys, command, blob_csv, *args), flag)


@pytest.mark.parametrize("args, flag", [
    (["--dt", "1e-5"], "--dt"),
    (["--dt", "1e-9"], "--dt"),
    (["--max-time", "1e9"], "--dt"),
    (["--max-iter", "500000"], "--max-iter"),
    (["--fps", "100000"], "--fps"),
])
def test_reach_steps_are_bounded_before_any_work(capsys, blob_csv, no_work, args, flag):
    line = _one_line(*call_cli(capsys, "reach", blob_csv, *args), flag)
    if flag == "--dt":
        assert "steps" in line and "100000" in line


@pytest.mark.parametrize("suffix, text", [
    (".json", '{"arm_lengths": ' + "[" * 100_000 + "]" * 100_000 + "}"),
    (".json", '{"arm_lengths": ' + "[" * 500 + "1" + "]" * 500 + ', "finger_lengths": [1, 1]}'),
    (".toml", "arm_lengths = " + "[" * 100_000 + "]" * 100_000 + "\n"),
    (".toml", "finger_lengths = [1, 1]\narm_lengths = " + "[" * 50 + "1" + "]" * 50 + "\n"),
], ids=["json-100000", "json-500", "toml-100000", "toml-50"])
def test_deeply_nested_robot_file_is_one_line(capsys, blob_csv, tmp_path, suffix, text):
    robot = tmp_path / f"robot{suffix}"
    robot.write_text(text)
    _one_line(*call_cli(capsys, "reach", blob_csv, "--robot", robot), "nested too deeply")


# --- eval: options first, strict JSON ---------------------------------------------------------

@pytest.fixture
def silhouettes(tmp_path):
    from PIL import Image

    folder = tmp_path / "sil"
    folder.mkdir()
    yy, xx = np.mgrid[:100, :140]
    img = np.zeros((100, 140), dtype=np.uint8)
    img[((xx - 70) / 45.0) ** 2 + ((yy - 50) / 25.0) ** 2 <= 1] = 255
    Image.fromarray(img).save(folder / "ellipse.png")
    Image.fromarray(np.zeros((100, 140), dtype=np.uint8)).save(folder / "blank.png")  # no object
    return folder


@pytest.mark.parametrize("mu", ["0", "-1"])
def test_eval_refuses_mu_before_any_image(capsys, silhouettes, no_work, mu):
    _one_line(*call_cli(capsys, "eval", "silhouettes", silhouettes, "--mu", mu), "--mu")


def test_eval_library_refuses_mu_before_any_image(silhouettes, monkeypatch):
    import fcgrasp.evaluation.datasets as ds

    monkeypatch.setattr(ds, "contour_from_image", lambda *a, **k: pytest.fail("work started"))
    for mu in (0.0, -1.0, float("nan")):
        with pytest.raises(ValueError, match="^mu: "):
            ds.evaluate_silhouettes(silhouettes, mu=mu)
        with pytest.raises(ValueError, match="^mu: "):
            ds.evaluate_cornell(silhouettes, mu=mu)


def _strict(text):
    def refuse(token):
        raise AssertionError(f"non-JSON token {token}")

    return json.loads(text, parse_constant=refuse)


def test_eval_json_has_null_never_nan(capsys, silhouettes, tmp_path):
    out = tmp_path / "rep.json"
    code, _, err = call_cli(capsys, "eval", "silhouettes", silhouettes, "--json", out)
    assert code == 0, err
    doc = _strict(out.read_text())
    blank = next(im for im in doc["images"] if im["name"] == "blank")
    assert blank["status"] == "error" and blank["quality"] is None and blank["opening"] is None
    code, stdout, err = call_cli(capsys, "eval", "silhouettes", silhouettes, "--json", "-")
    assert _strict(stdout)["images"][0]["name"] in ("blank", "ellipse")


def test_json_writer_is_strict():
    from fcgrasp.cli.common import finite_json, json_text

    assert finite_json({"a": [1.0, float("nan")], "b": (float("inf"),), "c": "x"}) == \
        {"a": [1.0, None], "b": [None], "c": "x"}
    assert json_text({"q": np.float64("nan")}) == '{"q": null}'


# --- outputs checked before work ---------------------------------------------------------------

def _output_cases(tmp_path, blob_csv, ellipse_png):
    missing = tmp_path / "no" / "such" / "dir"
    a_dir = tmp_path / "adir"
    a_dir.mkdir()
    return [
        (["synth", blob_csv, "--json", missing / "g.json"], "--json", "does not exist"),
        (["synth", blob_csv, "--plot", missing / "g.png"], "--plot", "does not exist"),
        (["synth", blob_csv, "--json", a_dir], "--json", "is a folder"),
        (["synth", blob_csv, "--plot", tmp_path / "g.xyz"], "--plot", "ending in"),
        (["synth", blob_csv, "--plot", "-"], "--plot", "standard output"),
        (["synth", blob_csv, "--json", "/proc/fcgrasp.json"], "--json", "cannot write"),
        (["synth", blob_csv, "--json", "/dev/null"], "--json", "not a regular file"),
        (["synth", blob_csv, "--json", blob_csv], "--json", "is an input"),
        (["synth", ellipse_png, "--plot", ellipse_png], "--plot", "is an input"),
        (["synth", blob_csv, "--json", tmp_path / "x", "--plot", tmp_path / "x"], "--plot",
         "also the --json output"),
        (["synth", blob_csv, "--jsonl", missing / "g.jsonl"], "--jsonl", "does not exist"),
        (["demo", "--plot", missing / "d.png"], "--plot", "does not exist"),
        (["reach", blob_csv, "--animation", tmp_path / "a.avi"], "--animation", "ending in"),
        (["reach", blob_csv, "--animation", missing / "a.gif"], "--animation", "does not exist"),
        (["reach", blob_csv, "--plot", a_dir], "--plot", "is a folder"),
        (["reach", blob_csv, "--json", blob_csv], "--json", "is an input"),
        (["track", ellipse_png, "--video", tmp_path / "v.avi"], "--video", "ending in"),
        (["track", ellipse_png, "--video", missing / "v.mp4"], "--video", "does not exist"),
        (["track", ellipse_png, "--jsonl", missing / "t.jsonl"], "--jsonl", "does not exist"),
        (["track", ellipse_png, "--plot", ellipse_png], "--plot", "is an input"),
        (["track", tmp_path, "--plot", ellipse_png], "--plot", "is an input"),
        (["eval", "silhouettes", tmp_path, "--json", missing / "r.json"], "--json",
         "does not exist"),
        (["eval", "silhouettes", tmp_path, "--json", ellipse_png], "--json", "is an input"),
        (["eval", "silhouettes", tmp_path, "--figures", missing / "figs"], "--figures",
         "does not exist"),
        (["eval", "silhouettes", tmp_path, "--figures", blob_csv], "--figures", "not a folder"),
        (["eval", "silhouettes", tmp_path, "--figures", tmp_path], "--figures", "input folder"),
    ]


def test_every_output_is_checked_before_work(capsys, tmp_path, blob_csv, ellipse_png, no_work):
    before = {p: p.read_bytes() for p in (blob_csv, ellipse_png)}
    for args, flag, words in _output_cases(tmp_path, blob_csv, ellipse_png):
        code, out, err = call_cli(capsys, *args)
        line = _one_line(code, out, err, flag, words)
        user_path = str(args[args.index(flag) + 1])
        assert repr(user_path) in line or user_path in line, line
        assert ".fcgrasp-" not in line
    assert {p: p.read_bytes() for p in before} == before  # no input was replaced


def test_no_file_is_left_when_the_second_output_fails(capsys, tmp_path, blob_csv, monkeypatch,
                                                       leftovers):
    import fcgrasp.plots

    def broken(figure, path, **kwargs):
        raise OSError(28, "No space left on device", path)

    monkeypatch.setattr(fcgrasp.plots, "save_figure", broken)
    out, fig = tmp_path / "g.json", tmp_path / "g.png"
    code, _, err = call_cli(capsys, "synth", blob_csv, "--json", out, "--plot", fig)
    line = _one_line(code, "", err, "No space left", str(fig))
    assert ".fcgrasp-" not in line
    assert not out.exists() and not fig.exists() and leftovers(tmp_path) == []


# --- no prefix matching --------------------------------------------------------------------

def test_no_option_is_taken_for_a_longer_one(capsys, blob_csv, ellipse_png, no_work):
    _one_line(*call_cli(capsys, "track", ellipse_png, "--json", "x.json"), "unrecognized",
              "--json")
    _one_line(*call_cli(capsys, "synth", blob_csv, "--max", "5"), "unrecognized")
    _one_line(*call_cli(capsys, "reach", blob_csv, "--anim", "a.gif"), "unrecognized")
    _one_line(*call_cli(capsys, "eval", "silhouettes", ".", "--fig", "f"), "unrecognized")


def test_every_parser_refuses_abbreviations():
    from fcgrasp.cli.main import build_parser

    parser = build_parser()
    assert parser.allow_abbrev is False
    assert set(parser.commands) == {"synth", "batch", "demo", "eval", "track", "reach"}
    assert all(p.allow_abbrev is False for p in parser.commands.values())


# --- interrupted runs --------------------------------------------------------------------------

@pytest.fixture
def many_inputs(tmp_path, write_csv):
    folder = tmp_path / "in"
    folder.mkdir()
    pts = star(amplitude=0.2, lobes=5).sample(300)
    return [write_csv(folder / f"s{k:03d}.csv", pts * (1.0 + 0.01 * k)) for k in range(3)]


@pytest.mark.parametrize("how, code, word", [("interrupt", 130, "interrupted"),
                                             ("sigterm", 143, "terminated")])
def test_an_interrupted_batch_leaves_nothing(capsys, tmp_path, many_inputs, monkeypatch,
                                             leftovers, how, code, word):
    import fcgrasp.synthesis

    real, calls = fcgrasp.synthesis.synthesize, []

    def synthesize(*args, **kwargs):
        calls.append(1)
        if len(calls) == 2:
            if how == "interrupt":
                raise KeyboardInterrupt
            os.kill(os.getpid(), signal.SIGTERM)  # main's handler raises in this thread
        return real(*args, **kwargs)

    monkeypatch.setattr(fcgrasp.synthesis, "synthesize", synthesize)
    out = tmp_path / "all.jsonl"
    before = signal.getsignal(signal.SIGTERM)
    result = call_cli(capsys, "synth", *many_inputs, "--jsonl", out)
    line = _one_line(*result, word, exit_code=code)
    assert line == f"fcgrasp: {word}"
    assert not out.exists() and leftovers(tmp_path) == []
    assert signal.getsignal(signal.SIGTERM) == before  # main restores the handler


def _env():
    return dict(os.environ, MPLBACKEND="Agg")


def test_sigterm_in_a_real_process_removes_the_hidden_output(tmp_path, write_csv, leftovers):
    folder = tmp_path / "in"
    folder.mkdir()
    pts = star(amplitude=0.2, lobes=5).sample(300)
    for k in range(400):
        write_csv(folder / f"s{k:03d}.csv", pts * (1.0 + 0.001 * k))
    out = tmp_path / "all.jsonl"
    proc = subprocess.Popen([sys.executable, "-m", "fcgrasp", "synth", str(folder / "*.csv"),
                             "--jsonl", str(out)], stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True, env=_env())
    try:
        deadline = time.monotonic() + 120
        while not leftovers(tmp_path) and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.05)  # until the hidden .jsonl is being written
        assert proc.poll() is None, "the run ended before it could be terminated"
        time.sleep(0.3)
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 143, err
    assert err.strip().splitlines()[-1] == "fcgrasp: terminated" and "Traceback" not in err
    assert not out.exists() and leftovers(tmp_path) == []


def test_a_signal_in_numbas_unpickling_of_a_kernel_is_sent_again_later():
    """A SIGTERM that lands while numba unpickles a cached kernel (Python called from C,
    whose exception C turns into SystemErrors: a traceback, exit 1) is deferred, as one in
    a finalizer is; anywhere else it is raised at once."""
    import os as _os

    import fcgrasp._kernels.cache  # noqa: F401  (loaded by any command that runs kernels)
    from fcgrasp.cli.main import in_fragile_frame

    namespace = {}
    fake = _os.path.join(_os.sep, "site", "numba", "core", "serialize.py")
    exec(compile("import sys\ndef inner():\n    return sys._getframe()\nf = inner()\n",
                 fake, "exec"), namespace)
    assert in_fragile_frame(namespace["f"])

    def caller():  # a frame of ours whose caller chain holds the fragile file
        return sys._getframe()
    exec(compile("def call(g):\n    return g()\n", fake, "exec"), namespace)
    assert in_fragile_frame(namespace["call"](caller))
    assert not in_fragile_frame(sys._getframe())
    assert not in_fragile_frame(None)


def test_a_closed_stdout_ends_quietly_with_141(blob_csv):
    with subprocess.Popen([sys.executable, "-m", "fcgrasp", "synth", str(blob_csv), "--json",
                           "-"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                          env=_env()) as proc:
        proc.stdout.close()  # like `| head -c 0`: the reader is gone before the JSON is written
        err = proc.stderr.read().decode()
        proc.wait(timeout=120)
    assert proc.returncode == 141, err
    assert [ln for ln in err.splitlines() if "compiling the kernels" not in ln] == [], err


def test_an_earlier_output_beside_the_inputs_is_not_an_input(capsys, silhouettes, tmp_path,
                                                              ellipse_png):
    """Rerunning into the data folder: a report or a .jsonl there is not an image the run reads."""
    report = silhouettes / "report.json"
    report.write_text("{}")
    code, _, err = call_cli(capsys, "eval", "silhouettes", silhouettes, "--json", report)
    assert code == 0, err
    assert json.loads(report.read_text())["images"]
    frames = tmp_path / "frames"
    frames.mkdir()
    ellipse_png.rename(frames / "f0.png")
    out = frames / "track.jsonl"
    out.write_text("")
    code, _, err = call_cli(capsys, "track", frames, "--jsonl", out)
    assert code == 0, err
    assert json.loads(out.read_text().splitlines()[0])["frame"] == 0


def test_an_output_onto_a_depth_image_the_pattern_names_is_refused(capsys, tmp_path,
                                                                   ellipse_png, no_work):
    depth = tmp_path / "ellipse_depth.png"
    depth.write_bytes(b"depth")
    code, out, err = call_cli(capsys, "synth", ellipse_png, "--depth-pattern",
                              "{stem}_depth.png", "--plot", depth)
    _one_line(code, out, err, "--plot", "is an input")
    assert depth.read_bytes() == b"depth"


def test_an_interrupted_eval_leaves_no_figure(capsys, silhouettes, tmp_path, monkeypatch,
                                              leftovers):
    import shutil

    import fcgrasp.evaluation.datasets as ds

    shutil.copy(silhouettes / "ellipse.png", silhouettes / "ellipse2.png")
    real, calls = ds.synthesize, []

    def synthesize(*args, **kwargs):
        calls.append(1)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real(*args, **kwargs)

    monkeypatch.setattr(ds, "synthesize", synthesize)
    figures = tmp_path / "figs"
    code, out, err = call_cli(capsys, "eval", "silhouettes", silhouettes, "--figures", figures,
                              "--json", tmp_path / "r.json")
    _one_line(code, out, err, "interrupted", exit_code=130)
    assert not figures.exists() and not (tmp_path / "r.json").exists()
    assert leftovers(tmp_path) == []
    monkeypatch.setattr(ds, "synthesize", real)
    code, _, err = call_cli(capsys, "eval", "silhouettes", silhouettes, "--figures", figures)
    assert code == 0, err
    assert sorted(p.name for p in figures.iterdir()) == ["ellipse.png", "ellipse2.png"]
    assert leftovers(tmp_path) == []


@pytest.mark.parametrize("exc", ["Terminated", "KeyboardInterrupt"])
def test_a_signal_that_lands_in_a_finalizer_is_delivered_again(exc):
    # Python prints and drops an exception raised in __del__; SIGTERM or Ctrl-C arriving
    # there must still end the run (the signal is raised once more, outside the finalizer)
    import importlib

    cli_main = importlib.import_module("fcgrasp.cli.main")
    error = cli_main.Terminated if exc == "Terminated" else KeyboardInterrupt
    previous = signal.getsignal(signal.SIGINT)

    class Finalized:
        def __del__(self):
            raise error()

    signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        with pytest.raises(error):
            with cli_main._signals():
                Finalized()          # its finalizer raises at once: dropped by Python
                deadline = time.monotonic() + 10.0
                while time.monotonic() < deadline:   # ... and the signal lands here
                    pass
                pytest.fail("the signal's exception was lost in the finalizer")
    finally:
        signal.signal(signal.SIGINT, previous)
