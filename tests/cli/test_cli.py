"""The fcgrasp command: exit codes, JSON, figures, errors.

One real subprocess per command (``synth``, ``demo``, the console script's
``--version``) shows start-up, exit code and output as a user sees them; the
options and usage errors run in process (``call_cli``: ``main([...])``), which
gives the same exit code, stdout and stderr without a Python and numba start-up
per case.
"""

import json
import math
import os
import subprocess

import numpy as np
import pytest

from fcgrasp.shapes import phone_outline, star
from common import ALPHA, blob_points, call_cli, ellipse_points, exact_theta, run_cli

JSON_KEYS = {"status", "force_closure", "quality", "mu", "alpha_deg", "iterations", "elapsed_ms",
             "opening", "contour", "contacts"}
CONTACT_KEYS = {"s", "fraction", "point", "normal", "theta_deg"}


@pytest.fixture
def csv_blob(tmp_path):
    path = tmp_path / "blob.csv"
    pts = blob_points(300)
    path.write_text("x,y\n" + "\n".join(f"{x},{y}" for x, y in pts) + "\n")
    return path


def _check_json(doc, input_points=None):
    assert set(doc) >= JSON_KEYS
    assert set(doc["contour"]) == {"length", "harmonics", "fit_rms", "fit_max", "fit_rms_r", "fit_max_r"}
    assert len(doc["contacts"]) == 2
    for c in doc["contacts"]:
        assert set(c) >= CONTACT_KEYS
        assert math.isclose(np.linalg.norm(c["normal"]), 1.0, abs_tol=1e-9)
        assert 0.0 <= c["fraction"] < 1.0
    pts = np.array([c["point"] for c in doc["contacts"]])
    nrm = np.array([c["normal"] for c in doc["contacts"]])
    th = np.degrees(exact_theta(pts, nrm))
    np.testing.assert_allclose(th, [c["theta_deg"] for c in doc["contacts"]], atol=1e-6)
    assert doc["opening"] == pytest.approx(np.linalg.norm(pts[0] - pts[1]))
    if doc["force_closure"]:
        assert max(th) <= math.degrees(ALPHA) + 1e-9
    if input_points is not None:  # contacts lie on the input outline (input coordinates)
        d = np.min(np.linalg.norm(input_points[None] - pts[:, None], axis=2), axis=1)
        assert d.max() < 0.05 * np.ptp(input_points)


def test_synth_csv_with_header_to_json_stdout(csv_blob):
    r = run_cli("synth", csv_blob, "--json", "-")  # the real subprocess of synth
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    assert doc["force_closure"] is True and doc["status"] == "converged"
    _check_json(doc, blob_points(300))


def test_synth_npy_with_start_law_and_outputs(tmp_path, capsys):
    path = tmp_path / "ell.npy"
    np.save(path, ellipse_points(3.0, 2.0, 200) + [100.0, 50.0])
    out, fig = tmp_path / "g.json", tmp_path / "g.png"
    code, stdout, err = call_cli(capsys, "synth", path, "--start", "0.1,0.6", "--law",
                                 "gradient", "--max-iter", "3000", "--json", out, "--plot", fig,
                                 "--mu", "0.5")
    assert code == 0, err
    doc = json.loads(out.read_text())
    _check_json(doc)
    assert doc["mu"] == 0.5 and doc["iterations"] > 1
    assert fig.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "force closure" in stdout
    assert not [p for p in os.listdir(tmp_path) if p.startswith(".fcgrasp-")]


def test_synth_csv_without_header_and_harmonics(tmp_path, capsys):
    path = tmp_path / "phone.csv"
    np.savetxt(path, phone_outline(), delimiter=",")
    code, out, err = call_cli(capsys, "synth", path, "--harmonics", "64", "--starts", "8",
                              "--json", "-")
    assert code == 0, err
    doc = json.loads(out)
    assert doc["contour"]["harmonics"] == 64 and doc["starts"] == 8


