"""The ArmHand model, the default robot and robot files: validation names the field."""

import json
import math

import numpy as np
import pytest

from fcgrasp.manipulator import ArmHand, default_robot, load_robot, robot_from_dict
from fcgrasp.shapes import ellipse

GOOD = {"arm_lengths": [3.6, 3.0, 1.6], "finger_lengths": [[1.0, 0.8], [1.0, 0.8]],
        "palm_width": 0.8, "base": [0.0, -8.0], "base_angle_deg": 90,
        "joint_limits_deg": [[-170, 170]] * 3 + [[-160, 160]] * 4,
        "initial_posture_deg": [70, -135, 65, 35, -35, -35, 35],
        "max_joint_speed_deg_s": 90}


def _with(**changes):
    doc = dict(GOOD)
    for k, v in changes.items():
        if v is None:
            doc.pop(k)
        else:
            doc[k] = v
    return doc


def test_sizes_and_names():
    r = ArmHand([1.0, 1.0, 0.5], ([0.3, 0.2], [0.3, 0.2, 0.1]),
                initial_posture=[0.2, 0.4, -0.3, 0.5, -0.5, -0.5, 0.3, 0.2])
    assert (r.n_arm, r.n_finger, r.nq) == (3, (2, 3), 8)
    assert r.joint_names == ["arm1", "arm2", "arm3", "finger1.1", "finger1.2", "finger2.1",
                             "finger2.2", "finger2.3"]
    # default palm width: half the shorter first finger link
    np.testing.assert_allclose(r.palm_offsets, [[0, 0.075], [0, -0.075]])
    assert r.scale == pytest.approx(2.5 + 0.075 + 0.6)
    assert r.max_opening == pytest.approx(0.15 + 0.5 + 0.6)
    with pytest.raises(ValueError):  # frozen
        r.arm_lengths[0] = 2.0


@pytest.mark.parametrize("kwargs, field", [
    ({"arm_lengths": None}, "arm_lengths: missing"),
    ({"arm_lengths": []}, "arm_lengths: wrong shape"),
    ({"arm_lengths": [1.0, -2.0]}, "arm_lengths: link 2 has length -2.0"),
    ({"arm_lengths": [1.0, 0.0]}, "arm_lengths: link 2 has length 0.0"),
    ({"arm_lengths": [1.0, float("nan")]}, "arm_lengths: link 2"),
    ({"finger_lengths": None}, "finger_lengths: missing"),
    ({"finger_lengths": ([0.5],)}, "finger_lengths: expected two lists"),
    ({"finger_lengths": ([0.5], [0.3, -0.1])}, r"finger_lengths\[1\]: link 2"),
    ({"palm_width": -1.0}, "palm_width: expected a positive number"),
    ({"joint_limits": [[-1, 1]] * 3}, r"joint_limits: wrong shape \(3, 2\), expected \(4, 2\)"),
    ({"joint_limits": [[-1, 1], [1, -1], [-1, 1], [-1, 1]]},
     "joint_limits: joint 2 has low >= high"),
    ({"joint_limits": [[-1, 1], [-0.1, 0.1], [-1, 1], [-1, 1]]},
     "initial_posture: joint 2 at 0.5 is outside its limits"),
    ({"initial_posture": [0.1, 0.2]}, r"initial_posture: wrong shape \(2,\), expected \(4,\)"),
    ({"initial_posture": [0.0, 0.0, 0.0, 0.0]}, "initial_posture: the posture is singular"),
    ({"max_joint_speed": 0.0}, "max_joint_speed: expected a positive number"),
    ({"base": (1.0,)}, r"base: wrong shape \(1,\), expected \(3,\)"),
])
def test_bad_robot_names_the_field(kwargs, field):
    args = {"arm_lengths": [1.0, 1.0], "finger_lengths": ([0.4], [0.4]), "palm_width": 0.2,
            "initial_posture": [0.3, 0.5, 0.2, -0.2]}
    args.update(kwargs)
    arm, fingers = args.pop("arm_lengths"), args.pop("finger_lengths")
    with pytest.raises(ValueError, match=field):
        ArmHand(arm, fingers, **args)


def test_default_posture_is_bent_and_valid():
    r = ArmHand([1.0, 1.0, 1.0], ([0.4, 0.3], [0.4, 0.3]))
    assert r.singularity() > 1e-3


def test_default_robot_scales_and_moves_with_the_object():
    small = default_robot(ellipse(3.0, 2.0))
    big = default_robot(ellipse(30.0, 20.0, center=(100.0, 50.0)))
    np.testing.assert_allclose(big.arm_lengths, 10 * small.arm_lengths, rtol=1e-9)
    np.testing.assert_allclose(big.base[:2], 10 * small.base[:2] + [100.0, 50.0], rtol=1e-9)
    np.testing.assert_array_equal(big.initial_posture, small.initial_posture)
    # every point of the object is within each finger's reach; the hand opens wider than it
    pts = ellipse(3.0, 2.0).sample(256)
    d = np.linalg.norm(pts - small.base[:2], axis=1)
    assert d.max() < min(small.chain_reach(0), small.chain_reach(1))
    assert small.max_opening > 6.0
    # the fingertips start below the object
    assert small.fingertips()[:, 1].max() < pts[:, 1].min()
    with pytest.raises(ValueError, match="size"):
        default_robot(size=-1.0)


def test_unreachable_explains():
    r = default_robot(size=4.0)
    far = r.base[:2] + [0.0, 2 * r.chain_reach(0)]
    assert "beyond the reach" in r.unreachable([far, r.fingertips()[1]])
    tips = r.fingertips()
    assert r.unreachable(tips) == ""
    wide = np.array([tips[0], tips[0] + [r.max_opening * 1.01, 0.0]])
    assert "widest opening" in r.unreachable(wide)


