"""``fcgrasp track --holes`` on a video of a moving ring the test draws: every frame's rim
grasp from the JSON lines is checked against the exact circles of that frame."""

import json
import math

import numpy as np
import pytest

from common import ALPHA, call_cli
from rendering import paper

SHAPE = (200, 260)  # rows, cols
N_FRAMES = 16
#: Contacts are on the traced outlines' fits: within a pixel of the true edges.
ON_EDGE_PX = 1.0
#: The chord against the exact normals: the fits' normals are within a few degrees.
FIT_DEG = 3.0


def ring_at(k, n=N_FRAMES):
    """Exact ring of frame k: centre (x = col, y = row), outer and inner radius (pixels)."""
    t = k / (n - 1)
    return np.array([100.0 + 50.0 * t, 95.0 + 10.0 * t]), 55.0 + 8.0 * t, 32.0 + 4.0 * t


#: The C of the cut ring: its gap's half-angle about the +x direction (radians).
GAP = math.radians(15.0)


def coverage(k, n=N_FRAMES, supersample=4, cut=False):
    """Frame k's ring (``cut``: a C, its rim cut through about +x): the fraction of each
    pixel's sub-pixel centres inside."""
    c, big, r = ring_at(k, n)
    rows, cols = SHAPE
    off = (np.arange(supersample) + 0.5) / supersample - 0.5
    y = (np.arange(rows)[:, None] + off[None, :]).ravel()
    x = (np.arange(cols)[:, None] + off[None, :]).ravel()
    dx, dy = x[None, :] - c[0], y[:, None] - c[1]
    d = np.hypot(dx, dy)
    inside = (d <= big) & (d >= r)
    if cut:
        inside &= np.abs(np.arctan2(dy, dx)) > GAP
    return inside.reshape(rows, supersample, cols, supersample).mean(axis=(1, 3))


def render(k, n=N_FRAMES):
    """Frame k: a dark ring on white (a silhouette)."""
    return np.rint(255 * (1.0 - coverage(k, n))).astype(np.uint8)


def render_photo(k, n=N_FRAMES, cut=False):
    """Frame k: a blue ring on textured paper, with noise (a photo)."""
    cover = coverage(k, n, cut=cut)[..., None]
    rng = np.random.default_rng(k)
    ring = np.array([70.0, 60.0, 160.0]) + rng.normal(0.0, 3.0, SHAPE + (3,))
    img = (1.0 - cover) * paper(SHAPE, seed=k) + cover * ring
    return np.clip(np.rint(img), 0, 255).astype(np.uint8)


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    import imageio.v3 as iio

    path = tmp_path_factory.mktemp("ring")
    for k in range(N_FRAMES):
        iio.imwrite(path / f"f{k:02d}.png", render(k))
    return path


def exact_c_angles(doc, k):
    """Independent: each contact's nearest boundary of the exact C of frame k (outer arc, hole
    arc, or a cut face), its distance to it and the angle between its squeezing force and
    that boundary's normal into the material."""
    c, big, r = ring_at(k)
    pts = [np.array(ct["point"]) for ct in doc["contacts"]]
    out = []
    for i, p in enumerate(pts):
        v = p - c
        rho, phi = np.linalg.norm(v), math.atan2(v[1], v[0])
        u = v / rho
        faces = []
        if abs(phi) >= GAP:  # on the arcs
            faces += [(abs(rho - big), -u), (abs(rho - r), u)]
        for side in (1.0, -1.0):   # the cut faces: rays at +-GAP, normals away from the gap
            e = np.array([math.cos(side * GAP), math.sin(side * GAP)])
            normal = side * np.array([-e[1], e[0]])
            t = np.clip(v @ e, r, big)
            faces.append((float(np.linalg.norm(v - t * e)), normal))
        dist, n = min(faces, key=lambda f: f[0])
        other = pts[1 - i]
        force = (other - p) / np.linalg.norm(other - p)
        out.append((dist, math.acos(np.clip(n @ force, -1, 1))))
    return out


def check_rim(doc, k):
    """The frame's grasp is across the rim and force closure on the exact ring of frame k."""
    c, big, r = ring_at(k)
    assert doc["kind"] == "rim"
    assert [ct["curve"] for ct in doc["contacts"]] == [0, 1]
    assert [ct["kind"] for ct in doc["contacts"]] == ["rim", "rim"]
    p1, p2 = (np.array(ct["point"]) for ct in doc["contacts"])
    assert abs(np.linalg.norm(p1 - c) - big) < ON_EDGE_PX, f"frame {k}: outer contact off edge"
    assert abs(np.linalg.norm(p2 - c) - r) < ON_EDGE_PX, f"frame {k}: hole contact off edge"
    n1, n2 = -(p1 - c) / np.linalg.norm(p1 - c), (p2 - c) / np.linalg.norm(p2 - c)
    chord = (p2 - p1) / np.linalg.norm(p2 - p1)
    theta = max(math.acos(np.clip(n1 @ chord, -1, 1)), math.acos(np.clip(n2 @ -chord, -1, 1)))
    assert theta <= ALPHA, f"frame {k}: exact max theta {math.degrees(theta):.2f} deg"
    for ct, n in zip(doc["contacts"], (n1, n2)):  # the reported normals: into the material
        err = math.degrees(math.acos(np.clip(np.dot(ct["normal"], n), -1, 1)))
        assert err < FIT_DEG, f"frame {k}: normal {err:.2f} deg from the exact one"


