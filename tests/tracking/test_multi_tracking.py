"""N-finger tracking: every frame force closure on the exact moving, deforming ellipse (qhull,
not the project's hull), contacts carried without jumps, recovery, options, the CLI."""

from __future__ import annotations

import collections
import json
import math

import numpy as np
import pytest

from fcgrasp.closure.fingers import MAX_STEP
from fcgrasp.shapes import ellipse
from fcgrasp.synthesis.multi import synthesize_fingers
from fcgrasp.tracking import Tracker, fig7_motion, track
from fcgrasp.tracking.multi import FingerTracker, FingerTrackFrame

from ..closure.test_wrenches import independent_epsilon
from ..common import MU, call_cli, ellipse_frame
from ..rendering import render_silhouette

FRAMES = 200
#: Contacts lie on the exact ellipse of their frame (the arc-length table: ~1e-10 of L).
ON_CURVE = 1e-8
#: The tracker's epsilon against qhull's on the exact curve: the contour's centroid and
#: perimeter from its tables (~1e-10) move the torques a little.
EPS_ATOL = 1e-7


def fig7_parameters(t):
    """The exact ellipse of Fig. 7 at time t in [0, 1], written out here (not the library's)."""
    return 3.0 + t, 3.0 - 2.5 * t, t * math.pi / 4, np.zeros(2)


def ellipse_perimeter(a, b):
    """``4 a E(1 - b**2 / a**2)`` (``a >= b``), the complete elliptic integral of scipy."""
    from scipy.special import ellipe

    a, b = max(a, b), min(a, b)
    return 4.0 * a * float(ellipe(1.0 - (b / a) ** 2))


def exact_epsilon(points, a, b, beta, c):
    """``(epsilon by qhull on the exact ellipse, residual of the points on it)``."""
    rot = np.array([[math.cos(beta), -math.sin(beta)], [math.sin(beta), math.cos(beta)]])
    local = (np.asarray(points) - c) @ rot
    residual = np.abs((local[:, 0] / a) ** 2 + (local[:, 1] / b) ** 2 - 1.0)
    phi = np.arctan2(local[:, 1] / b, local[:, 0] / a)
    on, n_local, _ = ellipse_frame(a, b, phi)
    scale = ellipse_perimeter(a, b) / (2 * math.pi)
    eps = independent_epsilon(on @ rot.T + c, n_local @ rot.T, c, scale)
    return (-math.inf if eps is None else eps), residual


@pytest.fixture(scope="module")
def fig7():
    motion = fig7_motion()
    times = np.linspace(0.0, 1.0, FRAMES)
    return times, [motion(t) for t in times]


@pytest.mark.parametrize("fingers", [3, 4])
def test_every_frame_force_closure_on_the_exact_ellipse(fig7, fingers):
    times, contours = fig7
    tracker = Tracker(contours[0], mu=MU, fingers=fingers)
    assert isinstance(tracker, FingerTracker) and tracker.fingers == fingers
    for c in contours[1:]:
        tracker.update(c)
    frames = tracker.frames
    assert len(frames) == FRAMES
    statuses = collections.Counter(f.status for f in frames)
    assert statuses == {"synthesized": 1, "tracking": FRAMES - 1}, statuses
    for f, t in zip(frames, times):
        assert isinstance(f, FingerTrackFrame) and f.points.shape == (fingers, 2)
        eps, residual = exact_epsilon(f.points, *fig7_parameters(t))
        assert residual.max() < ON_CURVE, f"frame {f.index}: contacts off the exact ellipse"
        assert eps > 0.0 and f.force_closure, f"frame {f.index}: exact epsilon {eps:.4f}"
        assert f.epsilon == pytest.approx(eps, abs=EPS_ATOL), f"frame {f.index}"
    # one iteration a frame keeps most of the margin of its basin: against a run from the
    # tracked contacts to the top of their basin on the frame's contour (a tracker follows
    # its basin; a multi-start may find a better one on the elongated ellipses of the end).
    # Measured: at least 0.83 of it for 3 fingers, 0.85 for 4.
    for k in range(0, FRAMES, 20):
        top = synthesize_fingers(contours[k], fingers=fingers, mu=MU,
                                 start=frames[k].fractions).epsilon
        assert frames[k].epsilon > 0.75 * top, f"frame {k}"


