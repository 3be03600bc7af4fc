"""The gripper model: construction, checks, its rectangle and files."""

import json
import math

import numpy as np
import pytest

from fcgrasp.gripper import Gripper, NAMED_GRIPPERS
from fcgrasp.gripper.model import GRIP_FORCE


def test_the_rectangle_is_the_hand_computed_one():
    g = Gripper.parallel_jaw(max_opening=100.0, jaw=20.0, clearance=8.0)
    # contacts 30 apart along +x around (50, 40): pre-grasp opening 30 + 16 = 46
    r = g.rectangle([35.0, 40.0], [65.0, 40.0])
    expected = np.array([[27.0, 30.0], [73.0, 30.0], [73.0, 50.0], [27.0, 50.0]])
    np.testing.assert_allclose(r, expected, atol=1e-12)
    # edge 0 -> 1 along the closing direction, as long as the pre-grasp opening
    assert np.linalg.norm(r[1] - r[0]) == pytest.approx(46.0)
    assert np.linalg.norm(r[2] - r[1]) == pytest.approx(20.0)
    # a closing direction at 30 degrees: the same rectangle, turned about the midpoint
    c, s = math.cos(math.pi / 6), math.sin(math.pi / 6)
    rot = np.array([[c, -s], [s, c]])
    mid = np.array([50.0, 40.0])
    turned = g.rectangle(mid + rot @ [-15.0, 0.0], mid + rot @ [15.0, 0.0])
    np.testing.assert_allclose(turned, (expected - mid) @ rot.T + mid, atol=1e-12)


def test_fingertips_rectangle_is_one_fingertip_wide():
    g = Gripper.fingertips(radius=3.0)
    r = g.rectangle([0.0, 0.0], [10.0, 0.0])
    assert np.linalg.norm(r[2] - r[1]) == pytest.approx(6.0)
    assert g.contact_opening is None and g.jaw == 0.0


def test_contact_opening_leaves_two_clearances():
    g = Gripper.parallel_jaw(max_opening=70.0, jaw=14.0, clearance=6.0)
    assert g.contact_opening == pytest.approx(58.0)
    assert g.pregrasp_opening(10.0) == pytest.approx(22.0)
    assert g.jaw_depth == 14.0 and g.grip_force == pytest.approx(235 / 49.05)
    assert GRIP_FORCE == pytest.approx(4.79, abs=0.01)


@pytest.mark.parametrize("kwargs, message", [
    (dict(max_opening=10.0, jaw=5.0, clearance=5.0), "clearance: two clearances"),
    (dict(max_opening=10.0, jaw=5.0, clearance=6.0), "clearance: two clearances"),
    (dict(max_opening=0.0, jaw=5.0), "max_opening: expected a positive number"),
    (dict(max_opening=10.0, jaw=-1.0), "jaw: expected a positive number"),
    (dict(max_opening=10.0, jaw="5"), "jaw: expected a positive number"),
    (dict(max_opening=10.0, jaw=5.0, clearance=-1.0), "clearance: expected a number >= 0"),
    (dict(max_opening=10.0, jaw=5.0, clearance=math.nan), "clearance"),
    (dict(max_opening=10.0, jaw=True), "jaw: expected a positive number"),
])
def test_bad_parallel_jaws_name_the_argument(kwargs, message):
    with pytest.raises(ValueError, match=message):
        Gripper.parallel_jaw(**kwargs)


def test_bad_fingertips_and_kinds():
    with pytest.raises(ValueError, match="finger_radius: expected a positive number"):
        Gripper.fingertips(radius=0.0)
    with pytest.raises(ValueError, match="kind: unknown gripper kind 'claw'"):
        Gripper(kind="claw", max_opening=1.0)
    with pytest.raises(ValueError, match="grip_force"):
        Gripper.fingertips(radius=1.0).__class__(kind="fingertips", max_opening=None,
                                                 finger_radius=1.0, grip_force=0.0)
    assert Gripper.fingertips(radius=np.float32(2.0)).finger_radius == 2.0  # numpy scalars


def test_named_grippers_are_the_data_readme_ones():
    c = Gripper.named("cornell")
    assert (c.max_opening, c.jaw, c.clearance) == (100.0, 20.0, 8.0)
    k = Gripper.named("cornell-crops")
    assert (k.max_opening, k.jaw, k.clearance) == (70.0, 14.0, 6.0)
    assert set(NAMED_GRIPPERS) == {"cornell", "cornell-crops"}
    with pytest.raises(ValueError, match="gripper: unknown named gripper 'robotiq'"):
        Gripper.named("robotiq")


def test_gripper_files_round_trip(tmp_path):
    g = Gripper.parallel_jaw(max_opening=85.0, jaw=22.0, clearance=5.0, name="2f85")
    path = tmp_path / "g.json"
    path.write_text(json.dumps(g.to_dict()))
    assert Gripper.from_file(path) == g
    toml = tmp_path / "g.toml"
    toml.write_text('name = "tips"\nfinger_radius = 3.0\n')
    t = Gripper.from_file(toml)
    assert t.kind == "fingertips" and t.finger_radius == 3.0 and t.max_opening is None
    (tmp_path / "bad.json").write_text('{"jaw": 1, "grip": 2}')
    with pytest.raises(ValueError, match="gripper: unknown key 'grip'"):
        Gripper.from_file(tmp_path / "bad.json")
    (tmp_path / "deep.json").write_text("[" * 100000 + "]" * 100000)
    with pytest.raises(ValueError, match="gripper: .* (not valid|must hold)"):
        Gripper.from_file(tmp_path / "deep.json")
    with pytest.raises(ValueError, match="gripper: cannot read"):
        Gripper.from_file(tmp_path / "missing.json")


def test_scaled_is_the_gripper_for_an_object_drawn_larger():
    g = Gripper.parallel_jaw(max_opening=100.0, jaw=20.0, clearance=8.0, jaw_depth=12.0)
    h = g.scaled(0.5)
    assert (h.max_opening, h.jaw, h.clearance, h.jaw_depth) == (50.0, 10.0, 4.0, 6.0)
    assert h.kind == g.kind and h.grip_force == g.grip_force
    p1, p2 = np.array([0.0, 0.0]), np.array([30.0, 10.0])
    np.testing.assert_allclose(h.rectangle(0.5 * p1, 0.5 * p2), 0.5 * g.rectangle(p1, p2))
    f = Gripper.fingertips(radius=3.0, clearance=1.0).scaled(2.0)
    assert (f.finger_radius, f.clearance, f.max_opening, f.jaw) == (6.0, 2.0, None, 0.0)
    with pytest.raises(ValueError, match="^factor"):
        g.scaled(0.0)
