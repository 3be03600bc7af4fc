"""The gripper options of ``fcgrasp synth``: the same grasp as the API, its rectangle in the
JSON, bad options refused before any work, and exit 1 with the reason when no grasp fits."""

import json

import numpy as np
import pytest

import fcgrasp
from fcgrasp.gripper import Gripper, boundary_samples
from fcgrasp.shapes import ellipse, rounded_rectangle_outline
from fcgrasp.synthesis.choice import grasp_for_gripper
from common import MU, call_cli


def _u_shape():
    """A U: arms 8 wide, 14 apart, on a base 8 high."""
    return np.array([[0, 0], [30, 0], [30, 40], [22, 40], [22, 8], [8, 8], [8, 40], [0, 40]],
                    dtype=float)


def test_synth_takes_the_gripper_and_writes_its_rectangle(tmp_path, capsys):
    pts = rounded_rectangle_outline(60.0, 20.0, 4.0, n=600)
    path = tmp_path / "box.csv"
    path.write_text("\n".join(f"{x},{y}" for x, y in pts))
    code, out, err = call_cli(capsys, "synth", path, "--jaw", 8, "--max-opening", 40,
                              "--clearance", 3, "--rank", "lift", "--json", "-")
    assert code == 0, err
    doc = json.loads(out)
    api = grasp_for_gripper(fcgrasp.Contour.from_points(pts), mu=MU, rank="lift",
                            gripper=Gripper.parallel_jaw(max_opening=40, jaw=8, clearance=3))
    np.testing.assert_allclose([c["point"] for c in doc["contacts"]], api.points, atol=1e-9)
    gj = doc["gripper"]
    assert gj["opening"] == pytest.approx(doc["opening"] + 6.0)
    assert gj["jaw"] == 8.0 and gj["clearance"] == 3.0 and gj["executable"]
    np.testing.assert_allclose(gj["rectangle"], api.execution.rectangle, atol=1e-9)
    assert gj["score"]["lift_force"] == pytest.approx(1 / (2 * MU), rel=0.05)


@pytest.mark.parametrize("args, needle", [
    (["--jaw", 5, "--max-opening", 10, "--clearance", 5], "--clearance: two clearances"),
    (["--jaw", 0, "--max-opening", 10], "--jaw: expected a positive number"),
    (["--finger-radius", -1], "--finger-radius: expected a positive number"),
    (["--clearance", 2], "--clearance: needs a gripper"),
    (["--jaw", 2, "--finger-radius", 1], "--finger-radius: give either"),
    (["--gripper", "nowhere"], "--gripper: no named gripper or file"),
    (["--jaw", 2, "--opening-goal", 3, "--max-opening", 10], "--opening-goal: not with a"),
    (["--rank", "lift"], "--rank: needs a gripper"),
])
def test_bad_gripper_options_exit_2_before_work(tmp_path, capsys, no_work, args, needle):
    path = tmp_path / "c.csv"
    path.write_text("\n".join(f"{x},{y}" for x, y in ellipse(3, 2).sample(64)))
    code, out, err = call_cli(capsys, "synth", path, *args)
    assert code == 2 and needle in err and len(err.strip().splitlines()) == 1, err


def test_no_executable_grasp_exits_1_with_the_reason(tmp_path, capsys):
    path = tmp_path / "u.csv"
    path.write_text("\n".join(f"{x},{y}" for x, y in boundary_samples(_u_shape(), 0.25)))
    code, out, err = call_cli(capsys, "synth", path, "--jaw", 16, "--max-opening", 12,
                              "--clearance", 1, "--jaw-depth", 20, "--json", "-")
    doc = json.loads(out)
    assert code == 1 and doc["status"] == "violated" and doc["violated"] == ["pad_fit"]
    assert doc["force_closure"] is False and doc["gripper"]["executable"] is False
