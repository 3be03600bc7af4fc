"""``fcgrasp track`` on synthetic videos the tests render: one real subprocess, the rest in process.

The video is an ellipse translating, rotating and deforming; every frame's grasp
from the JSON lines is checked against the exact ellipse of that frame.
"""

import json
import math
from types import SimpleNamespace

import numpy as np
import pytest

from common import ALPHA, call_cli, ellipse_frame, exact_theta, run_cli

SHAPE = (240, 320)  # rows, cols
N_FRAMES = 30
#: Contacts are on the traced outline's fit: within a pixel of the true edge.
ON_EDGE_PX = 1.0
#: The fit's normals against the exact ones (the outline is traced from pixels).
NORMAL_DEG = 3.0
JSON_KEYS = {"frame", "status", "force_closure", "quality", "contacts", "elapsed_ms"}


@pytest.fixture
def run(capsys):
    """``fcgrasp track ARGS`` in process, with the fields of a finished subprocess."""
    def call(*args):
        code, out, err = call_cli(capsys, "track", *args)
        return SimpleNamespace(returncode=code, stdout=out, stderr=err)

    return call


def ellipse_at(k, n=N_FRAMES):
    """Exact parameters of frame k: a, b, angle, centre (pixels, x = col, y = row)."""
    t = k / (n - 1)
    return (70.0 + 15.0 * t, 60.0 - 25.0 * t, math.radians(50.0) * t,
            np.array([130.0 + 60.0 * t, 120.0 + 5.0 * t]))


def render(k, n=N_FRAMES, supersample=4):
    """Frame k: the fraction of each pixel's sub-pixel centres inside the exact ellipse."""
    a, b, beta, c = ellipse_at(k, n)
    rows, cols = SHAPE
    off = (np.arange(supersample) + 0.5) / supersample - 0.5
    y = (np.arange(rows)[:, None] + off[None, :]).ravel()
    x = (np.arange(cols)[:, None] + off[None, :]).ravel()
    dx = x[None, :] - c[0]
    dy = y[:, None] - c[1]
    u = (math.cos(beta) * dx + math.sin(beta) * dy) / a
    v = (-math.sin(beta) * dx + math.cos(beta) * dy) / b
    inside = (u * u + v * v <= 1.0).reshape(rows, supersample, cols, supersample)
    return np.rint(255 * inside.mean(axis=(1, 3))).astype(np.uint8)


def check_against_exact(doc, k, n=N_FRAMES):
    """The frame's grasp is force closure on the exact ellipse of frame k."""
    a, b, beta, c = ellipse_at(k, n)
    pts = np.array([ct["point"] for ct in doc["contacts"]])
    rot = np.array([[math.cos(beta), -math.sin(beta)], [math.sin(beta), math.cos(beta)]])
    local = (pts - c) @ rot
    phi = np.arctan2(local[:, 1] / b, local[:, 0] / a)
    on, n_local, _ = ellipse_frame(a, b, phi)
    gap = np.linalg.norm(local - on, axis=1)  # to the point of the same eccentric angle
    assert gap.max() < ON_EDGE_PX, f"frame {k}: contacts {gap.max():.2f} px off the edge"
    normals = n_local @ rot.T
    theta = exact_theta(pts, normals)
    assert theta.max() <= ALPHA, f"frame {k}: exact max theta {math.degrees(theta.max()):.2f} deg"
    reported = np.array([ct["normal"] for ct in doc["contacts"]])
    err = np.degrees(np.arccos(np.clip(np.sum(reported * normals, axis=1), -1, 1)))
    assert err.max() < NORMAL_DEG, f"frame {k}: normals {err.max():.2f} deg from the exact ones"


def read_jsonl(path):
    return [json.loads(line) for line in path.read_text().splitlines()]


@pytest.fixture(scope="module")
def frames():
    return [render(k) for k in range(N_FRAMES)]


@pytest.fixture(scope="module")
def gif_video(tmp_path_factory, frames):
    import imageio.v3 as iio

    path = tmp_path_factory.mktemp("video") / "ellipse.gif"
    iio.imwrite(path, np.stack(frames), duration=50, loop=0)
    return path