def test_contacts_do_not_jump(fig7):
    """Frame to frame a contact moves by at most what the ellipse moves there (the carry)
    plus the law's clipped step (``MAX_STEP R`` an iteration): never to another part of the
    contour by a re-synthesis; and the contacts keep their order around the contour."""
    times, contours = fig7
    frames = track(contours, mu=MU, fingers=3)
    assert all(f.status == "tracking" for f in frames[1:])
    pts = np.array([f.points for f in frames])
    step = np.linalg.norm(np.diff(pts, axis=0), axis=2).max(axis=1)
    phi = np.linspace(0.0, 2 * math.pi, 2000)
    for k in range(1, FRAMES):
        curves = []
        for t in times[k - 1:k + 1]:
            a, b, beta, c = fig7_parameters(t)
            rot = np.array([[math.cos(beta), -math.sin(beta)], [math.sin(beta), math.cos(beta)]])
            curves.append(np.column_stack([a * np.cos(phi), b * np.sin(phi)]) @ rot.T + c)
        moved = np.linalg.norm(curves[1] - curves[0], axis=1).max()  # by eccentric angle
        assert step[k - 1] <= moved + MAX_STEP * contours[k].scale, f"frame {k}"
    for f in frames:
        order = np.argsort(f.fractions)
        assert tuple(np.roll(order, -int(np.argmin(order)))) in ((0, 1, 2), (0, 2, 1))


def test_zero_iterations_carries_only(fig7):
    _, contours = fig7
    tracker = Tracker(contours[0], mu=MU, fingers=3, iterations_per_frame=0)
    f = tracker.update(contours[1])
    assert f.iterations == 0 and f.control_status == "max_iter"
    assert f.epsilon == f.arrival_epsilon


def test_lost_grasp_is_resynthesized_and_verified():
    first = ellipse(3.0, 2.0)
    far = ellipse(2.0, 1.5, center=(40.0, -25.0), angle=1.0)  # carried contacts collapse
    tracker = Tracker(first, mu=MU, fingers=3)
    f = tracker.update(far)
    assert f.status == "resynthesized" and f.recovered and f.force_closure
    eps, residual = exact_epsilon(f.points, 2.0, 1.5, 1.0, np.array([40.0, -25.0]))
    assert residual.max() < ON_CURVE and eps > 0.0
    assert f.epsilon == pytest.approx(eps, abs=EPS_ATOL)
    stuck = Tracker(first, mu=MU, fingers=3, recover=False).update(far)
    assert stuck.status == "lost" and not stuck.force_closure and not stuck.recovered


def test_starts_and_the_pair_tracker_unchanged():
    c = ellipse(3.0, 2.0)
    g = synthesize_fingers(c, fingers=3, mu=MU)
    from_grasp = Tracker(c, mu=MU, fingers=3, start=g)
    assert from_grasp.frame.status == "tracking" and from_grasp.frame.force_closure
    from_fractions = Tracker(c, mu=MU, fingers=3, start=(0.0, 0.3, 0.6))
    assert from_fractions.frame.status == "synthesized"
    assert from_fractions.frame.force_closure
    pair = Tracker(c, mu=MU, fingers=2)
    assert type(pair) is Tracker and pair.frame.points.shape == (2, 2)
    default = Tracker(c, mu=MU)
    np.testing.assert_array_equal(pair.frame.points, default.frame.points)


@pytest.mark.parametrize("kwargs, words", [
    ({"fingers": 1}, ("fingers",)),
    ({"fingers": 2.5}, ("fingers",)),
    ({"fingers": 3, "target_quality": 0.5}, ("target_quality", "target_epsilon")),
    ({"fingers": 3, "prefer_center": True}, ("prefer_center",)),
    ({"fingers": 3, "start": (0.1, 0.5)}, ("start", "3 fractions")),
    ({"fingers": 3, "law": "tanh"}, ("law",)),
    ({"fingers": 3, "opening_goal": 2.0}, ("opening_goal",)),
])
def test_bad_options(kwargs, words):
    with pytest.raises(ValueError) as exc:
        Tracker(ellipse(3.0, 2.0), mu=MU, **kwargs)
    for w in words:
        assert w in str(exc.value)


def test_json_of_a_frame():
    motion = fig7_motion()
    frames = track(motion, times=motion.times(3), mu=MU, fingers=3)
    d = json.loads(json.dumps(frames[-1].to_dict()))
    assert d["fingers"] == 3 and len(d["contacts"]) == 3
    assert d["epsilon"] == d["quality"] == frames[-1].epsilon > 0


# ------------------------------------------------------------------------------ the CLI
SHAPE = (200, 260)
N_VIDEO = 16


