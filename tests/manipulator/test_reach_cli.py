"""``fcgrasp reach``: exit codes, JSON, figures, robot files, errors.

One test runs the command in a real subprocess (start-up, files, stdout as a
user sees them); the others call :func:`fcgrasp.cli.main.main` in process.
"""

import json

import numpy as np
import pytest

from common import call_cli, run_cli
from fcgrasp.manipulator import default_robot
from fcgrasp.shapes import ellipse, phone_outline

KEYS = {"grasp", "fingertips_final", "time_to_grasp_s", "sequential_time_to_grasp_s",
        "max_tracking_error", "status"}


def run(capsys, *args):
    """``fcgrasp reach ARGS`` in process: ``(exit code, stdout, stderr)``."""
    return call_cli(capsys, "reach", *args)


@pytest.fixture
def phone_csv(tmp_path):
    path = tmp_path / "phone.csv"
    pts = phone_outline()
    path.write_text("x,y\n" + "\n".join(f"{x},{y}" for x, y in pts) + "\n")
    return path


@pytest.fixture
def ellipse_csv(tmp_path):
    path = tmp_path / "ellipse.csv"
    pts = ellipse(3.0, 2.0).sample(200)
    path.write_text("\n".join(f"{x} {y}" for x, y in pts) + "\n")
    return path


def test_reach_out_of_the_box(phone_csv, tmp_path):
    """No robot given: the default one is placed for the object; JSON, figure and animation."""
    out, fig, gif = tmp_path / "r.json", tmp_path / "r.png", tmp_path / "r.gif"
    r = run_cli("reach", phone_csv, "--json", out, "--plot", fig, "--animation", gif)
    assert r.returncode == 0, r.stderr
    doc = json.loads(out.read_text())
    assert set(doc) >= KEYS and doc["status"] == "reached"
    assert doc["grasp"]["force_closure"] is True and len(doc["grasp"]["contacts"]) == 2
    contacts = np.array([c["point"] for c in doc["grasp"]["contacts"]])
    normals = np.array([c["normal"] for c in doc["grasp"]["contacts"]])
    contacts = contacts - doc["robot"]["fingertip_radius"] * normals  # the tips' centres
    tips = np.array(doc["fingertips_final"])
    assert np.linalg.norm(tips - contacts, axis=1).max() <= doc["tolerance"]
    assert doc["time_to_grasp_s"] <= doc["sequential_time_to_grasp_s"]
    if doc["synthesis_time_s"] > 0:
        assert doc["time_to_grasp_s"] < doc["sequential_time_to_grasp_s"]
    assert doc["time_to_grasp_s"] >= doc["synthesis_time_s"]
    assert doc["max_tracking_error"] is not None
    assert fig.read_bytes()[:4] == b"\x89PNG" and gif.read_bytes()[:4] == b"GIF8"
    assert "time to grasp: synchronised" in r.stdout and "robot: default" in r.stdout


def test_robot_files_json_and_toml(capsys, ellipse_csv, tmp_path):
    robot = default_robot(size=6.0)
    path = tmp_path / "robot.json"
    path.write_text(json.dumps(robot.to_dict()))
    code, out, err = run(capsys, ellipse_csv, "--robot", path, "--start", "0.1,0.45",
                         "--json", "-")
    assert code == 0, err
    doc = json.loads(out)
    assert doc["status"] == "reached" and doc["robot"]["base"] == pytest.approx([0.0, -12.0])
    toml = tmp_path / "robot.toml"
    d = robot.to_dict()
    lines = [f"{k} = {json.dumps(v)}" for k, v in d.items()]
    toml.write_text("\n".join(lines) + "\n")
    code, out, err = run(capsys, ellipse_csv, "--robot", toml, "--start", "0.1,0.45",
                         "--json", "-", "--no-sequential", "--metric", "damped",
                         "--reach-gain", "8")
    assert code == 0, err
    doc2 = json.loads(out)
    assert doc2["sequential_time_to_grasp_s"] is None
    assert doc2["time_to_grasp_s"] <= doc["time_to_grasp_s"]  # a higher gain is not slower


def test_unreachable_exit_1(capsys, ellipse_csv, tmp_path):
    robot = default_robot(size=6.0, center=(80.0, 0.0))  # placed for an object elsewhere
    path = tmp_path / "far.json"
    path.write_text(json.dumps(robot.to_dict()))
    out = tmp_path / "far_out.json"
    code, _, err = run(capsys, ellipse_csv, "--robot", path, "--start", "0.1,0.45", "--json",
                       out, "--no-sequential")
    assert code == 1, err
    doc = json.loads(out.read_text())
    assert doc["status"] == "unreachable" and doc["time_to_grasp_s"] is None
    assert "beyond the reach" in doc["reason"]


