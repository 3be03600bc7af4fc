"""Many inputs per command: ``fcgrasp synth A B 'glob/*' --jsonl OUT``.

One JSON line per input in input order, named by ``"input"``; a bad input is an
error line and the run goes on; exit 0 only when every input gave a grasp, 1
otherwise, 2 for usage errors before any input is read. Photos find their depth
image by name (``--depth-pattern``).
"""

import json

import numpy as np
import pytest
from PIL import Image

from common import call_cli
from fcgrasp.shapes import ellipse, star


def _lines(text):
    return [json.loads(ln) for ln in text.splitlines() if ln.strip()]


@pytest.fixture
def folder(tmp_path, write_csv):
    """Three good outlines in a folder, and a file that is not an outline."""
    d = tmp_path / "shapes"
    d.mkdir()
    for k, (a, b) in enumerate([(3.0, 2.0), (2.0, 1.0), (4.0, 1.5)]):
        write_csv(d / f"e{k}.csv", ellipse(a, b).sample(200))
    (d / "bad.csv").write_text("x,y\n1,2\nfoo,bar\n")
    return d


def test_many_inputs_one_line_each_in_order(capsys, tmp_path, folder):
    out = tmp_path / "all.jsonl"
    code, stdout, err = call_cli(capsys, "synth", folder / "e2.csv", str(folder / "e[01].csv"),
                                 folder / "missing.csv", folder / "bad.csv", "--jsonl", out)
    assert code == 1, err  # some inputs gave no grasp
    lines = _lines(out.read_text())
    assert [ln["input"] for ln in lines] == [str(folder / n) for n in
                                              ("e2.csv", "e0.csv", "e1.csv", "missing.csv",
                                               "bad.csv")]
    for ln in lines[:3]:
        assert ln["force_closure"] is True and ln["status"] == "converged"
        assert len(ln["contacts"]) == 2 and ln["compile_ms"] >= 0.0
    missing, bad = lines[3:]
    assert missing["status"] == "error" and "no such file" in missing["error"]
    assert missing["error"].startswith("INPUT:")  # the command's name for the input
    assert bad["status"] == "error" and "not two numbers" in bad["error"]
    assert set(missing) == {"input", "status", "error"}
    assert "5 inputs: 3 with a force-closure grasp, 0 without, 2 errors" in stdout


def test_a_glob_is_expanded_by_fcgrasp_and_all_grasps_exit_0(capsys, folder):
    (folder / "bad.csv").unlink()
    code, stdout, err = call_cli(capsys, "synth", str(folder / "*.csv"), "--jsonl", "-")
    assert code == 0, err
    lines = _lines(stdout)  # only JSON lines on stdout
    assert [ln["input"] for ln in lines] == [str(folder / f"e{k}.csv") for k in range(3)]


def test_a_batch_without_grasps_exits_1_and_no_jsonl_prints_a_line_each(capsys, tmp_path,
                                                                        write_csv):
    a = write_csv(tmp_path / "a.csv", star(amplitude=0.2, lobes=5).sample(400))
    b = write_csv(tmp_path / "b.csv", ellipse(3.0, 2.0).sample(200))
    code, stdout, err = call_cli(capsys, "synth", a, b, "--mu", "1e-6", "--max-iter", "2",
                                 "--starts", "4")
    assert code == 1, err
    lines = stdout.strip().splitlines()
    assert lines[0].startswith("a.csv: NO force closure") and lines[1].startswith("b.csv:")
    assert lines[-1].startswith("2 inputs:")


def test_one_input_with_jsonl_is_a_batch_of_one(capsys, tmp_path, folder):
    out = tmp_path / "one.jsonl"
    code, _, err = call_cli(capsys, "synth", folder / "missing.csv", "--jsonl", out)
    assert code == 1, err  # an input error is a line, not a usage error
    assert _lines(out.read_text())[0]["status"] == "error"


@pytest.mark.parametrize("extra, flag", [
    (["--json", "{tmp}/g.json"], "--json"),
    (["--plot", "{tmp}/g.png"], "--plot"),
    (["--depth", "{tmp}/d.tiff"], "--depth"),
])
def test_single_input_outputs_are_refused_with_several(capsys, tmp_path, folder, no_work,
                                                       extra, flag):
    extra = [e.format(tmp=tmp_path) for e in extra]
    code, out, err = call_cli(capsys, "synth", folder / "e0.csv", folder / "e1.csv", *extra)
    assert code == 2, (out, err)
    line, = err.strip().splitlines()
    assert line.startswith(f"fcgrasp: error: {flag}:") and "2 inputs" in line
    assert ("--depth-pattern" if flag == "--depth" else "--jsonl") in line