def read_jsonl(path):
    return [json.loads(line) for line in path.read_text().splitlines()]


def test_track_holes_keeps_the_rim_grasp_of_a_moving_ring(folder, tmp_path, capsys):
    jsonl = tmp_path / "ring.jsonl"
    code, out, err = call_cli(capsys, "track", str(folder), "--holes", "--jsonl", str(jsonl))
    assert code == 0, err
    assert f"force closure in {N_FRAMES}" in out
    docs = read_jsonl(jsonl)
    assert [d["frame"] for d in docs] == list(range(N_FRAMES))
    assert docs[0]["status"] == "synthesized"
    for d in docs:
        assert d["force_closure"] is True
        check_rim(d, d["frame"])
        assert set(d["contacts"][0]) == {"curve", "kind", "s", "fraction", "point", "normal",
                                         "theta_deg"}
    # across the rim: its width (23 to 27 px), not across the ring
    assert all(abs(d["opening"] - (ring_at(d["frame"])[1] - ring_at(d["frame"])[2])) < 1.5
               for d in docs)


def test_the_summary_counts_only_force_closure_grasps_by_kind(folder, tmp_path, capsys):
    code, out, err = call_cli(capsys, "track", str(folder), "--holes")
    assert code == 0, err
    assert f"grasps: {N_FRAMES} rim" in out
    # no grasp opens less than 20 px (the rim is 23 px wide): every frame lost, none counted
    code, out, err = call_cli(capsys, "track", str(folder), "--holes", "--max-opening", "20")
    assert code == 1, err      # not every frame a grasp
    assert "force closure in 0 " in out and "grasps:" not in out


def test_without_holes_the_ring_is_filled_as_before(folder, tmp_path, capsys):
    jsonl = tmp_path / "filled.jsonl"
    code, _, err = call_cli(capsys, "track", str(folder), "--jsonl", str(jsonl))
    assert code == 0, err
    for d in read_jsonl(jsonl):
        assert "kind" not in d
        assert set(d["contacts"][0]) == {"s", "fraction", "point", "normal", "theta_deg"}
        c, big, _ = ring_at(d["frame"])
        assert d["opening"] > 1.5 * big       # across the whole ring


def test_a_gripper_chooses_the_rim_as_synth_does(folder, tmp_path, capsys):
    jsonl = tmp_path / "jaw.jsonl"
    code, _, err = call_cli(capsys, "track", str(folder), "--holes", "--jaw", "10",
                            "--max-opening", "60", "--jsonl", str(jsonl))
    assert code == 0, err
    for d in read_jsonl(jsonl):
        check_rim(d, d["frame"])
        assert d["opening"] < 60


@pytest.mark.parametrize("args, message", [
    (("--holes", "--fingers", "3"), "--holes: a grasp across a rim or inside a hole has two"),
    (("--holes", "--avoid", "0.1:0.2"), "with holes only max_opening and min_opening"),
])
def test_bad_hole_options_exit_2(folder, capsys, args, message):
    code, _, err = call_cli(capsys, "track", str(folder), *args)
    assert code == 2 and message in err
    assert "Traceback" not in err


def test_a_photo_of_a_ring_cut_open_re_synthesises_when_its_hole_reaches_the_outside(tmp_path,
                                                                                      capsys):
    """A photo-like video: the rim grasp is tracked until the ring is cut open (its hole merges
    into the outside: a notch, not a hole); that frame is re-synthesised and says why."""
    import imageio.v3 as iio

    cut_at = 10
    folder = tmp_path / "photos"
    folder.mkdir()
    for k in range(N_FRAMES):
        iio.imwrite(folder / f"f{k:02d}.png", render_photo(k, cut=k >= cut_at))
    jsonl = tmp_path / "cut.jsonl"
    code, _, err = call_cli(capsys, "track", str(folder), "--holes", "--jsonl", str(jsonl))
    assert code == 0, err
    docs = read_jsonl(jsonl)
    for d in docs[:cut_at]:
        check_rim(d, d["frame"])
    d = docs[cut_at]
    assert d["status"] == "resynthesized" and d["recovered"] is True
    assert d["reason"].startswith("hole 1 vanished")
    for d in docs[cut_at:]:
        assert d["force_closure"] is True and d["kind"] == "external"
        assert [ct["curve"] for ct in d["contacts"]] == [0, 0]
        for dist, theta in exact_c_angles(d, d["frame"]):
            assert dist < ON_EDGE_PX and theta <= ALPHA, f"frame {d['frame']}"
