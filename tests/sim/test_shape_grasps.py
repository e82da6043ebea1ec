"""The ShapeGrasps experiment's orientations and the simulated operator's grasp table."""
from __future__ import annotations

import math

import numpy as np
import pytest

from kb.pose import matrix_from_pose, quaternion_from_yaw
from sim.experiments.shape_grasps import DEMOS_PER_OBJECT, MIN_UNSEEN_DEG, demo_yaws, test_yaws as yaws_of_trials
from sim.robot.grasplab.operator import GRASPS, Grasp, comfortable_tool2obj
from sim.robot.grasplab.world import object_names

pytestmark = pytest.mark.sim


def test_every_object_has_a_grasp_and_quarter_turn_demonstrations() -> None:
    assert sorted(GRASPS) == sorted(object_names())
    assert len(object_names()) == 10
    # The hammer is the sixth object: offset 0.35 + 5 * 0.11 = 0.90 rad, then a quarter turn apart.
    assert demo_yaws("hammer") == [0.9, round(0.9 + math.pi / 2, 4), round(0.9 + math.pi, 4), round(0.9 + 1.5 * math.pi, 4)]
    assert len(demo_yaws("lamp")) == DEMOS_PER_OBJECT


def test_trial_orientations_are_seeded_and_unseen() -> None:
    trials = yaws_of_trials("cup", 10, seed=0)
    assert trials == yaws_of_trials("cup", 10, seed=0)
    assert trials != yaws_of_trials("cup", 10, seed=1)
    for yaw, dist in trials:
        gaps = [min(abs(yaw - d) % (2 * math.pi), 2 * math.pi - abs(yaw - d) % (2 * math.pi)) for d in demo_yaws("cup")]
        assert dist == pytest.approx(min(gaps))
        assert math.degrees(dist) >= MIN_UNSEEN_DEG


def test_the_flipped_grasp_is_turned_by_pi_about_the_palm_normal_through_the_pivot() -> None:
    g = Grasp((0.1, 0.02, 0.3, 0.0, 0.0, 0.0, 1.0), (0.0,) * 16, (0.0,) * 16, "", pivot=(0.0, 0.0, 0.0),
              normal=(0.0, 0.0, 1.0))
    # A half turn about +z through the origin: (x, y, z) -> (-x, -y, z), the frame turned by pi about z.
    m = matrix_from_pose(list(g.flipped()))
    np.testing.assert_allclose(m[:3, 3], [-0.1, -0.02, 0.3], atol=1e-12)
    np.testing.assert_allclose(m[:3, :3], np.diag([-1.0, -1.0, 1.0]), atol=1e-12)


def test_the_operator_points_the_fingers_away_from_themself() -> None:
    hammer = GRASPS["hammer"]
    for yaw in np.linspace(0.0, 2 * math.pi, 9):
        obj = [0.5, 0.0, 0.0, *quaternion_from_yaw(yaw).tolist()]
        from kb.pose import pose_compose

        fingers = matrix_from_pose(pose_compose(obj, comfortable_tool2obj(hammer, obj)))[:3, 2]
        assert fingers[0] >= -1e-9  # the person stands at the origin, the hammer at +x
    scissors = GRASPS["scissors"]
    obj = [0.5, 0.0, 0.0, *quaternion_from_yaw(math.pi).tolist()]
    assert comfortable_tool2obj(scissors, obj) == list(scissors.tool2obj)
