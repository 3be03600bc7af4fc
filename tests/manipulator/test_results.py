"""Reach results: the JSON form, its contacts written by the one serializer, plain statuses."""

import json

import pytest

from fcgrasp.closure.contacts import CONTACT_KEYS, Contacts
from fcgrasp.geometry.motion import rigid_motion
from fcgrasp.manipulator import REACH_STATUSES, ReachResult, ReachRun, reach, reach_moving
from fcgrasp.shapes import ellipse

MU = 0.364


@pytest.fixture(scope="module")
def static():
    return reach(ellipse(3.0, 2.0), mu=MU, start=(0.1, 0.45))


@pytest.fixture(scope="module")
def moving():
    pytest.importorskip("fcgrasp.tracking")
    motion = rigid_motion(ellipse(3.0, 2.0), velocity=(0.3, 0.0), angular_velocity=0.2)
    return reach_moving(motion, mu=MU, duration=6.0, start=(0.1, 0.45), sequential=False)


def _contacts(c, length):
    return Contacts(c.s, c.points, c.normals, c.theta, length,
                    getattr(c, "input_theta", None)).to_json()


def test_static_grasp_contacts_are_the_contacts_json(static):
    assert isinstance(static, ReachResult) and isinstance(static.synchronised, ReachRun)
    doc = json.loads(json.dumps(static.to_dict()))
    assert doc["grasp"]["contacts"] == _contacts(static.grasp, static.contour.length)
    assert all(tuple(c)[:len(CONTACT_KEYS)] == CONTACT_KEYS for c in doc["grasp"]["contacts"])


def test_moving_grasp_is_the_tracked_frame_json(moving):
    frame = moving.final_frame
    doc = json.loads(json.dumps(moving.to_dict()))
    assert doc["grasp"] == json.loads(json.dumps(frame.to_dict()))
    assert doc["grasp"]["contacts"] == _contacts(frame, frame.contour.length)
    assert doc["sequential_status"] is None


def test_statuses_are_plain_names(static, moving):
    """A status is one name of REACH_STATUSES; what went wrong is in ``reason``, not packed in."""
    for r in (static, moving):
        runs = [r.synchronised] + ([] if r.sequential is None else [r.sequential])
        assert r.status in REACH_STATUSES and r.to_dict()["status"] == r.status
        assert all(run.status in REACH_STATUSES for run in runs)
        assert ":" not in r.status and isinstance(r.reason, str) and r.reason