def test_robot_file_round_trip(tmp_path):
    robot = default_robot(ellipse(3.0, 2.0, center=(1.0, 2.0)))
    path = tmp_path / "robot.json"
    path.write_text(json.dumps(robot.to_dict()))
    back = load_robot(path)
    np.testing.assert_allclose(back.initial_posture, robot.initial_posture, atol=1e-12)
    np.testing.assert_allclose(back.joint_limits, robot.joint_limits, atol=1e-12)
    np.testing.assert_allclose(back.fingertips(), robot.fingertips(), atol=1e-12)
    assert back.max_joint_speed == pytest.approx(robot.max_joint_speed)
    # open bounds survive as null
    loose = robot.replace(joint_limits=np.tile([-np.inf, np.inf], (7, 1)))
    assert "joint_limits_deg" not in loose.to_dict()
    half = robot.joint_limits.copy()
    half[0, 0] = -np.inf
    doc = robot.replace(joint_limits=half).to_dict()
    assert doc["joint_limits_deg"][0][0] is None
    assert robot_from_dict(json.loads(json.dumps(doc))).joint_limits[0, 0] == -np.inf


def test_robot_file_toml_and_one_finger_list(tmp_path):
    path = tmp_path / "robot.toml"
    path.write_text('arm_lengths = [3.6, 3.0, 1.6]\nfinger_lengths = [1.0, 0.8]\n'
                    'palm_width = 0.8\nbase = [0.0, -8.0]\nbase_angle_deg = 90\n'
                    'initial_posture_deg = [70, -135, 65, 35, -35, -35, 35]\n')
    r = load_robot(path)
    assert r.finger_lengths[0].tolist() == r.finger_lengths[1].tolist() == [1.0, 0.8]
    assert r.base[2] == pytest.approx(math.pi / 2)
    assert np.isinf(r.joint_limits).all()
    json_path = tmp_path / "robot.json"
    json_path.write_text(json.dumps(GOOD))
    g = load_robot(json_path)
    assert g.max_joint_speed == pytest.approx(math.radians(90))
    np.testing.assert_allclose(g.initial_posture, np.radians(GOOD["initial_posture_deg"]))


@pytest.mark.parametrize("doc, message", [
    (_with(arm_lengths=None), "arm_lengths: missing"),
    (_with(finger_lengths=None), "finger_lengths: missing"),
    (_with(arm_lengths=[3.6, -3.0, 1.6]), "arm_lengths: link 2 has length -3.0"),
    (_with(arm_lengths=[3.6, "long", 1.6]), "arm_lengths: expected numbers"),
    (_with(finger_lengths=[[1.0, 0.8], [1.0, 0.0]]), r"finger_lengths\[1\]: link 2"),
    (_with(palm_width=True), "palm_width: expected numbers"),
    (_with(initial_posture_deg=[70, -135, 65]),
     r"initial_posture_deg: wrong shape \(3,\), expected \(7,\)"),
    (_with(initial_posture_deg=[0, 0, 0, 0, 0, 0, 0]),
     "initial_posture_deg: the posture is singular"),
    (_with(initial_posture_deg=[175, -135, 65, 35, -35, -35, 35]),
     r"initial_posture_deg: joint 1 at 175 is outside its limits \[-170, 170\]"),
    (_with(joint_limits_deg=[[-170, 170]] * 6), r"joint_limits_deg: wrong shape \(6, 2\)"),
    (_with(base=[0.0, -8.0, 90]), r"base: expected \[x, y\]"),
    (_with(max_joint_speed_deg_s=-5), "max_joint_speed_deg_s: expected a positive number"),
    (_with(elbow="up"), "elbow: unknown robot field"),
    ([1, 2, 3], "expected an object of robot fields"),
])
def test_bad_robot_files_name_the_field(tmp_path, doc, message):
    path = tmp_path / "robot.json"
    path.write_text(json.dumps(doc))
    with pytest.raises(ValueError, match=message):
        load_robot(path)


def test_unreadable_robot_files(tmp_path):
    with pytest.raises(ValueError, match="no such file"):
        load_robot(tmp_path / "none.json")
    with pytest.raises(ValueError, match="unsupported file type '.yaml'"):
        load_robot(tmp_path / "robot.yaml")
    bad = tmp_path / "bad.json"
    bad.write_text('{"arm_lengths": [1, 2,]}')
    with pytest.raises(ValueError, match="not valid JSON"):
        load_robot(bad)
    bad = tmp_path / "bad.toml"
    bad.write_text("arm_lengths = [1, 2\n")
    with pytest.raises(ValueError, match="not valid TOML"):
        load_robot(bad)


@pytest.mark.parametrize("suffix, text", [
    (".json", "[" * 100_000 + "]" * 100_000),
    (".json", '{"arm_lengths": ' + "[" * 100_000 + "]" * 100_000 + "}"),
    (".toml", "arm_lengths = " + "[" * 100_000 + "]" * 100_000 + "\n"),
], ids=["json-list", "json-field", "toml-field"])
def test_a_deeply_nested_file_is_a_value_error(tmp_path, suffix, text):
    path = tmp_path / f"robot{suffix}"
    path.write_text(text)
    with pytest.raises(ValueError, match="nested too deeply to be a robot file"):
        load_robot(path)


@pytest.mark.parametrize("depth", [3, 50, 5000])
def test_a_nested_field_names_the_key(depth):
    from fcgrasp.manipulator import robot_from_dict

    value = 1.0
    for _ in range(depth):
        value = [value]
    with pytest.raises(ValueError, match="^joint_limits_deg: nested too deeply"):
        robot_from_dict({"arm_lengths": [3, 1, 2], "finger_lengths": [1, 1],
                         "joint_limits_deg": value})