def test_track_gif_every_frame_against_the_exact_shape(gif_video, tmp_path):
    """The one real subprocess: start-up, exit code and outputs as a user gets them."""
    jsonl, video, plot = tmp_path / "track.jsonl", tmp_path / "overlay.mp4", tmp_path / "fig.png"
    r = run_cli("track", gif_video, "--jsonl", jsonl, "--video", video, "--plot", plot)
    assert r.returncode == 0, r.stderr
    assert "force closure in 30" in r.stdout
    docs = read_jsonl(jsonl)
    assert [d["frame"] for d in docs] == list(range(N_FRAMES))
    for d in docs:
        assert set(d) >= JSON_KEYS and d["force_closure"] is True
        assert d["status"] in ("synthesized", "tracking", "regained")
        assert d["elapsed_ms"] >= 0 and d["image_ms"] > 0
        assert set(d["contacts"][0]) == {"s", "fraction", "point", "normal", "theta_deg"}
        check_against_exact(d, d["frame"])
    import imageio_ffmpeg

    count, _ = imageio_ffmpeg.count_frames_and_secs(str(video))
    assert count == N_FRAMES
    assert plot.read_bytes()[:4] == b"\x89PNG"


def test_track_mp4_to_stdout(frames, tmp_path, run):
    import imageio.v2 as iio2

    path = tmp_path / "ellipse.mp4"
    writer = iio2.get_writer(path, format="FFMPEG", fps=15, codec="libx264",
                             pixelformat="yuv420p", macro_block_size=1, ffmpeg_log_level="error")
    try:
        for f in frames:
            writer.append_data(np.repeat(f[..., None], 3, axis=2))
    finally:
        writer.close()
    r = run(path, "--jsonl", "-", "--iterations-per-frame", "2")
    assert r.returncode == 0, r.stderr
    docs = [json.loads(line) for line in r.stdout.splitlines()]
    assert len(docs) == N_FRAMES
    for d in docs:  # lossy compression moves the edge a little: still force closure
        check_against_exact(d, d["frame"])


def test_folder_glob_with_a_bad_frame(frames, tmp_path, run):
    import imageio.v3 as iio

    folder = tmp_path / "frames"
    folder.mkdir()
    for k in range(12):
        img = np.zeros(SHAPE, np.uint8) if k == 5 else frames[k]
        iio.imwrite(folder / f"f{k}.png", img)  # f10 after f9: natural order
    (folder / "notes.txt").write_text("not a frame")
    jsonl, video = tmp_path / "track.jsonl", tmp_path / "overlay.gif"
    r = run(str(folder / "*.png"), "--jsonl", jsonl, "--video", video, "--progress", "always")
    assert r.returncode == 1, r.stderr  # one frame had no grasp
    assert "12/12 frames" in r.stderr
    docs = read_jsonl(jsonl)
    assert [d["frame"] for d in docs] == list(range(12))
    bad = docs[5]
    assert bad["status"] == "bad_frame" and bad["force_closure"] is False
    assert bad["contacts"] is None and bad["quality"] is None and "no object" in bad["error"]
    for d in docs[:5] + docs[6:]:
        assert d["force_closure"] is True
        check_against_exact(d, d["frame"])
    assert iio.improps(video).n_images == 12
    # the same folder by name gives the same grasps
    r2 = run(folder, "--jsonl", "-")
    assert r2.returncode == 1
    again = [json.loads(line) for line in r2.stdout.splitlines()]
    assert [d["contacts"] for d in again] == [d["contacts"] for d in docs]