DOC = default_robot(ellipse(3.0, 2.0)).to_dict()
#: fingers that cannot open: both attached at the palm's centre, locked within +-1 deg
CLOSED = dict(DOC, joint_limits_deg=[[-170, 170]] * 3 + [[-1, 1], [-1, 1]] * 2,
              initial_posture_deg=[56.25, -150.07, 93.82, 0.5, 0.5, -0.5, -0.5],
              palm_offsets=[[0.0, 0.0], [0.0, 0.0]], fingertip_radius=0.5)


@pytest.mark.parametrize("content, field", [
    ({"arm_lengths": [3, -1, 2], "finger_lengths": [1, 1]}, "arm_lengths"),
    (dict(DOC, link_radius=-0.1), "link_radius"),
    (dict(DOC, fingertip_radius=-1.0), "fingertip_radius"),
    (CLOSED, "the fingers cannot open"),
    ({"arm_lengths": [3, 1, 2]}, "finger_lengths: missing"),
    ({"arm_lengths": [3, 1, 2], "finger_lengths": [1, 1],
      "initial_posture_deg": [0, 0, 0, 0, 0, 0, 0]}, "initial_posture_deg"),
])
def test_bad_robot_file_exit_2(capsys, ellipse_csv, tmp_path, content, field):
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(content))
    code, _, err = run(capsys, ellipse_csv, "--robot", path)
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and field in lines[0] and "Traceback" not in err


def test_limits_that_exclude_the_posture_exit_1(capsys, ellipse_csv, tmp_path):
    """Finger joints locked within 3 deg of the start: exit 1, ``joint_limits`` naming the joint,
    and the final posture inside every limit (never ``reached`` with a violated limit)."""
    doc = dict(DOC)
    q0 = doc["initial_posture_deg"]
    doc["joint_limits_deg"] = [[-170, 170]] * 3 + [[v - 3.0, v + 3.0] for v in q0[3:]]
    path = tmp_path / "locked.json"
    path.write_text(json.dumps(doc))
    out = tmp_path / "locked_out.json"
    code, _, err = run(capsys, ellipse_csv, "--robot", path, "--start", "0.1,0.45", "--json",
                       out, "--no-sequential", "--max-time", "4")
    assert code == 1, err
    res = json.loads(out.read_text())
    assert res["status"] == "joint_limits", res["reason"]
    named = [n for n in res["joint_names"] if f"{n} at its" in res["reason"]]
    assert named and all(n.startswith("finger") for n in named), res["reason"]
    lim = np.array(res["robot"]["joint_limits_deg"], dtype=float)
    q = np.array(res["joints_final_deg"])
    assert np.all(q >= lim[:, 0] - 1e-9) and np.all(q <= lim[:, 1] + 1e-9)
    for n in named:  # the joint named is at the limit it names
        k = res["joint_names"].index(n)
        side = 0 if f"{n} at its lower" in res["reason"] else 1
        assert q[k] == pytest.approx(lim[k, side], abs=1e-6)


def test_bad_options_exit_2(capsys, ellipse_csv, tmp_path):
    code, _, err = run(capsys, ellipse_csv, "--animation", tmp_path / "x.avi")
    assert code == 2 and "--animation" in err
    code, _, err = run(capsys, ellipse_csv, "--dt", "-1")
    assert code == 2 and "dt" in err


@pytest.mark.parametrize("law", [None, "tanh"])
def test_moving_object(capsys, ellipse_csv, tmp_path, law):
    pytest.importorskip("fcgrasp.tracking")
    out = tmp_path / "moving.json"
    code, _, err = run(capsys, ellipse_csv, "--object-velocity", "0.3,0", "--object-spin", "10",
                       "--start", "0.1,0.45", "--max-time", "6", "--json", out,
                       *(() if law is None else ("--law", law)))
    assert code == 0, err
    doc = json.loads(out.read_text())
    assert doc["status"] == "reached"
    assert doc["grasp"]["force_closure"] is True
    if law == "tanh":   # its bounded steps take time to reach the grasp: overlapped with the arm
        assert doc["time_to_grasp_s"] < doc["sequential_time_to_grasp_s"]
    else:               # the default tracker (LM) has it at once: nothing to overlap
        assert doc["time_to_grasp_s"] <= doc["sequential_time_to_grasp_s"]


@pytest.mark.parametrize("args, flag", [
    (["--start", "0.1,0.45", "--starts", "4"], "--start"),
    (["--object-spin", "10", "--starts", "4"], "--object-velocity/--object-spin"),
    (["--object-velocity", "0.3,0", "--pairing", "start"], "--object-velocity/--object-spin"),
    (["--object-velocity", "0.3,0", "--min-opening", "1"], "--min-opening"),
    (["--object-velocity", "0.3"], "--object-velocity"),
    (["--metric", "newton"], "--metric"),
])
def test_usage_errors_name_the_flag(capsys, ellipse_csv, args, flag):
    code, out, err = run(capsys, ellipse_csv, *args)
    assert code == 2 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and flag in lines[0], err