def test_synth_silhouette_image(tmp_path, capsys):
    from PIL import Image

    img = np.zeros((120, 160), dtype=np.uint8)
    yy, xx = np.mgrid[:120, :160]
    img[((xx - 80) / 50.0) ** 2 + ((yy - 60) / 30.0) ** 2 <= 1] = 255
    path = tmp_path / "ellipse.png"
    Image.fromarray(img).save(path)
    code, out, err = call_cli(capsys, "synth", path, "--json", "-")
    assert code == 0, err
    doc = json.loads(out)
    _check_json(doc)
    pts = np.array([c["point"] for c in doc["contacts"]])
    # pixel coordinates (x = col, y = row): the minor-axis ends (80, 30) and (80, 90)
    np.testing.assert_allclose(np.sort(pts[:, 1]), [30.0, 90.0], atol=1.0)
    np.testing.assert_allclose(pts[:, 0], [80.0, 80.0], atol=1.0)


def test_no_force_closure_exits_1_and_still_writes_json(tmp_path, capsys):
    path = tmp_path / "star.npy"
    np.save(path, star(amplitude=0.2, lobes=5).sample(400))
    out = tmp_path / "g.json"
    code, stdout, err = call_cli(capsys, "synth", path, "--mu", "1e-6", "--max-iter", "2",
                                 "--starts", "4", "--json", out)
    assert code == 1, err
    doc = json.loads(out.read_text())
    assert doc["force_closure"] is False and doc["status"] == "no_force_closure"
    assert "NO force closure" in stdout


@pytest.mark.parametrize("args,needle", [
    (["synth", "missing.csv"], "no such file"),
    (["synth", "{bad}", "--mu", "-1"], "mu: expected a positive"),
    (["synth", "{bad}", "--mu", "abc"], "expected a number"),
    (["synth", "{bad}", "--mu", "nan"], "expected a finite number"),
    (["synth", "{bad}", "--start", "0.3,0.3"], "must differ"),
    (["synth", "{bad}", "--start", "0.3,1.2"], "[0, 1)"),
    (["synth", "{bad}", "--start", "0.3"], "expected F1,F2"),
    (["synth", "{bad}", "--starts", "0"], "expected an integer from 1 to"),
    (["synth", "{bad}", "--law", "fast"], "invalid choice"),
    (["synth", "{bad}", "--json", "/nonexistent/dir/g.json"], "does not exist"),
    (["synth", "{few}"], "at least 8 distinct points"),
    (["synth", "{nan}"], "NaN"),
    (["synth", "{eight}"], "intersects itself"),
    (["synth", "{flat}"], "zero area"),
    (["synth", "{text}"], "not two numbers"),
    (["synth", "{noimg}"], "cannot read image"),
    (["synth", "{blank}"], "no object"),
    (["synth", "{xyz}"], "unsupported file type"),
    (["frobnicate"], "invalid choice"),
    (["synth"], "required"),
])
def test_bad_input_exits_2_with_one_line(tmp_path, monkeypatch, capsys, args, needle):
    from PIL import Image

    t = 2 * np.pi * np.arange(60) / 60
    files = {
        "bad": ellipse_points(2, 1, 50),
        "few": ellipse_points(2, 1, 7),
        "nan": np.where(np.arange(100)[:, None] == 5, np.nan, ellipse_points(2, 1, 100)),
        "eight": np.column_stack([np.sin(t), np.sin(t) * np.cos(t) * (1.5 + np.sin(t))]),
        "flat": np.column_stack([np.arange(20.0), 2 * np.arange(20.0)]),
    }
    subs = {}
    for name, arr in files.items():
        p = tmp_path / f"{name}.csv"
        np.savetxt(p, arr, delimiter=",")
        subs[name] = str(p)
    (tmp_path / "text.csv").write_text("x,y\n1,2\nfoo,bar\n")
    subs["text"] = str(tmp_path / "text.csv")
    (tmp_path / "noimg.png").write_bytes(b"not a png at all")
    subs["noimg"] = str(tmp_path / "noimg.png")
    Image.fromarray(np.full((50, 50), 200, dtype=np.uint8)).save(tmp_path / "blank.png")
    subs["blank"] = str(tmp_path / "blank.png")
    (tmp_path / "shape.xyz").write_text("1 2\n")
    subs["xyz"] = str(tmp_path / "shape.xyz")
    args = [a.format(**subs) for a in args]
    monkeypatch.chdir(tmp_path)  # "missing.csv" is relative
    code, out, err = call_cli(capsys, *args)  # an exception escaping main() fails the test
    assert code == 2, (out, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert needle in lines[0]
    assert "Traceback" not in err


def test_demo_writes_the_figure_and_a_summary(tmp_path):
    r = run_cli("demo", "--json", tmp_path / "demo.json", cwd=tmp_path)  # the real subprocess
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "fcgrasp-demo.png").read_bytes()[:4] == b"\x89PNG"
    doc = json.loads((tmp_path / "demo.json").read_text())
    assert doc["force_closure"] and doc["quality"] >= 0.99
    assert "demo" in r.stdout and "quality" in r.stdout