@pytest.mark.parametrize("args, words", [
    (["{folder}/*.png", "--jsonl", "-"], "no file matches"),
    (["{folder}/e0.csv", "--depth-pattern", "d.tiff"], "END:NEW"),
    (["{folder}/e0.csv", "--depth-pattern", "{{stem}}_{{x}}.png"], "only {stem}"),
    (["{folder}/e0.csv", "--depth-pattern", "r.png:d.tiff", "--depth", "x.tiff"], "not both"),
    (["{folder}/e0.csv", "{folder}/e1.csv", "--mu", "0", "--jsonl", "-"], "--mu"),
    (["{folder}/e0.csv", "{folder}/e1.csv", "--start", "0.3,0.3", "--jsonl", "-"], "--start"),
    (["{folder}/e0.csv", "{folder}/e1.csv", "--target-quality", "2", "--jsonl", "-"],
     "--target-quality"),
    (["{folder}/e0.csv", "{folder}/e1.csv", "--jsonl", "{folder}/e1.csv"], "is an input"),
    (["{folder}/e0.csv", "--jsonl", "-", "--json", "-"], "--json: give either --json or --jsonl"),
])
def test_usage_errors_of_a_batch_come_before_any_input(capsys, folder, no_work, args, words):
    args = [a.format(folder=folder) for a in args]
    code, out, err = call_cli(capsys, "synth", *args)
    assert code == 2 and out == "", (out, err)
    line, = err.strip().splitlines()
    assert words in line, line


def test_progress_line_on_request(capsys, tmp_path, folder):
    (folder / "bad.csv").unlink()
    code, _, err = call_cli(capsys, "synth", str(folder / "*.csv"), "--jsonl",
                            tmp_path / "p.jsonl", "--progress", "always")
    assert code == 0
    assert "synth [" in err and "3/3 inputs" in err


# --- photos and their depth images by name -----------------------------------------------------

ROWS, COLS = 160, 220


def _object(shift):
    yy, xx = np.mgrid[:ROWS, :COLS]
    return ((xx - 110 - shift) / 30.0) ** 2 + ((yy - 80) / 12.0) ** 2 <= 1


def _photo(path, shift=0):
    """A dark ellipse on light paper (the colour cue alone finds it)."""
    rng = np.random.default_rng(shift)
    img = np.full((ROWS, COLS, 3), 220.0) + rng.normal(0, 2, (ROWS, COLS, 3))
    img[_object(shift)] = (40, 40, 45)
    Image.fromarray(np.clip(img, 0, 255).astype(np.uint8)).save(path)


def _depth(path, shift=0):
    """The table at 600 mm with noise, the object 30 mm nearer the camera."""
    rng = np.random.default_rng(10 + shift)
    d = 600.0 + rng.normal(0, 0.5, (ROWS, COLS))
    d[_object(shift)] -= 30.0
    Image.fromarray(d.astype(np.float32)).save(path)


@pytest.fixture
def cornell(tmp_path):
    """Cornell's naming: pcdNNNNr.png photos, pcdNNNNd.tiff depth images (one missing)."""
    d = tmp_path / "cornell"
    d.mkdir()
    for k in range(3):
        _photo(d / f"pcd{k:04d}r.png", shift=4 * k)
        if k != 1:
            _depth(d / f"pcd{k:04d}d.tiff", shift=4 * k)
    return d


def test_depth_pattern_pairs_cornell_photos_by_name(capsys, tmp_path, cornell):
    out = tmp_path / "c.jsonl"
    code, _, err = call_cli(capsys, "synth", str(cornell / "pcd*r.png"), "--depth-pattern",
                            "r.png:d.tiff", "--jsonl", out)
    assert code == 1, err  # pcd0001 has no depth image
    lines = _lines(out.read_text())
    assert [ln["input"] for ln in lines] == [str(cornell / f"pcd{k:04d}r.png") for k in range(3)]
    assert "depth" in lines[0]["image"]["segmentation"]
    assert "depth" in lines[2]["image"]["segmentation"]
    assert lines[1]["status"] == "error" and "pcd0001d.tiff" in lines[1]["error"]
    assert "no such file" in lines[1]["error"]


def test_depth_pattern_with_stem_and_for_one_input(capsys, tmp_path):
    _photo(tmp_path / "mug.png")
    _depth(tmp_path / "mug_depth.tiff")
    code, out, err = call_cli(capsys, "synth", tmp_path / "mug.png", "--depth-pattern",
                              "{stem}_depth.tiff", "--json", "-")
    assert code == 0, err
    assert "depth" in json.loads(out)["image"]["segmentation"]
    code, out, err = call_cli(capsys, "synth", tmp_path / "mug.png", "--depth-pattern",
                              "{stem}_d.tiff")
    assert code == 2 and "mug_d.tiff" in err  # one input: a usage error, as --depth's


def test_depth_for_names():
    from fcgrasp.cli.synth import depth_for

    assert depth_for("a/pcd0100r.png", "r.png:d.tiff") == "a/pcd0100d.tiff"
    assert depth_for("a/x.png", "{stem}.tiff") == "a/x.tiff"
    assert depth_for("a/x.png", "../depth/{stem}.tiff") == "a/../depth/x.tiff"
    with pytest.raises(ValueError, match="^depth: 'x.png' does not end with 'r.png'"):
        depth_for("a/x.png", "r.png:d.tiff")