def test_a_frame_whose_outline_cannot_take_the_harmonics_is_a_bad_frame(frames, tmp_path, run):
    """A frame whose object is too small for the run's harmonics is reported in its line and
    tracking goes on (README), not the end of the run."""
    import imageio.v3 as iio

    folder = tmp_path / "frames"
    folder.mkdir()
    yy, xx = np.mgrid[:SHAPE[0], :SHAPE[1]]
    speck = np.where((np.abs(xx - 130) < 4) & (np.abs(yy - 120) < 4), 0, 255).astype(np.uint8)
    for k in range(8):
        iio.imwrite(folder / f"f{k}.png", speck if k == 4 else frames[k])
    jsonl = tmp_path / "track.jsonl"
    r = run(folder, "--harmonics", "16", "--jsonl", jsonl)  # the speck: at most 13
    assert r.returncode == 1, r.stderr  # one frame had no grasp
    docs = read_jsonl(jsonl)
    assert [d["frame"] for d in docs] == list(range(8))
    bad = docs[4]
    assert bad["status"] == "bad_frame" and bad["force_closure"] is False
    assert "harmonics" in bad["error"]
    for d in docs[:4] + docs[5:]:
        assert d["force_closure"] is True
        check_against_exact(d, d["frame"])


def _one_line_error(r, *words):
    assert r.returncode == 2, r.stdout + r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("fcgrasp: error:"), r.stderr
    for w in words:
        assert w in lines[0], lines[0]


def test_bad_inputs(tmp_path, frames, run):
    import imageio.v3 as iio

    empty = tmp_path / "empty"
    empty.mkdir()
    (empty / "readme.txt").write_text("no frames here")
    _one_line_error(run(empty), "no images")
    bad = tmp_path / "broken.mp4"
    bad.write_bytes(b"\x00\x01 definitely not a video" * 40)
    _one_line_error(run(bad), "cannot read video")
    sizes = tmp_path / "sizes"
    sizes.mkdir()
    iio.imwrite(sizes / "a.png", frames[0])
    iio.imwrite(sizes / "b.png", frames[1][:200, :300])
    _one_line_error(run(sizes), "changing size")
    _one_line_error(run(tmp_path / "missing.mp4"), "no such file")
    _one_line_error(run(str(tmp_path / "nothing*.png")), "matches no image")
    blank = tmp_path / "blank"
    blank.mkdir()
    iio.imwrite(blank / "0.png", np.zeros(SHAPE, np.uint8))
    _one_line_error(run(blank), "no object")  # none of the frames could be tracked
    _one_line_error(run(blank, "--video", tmp_path / "out.avi"), "--video")


def test_usage_errors_name_the_input_and_flags(tmp_path, gif_video, run):
    _one_line_error(run(tmp_path / "missing.mp4"), "INPUT: no such file")  # `source` in the API
    _one_line_error(run(gif_video, "--fps", "0"), "--fps")
    _one_line_error(run(gif_video, "--workers", "0"), "--workers")
    _one_line_error(run(gif_video, "--video", tmp_path / "out.webm"), "--video", ".mp4 or .gif")
    _one_line_error(run(gif_video, "--jsonl", tmp_path / "no" / "t.jsonl"), "--jsonl")
    _one_line_error(run(gif_video, "--mu", "-1"), "mu")
    _one_line_error(run(gif_video, "--progress", "sometimes"), "--progress")
    assert not list(tmp_path.iterdir())  # nothing written on an error


def test_options_reach_the_tracker(tmp_path, gif_video, run):
    r = run(gif_video, "--jsonl", "-", "--harmonics", "12", "--iterations-per-frame", "0",
            "--workers", "1", "--no-recover")
    assert r.returncode == 1, r.stderr  # without control nor recovery the grasp is lost
    docs = [json.loads(line) for line in r.stdout.splitlines()]
    assert len(docs) == N_FRAMES and all(d["iterations"] == 0 for d in docs[1:])
    assert not docs[-1]["force_closure"] and "resynthesized" not in {d["status"] for d in docs}
    assert r.stderr == ""  # --progress auto: not a terminal


def test_the_writer_s_x264_preset(tmp_path, frames):
    import imageio_ffmpeg

    from fcgrasp.io.video import X264_PRESET, VideoWriter

    for preset in (X264_PRESET, "medium"):
        path = tmp_path / f"{preset}.mp4"
        with VideoWriter(path, fps=10, preset=preset) as w:
            for f in frames[:5]:
                w.write(f)
        assert imageio_ffmpeg.count_frames_and_secs(str(path))[0] == 5
    with pytest.raises(ValueError, match="preset: unknown x264 preset 'quick'"):
        VideoWriter(tmp_path / "x.mp4", preset="quick")