def test_console_script_is_installed():
    import shutil

    exe = shutil.which("fcgrasp")
    assert exe is not None, "the fcgrasp console script is not on PATH"
    r = subprocess.run([exe, "--version"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0 and r.stdout.startswith("fcgrasp ")


@pytest.fixture
def pen_npy(tmp_path):
    from fcgrasp.shapes import pen

    path = tmp_path / "pen.npy"
    np.save(path, pen(10.0, 1.0).sample(600))
    return path


def test_synth_with_constraints_writes_their_report(pen_npy, capsys):
    code, out, err = call_cli(capsys, "synth", pen_npy, "--max-opening", "3", "--prefer-center",
                              "--avoid", "0.9:0.95", "--min-opening", "0.5", "--gain",
                              "max_opening=6", "--json", "-")
    assert code == 0, err
    doc = json.loads(out)
    _check_json(doc)
    assert doc["opening"] < 3.0
    assert [c["name"] for c in doc["constraints"]] == ["max_opening", "min_opening", "avoid",
                                                       "center"]
    assert all(c["holds"] for c in doc["constraints"])


def test_no_grasp_within_the_constraints_exits_1_naming_it(pen_npy, tmp_path, capsys):
    out = tmp_path / "g.json"
    code, _, err = call_cli(capsys, "synth", pen_npy, "--max-opening", "0.3", "--json", out)
    assert code == 1, err
    doc = json.loads(out.read_text())
    assert doc["force_closure"] is False
    assert doc["status"] == "violated" and doc["violated"] == ["max_opening"]
    assert doc["constraints"][0]["name"] == "max_opening"


@pytest.mark.parametrize("args,needle", [
    (["--max-opening", "0"], "--max-opening: expected a positive number"),
    (["--max-opening", "-1"], "--max-opening: expected a positive number"),
    (["--max-opening", "2", "--min-opening", "3"], "must be below max_opening"),
    (["--opening-goal", "1"], "--opening-goal: needs --max-opening"),
    (["--avoid", "0.2:1.5"], "avoid end: expected a fraction"),
    (["--avoid", "0.5:0.49"], "covers the whole contour"),
    (["--avoid", "0.5"], "expected F1:F2"),
    (["--max-opening", "3", "--gain", "max_opening=0.5"], "breaks the priority order"),
    (["--max-opening", "3", "--gain", "speed=2"], "--gain: unknown constraint 'speed'"),
    (["--gain", "center=2"], "--gain: no center constraint was given"),
])
def test_bad_constraint_options_exit_2(pen_npy, capsys, args, needle):
    code, out, err = call_cli(capsys, "synth", pen_npy, *args)
    assert code == 2, (out, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0], err


def test_outputs_have_ordinary_permissions(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    code, _, err = call_cli(capsys, "demo", "--json", tmp_path / "d.json", "--plot",
                            tmp_path / "d.png")
    assert code == 0, err
    mask = os.umask(0)
    os.umask(mask)
    for name in ("d.json", "d.png"):
        assert (tmp_path / name).stat().st_mode & 0o777 == 0o666 & ~mask