def video_ellipse(k):
    """Exact parameters of video frame k (pixels: x = column, y = row)."""
    t = k / (N_VIDEO - 1)
    return 70.0 + 10.0 * t, 55.0 - 20.0 * t, math.radians(40.0) * t, \
        np.array([120.0 + 30.0 * t, 100.0 + 5.0 * t])


@pytest.fixture(scope="module")
def gif(tmp_path_factory):
    import imageio.v3 as iio

    frames = []
    for k in range(N_VIDEO):
        a, b, beta, c = video_ellipse(k)
        frames.append(render_silhouette(ellipse(a, b, center=c, angle=beta), SHAPE))
    path = tmp_path_factory.mktemp("multi_video") / "ellipse.gif"
    iio.imwrite(path, np.stack(frames), duration=50, loop=0)
    return path


def test_cli_tracks_three_fingers_through_a_video(gif, tmp_path, capsys):
    out = tmp_path / "track.jsonl"
    code, stdout, err = call_cli(capsys, "track", gif, "--fingers", "3", "--jsonl", out,
                                 "--iterations-per-frame", "2")
    assert code == 0, err
    assert f"force closure in {N_VIDEO}" in stdout and "min quality epsilon" in stdout
    docs = [json.loads(line) for line in out.read_text().splitlines()]
    assert [d["frame"] for d in docs] == list(range(N_VIDEO))
    for d in docs:
        assert d["fingers"] == 3 and len(d["contacts"]) == 3 and d["force_closure"]
        assert d["epsilon"] == d["quality"] > 0.0
        assert all(c["theta_deg"] is None for c in d["contacts"])  # no pair errors: null
        pts = np.array([c["point"] for c in d["contacts"]])
        a, b, beta, c = video_ellipse(d["frame"])
        eps, residual = exact_epsilon(pts, a, b, beta, c)
        # traced from pixels: within about a pixel of the true edge, force closure on it
        assert residual.max() < 2.0 / min(a, b), f"frame {d['frame']}: off the edge"
        assert eps > 0.0, f"frame {d['frame']}: not force closure on the exact ellipse"


def test_cli_draws_three_fingers_into_the_video(gif, tmp_path, capsys):
    import imageio.v3 as iio

    out, video = tmp_path / "track.jsonl", tmp_path / "track.gif"
    code, stdout, err = call_cli(capsys, "track", gif, "--fingers", "3", "--jsonl", out,
                                 "--video", video)
    assert code == 0, err
    docs = [json.loads(line) for line in out.read_text().splitlines()]
    frames = iio.imread(video)
    assert frames.shape[0] == N_VIDEO
    for d, drawn in zip(docs, frames):
        # each contact's disk in its own colour (blue, red, orange), the triangle between them
        for c, colour in zip(d["contacts"], ((30, 120, 255), (255, 60, 60), (255, 150, 0))):
            x, y = np.rint(c["point"]).astype(int)
            assert tuple(drawn[y, x, :3]) == colour
        pts = [np.array(c["point"]) for c in d["contacts"]]
        line = (250, 200, 0) if d["status"] in ("regained", "resynthesized") else (40, 200, 60)
        for i in range(3):   # each edge of the triangle: its middle, within a pixel
            x, y = np.rint(0.5 * (pts[i] + pts[(i + 1) % 3])).astype(int)
            near = drawn[y - 1:y + 2, x - 1:x + 2, :3].reshape(-1, 3)
            assert any(tuple(v) == line for v in near), (d["frame"], i)


@pytest.mark.parametrize("args, flag", [
    (("--fingers", "3", "--gripper", "parallel"), "--gripper"),
    (("--fingers", "3", "--jaw", "40"), "--jaw"),
    (("--fingers", "3", "--prefer-center"), "--prefer-center"),
    (("--fingers", "3", "--law", "tanh"), "--law"),
    (("--fingers", "3", "--target-quality", "0.3"), "--target-quality"),
    (("--fingers", "3", "--plot", "fig.png"), "--plot"),
    (("--fingers", "3", "--opening-goal", "50"), "opening"),
    (("--fingers", "1"), "--fingers"),
    (("--fingers", "three"), "--fingers"),
])
def test_cli_bad_input_exits_2(gif, tmp_path, capsys, args, flag):
    code, stdout, err = call_cli(capsys, "track", gif, "--jsonl", tmp_path / "x.jsonl", *args)
    assert code == 2, (stdout, err)
    assert flag in err and "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "x.jsonl").exists()
