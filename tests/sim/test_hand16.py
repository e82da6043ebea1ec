"""The 16-DoF hand: hand16.json, the URDFs generated from it and their kinematics in PyBullet."""
from __future__ import annotations

import json
import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from sim.models import make_hand_urdf
from sim.robot.grasplab.hand import HAND_FILE, MODELS, load_hand

pytestmark = pytest.mark.sim

HAND = json.loads(HAND_FILE.read_text())


def _revolute(path):
    root = ET.parse(path).getroot()
    return [j for j in root.iter("joint") if j.get("type") == "revolute"]


def test_the_committed_urdfs_are_what_the_script_writes(tmp_path) -> None:
    make_hand_urdf.main(["--out", str(tmp_path)])
    for name in ("panda_hand16.urdf", "hand16.urdf"):
        assert (tmp_path / name).read_text() == (MODELS / name).read_text(), f"{name} is stale: run make_hand_urdf.py"


def test_the_hand_urdf_has_the_16_joints_of_hand16_json() -> None:
    joints = _revolute(MODELS / "hand16.urdf")
    assert len(joints) == 16 == len(HAND["joints"])
    for j, spec in zip(joints, HAND["joints"]):
        assert j.get("name") == spec["name"]
        assert (j.find("parent").get("link"), j.find("child").get("link")) == (spec["parent"], spec["child"])
        np.testing.assert_allclose([float(v) for v in j.find("axis").get("xyz").split()], spec["axis"])
        np.testing.assert_allclose([float(v) for v in j.find("origin").get("xyz").split()], spec["origin"]["xyz"],
                                   atol=1e-6)
        np.testing.assert_allclose([float(v) for v in j.find("origin").get("rpy").split()], spec["origin"]["rpy"],
                                   atol=1e-6)
        lim = j.find("limit")
        assert (float(lim.get("lower")), float(lim.get("upper"))) == tuple(spec["limits"])


def test_the_panda_urdf_is_the_arm_and_the_hand() -> None:
    names = [j.get("name") for j in _revolute(MODELS / "panda_hand16.urdf")]
    assert names == [f"panda_joint{k}" for k in range(1, 8)] + [j["name"] for j in HAND["joints"]]
    root = ET.parse(MODELS / "panda_hand16.urdf").getroot()
    mount = next(j for j in root.iter("joint") if j.get("name") == "hand_mount")
    assert (mount.find("parent").get("link"), mount.find("child").get("link")) == ("panda_link8", "palm")


def test_flexing_the_index_finger_turns_its_link_about_y() -> None:
    import pybullet as p

    c = p.connect(p.DIRECT)
    try:
        hand = load_hand()
        body = p.loadURDF(str(MODELS / "hand16.urdf"), useFixedBase=True, physicsClientId=c)
        index = {p.getJointInfo(body, i, physicsClientId=c)[1].decode(): i for i in range(p.getNumJoints(body, physicsClientId=c))}
        links = {p.getJointInfo(body, i, physicsClientId=c)[12].decode(): i for i in range(p.getNumJoints(body, physicsClientId=c))}
        p.resetJointState(body, index["index_joint_1"], math.pi / 2, physicsClientId=c)
        # Palm frame = base link frame; the palm's inertial origin (0, 0, 0.0525) is where PyBullet puts the base.
        base = np.array(p.getBasePositionAndOrientation(body, physicsClientId=c)[0]) - [0, 0, 0.0525]
        # index_link_1 starts at (0, -0.03, 0.10 + 0.012); flexed by pi/2 about +y its +z (0.05 to
        # link_2) points along +x, so index_link_2's frame is at (0.05, -0.03, 0.112).
        state = p.getLinkState(body, links["index_link_2"], computeForwardKinematics=True, physicsClientId=c)
        np.testing.assert_allclose(np.array(state[4]) - base, [0.05, -0.03, 0.112], atol=1e-6)
        tool = p.getLinkState(body, links[hand.tool_link], computeForwardKinematics=True, physicsClientId=c)
        np.testing.assert_allclose(np.array(tool[4]) - base, HAND["tool_frame"]["xyz"], atol=1e-6)
    finally:
        p.disconnect(c)
