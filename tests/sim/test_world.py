"""The robot's PyBullet world: building every kitchen, resting objects, navigation and perception."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from sim.robot import actions
from sim.robot.actions import Failure
from sim.vr.kitchens import KITCHENS, Furniture, kitchen
from sim.robot.robots import Robot
from sim.robot.world import World

pytestmark = pytest.mark.sim

#: A wall standing between the middle of the robot_similar kitchen and its sink counter.
SCREEN = Furniture("Wall_screen", "Wall", (1.65, 1.5, 1.25), 0.0, (0.1, 2.0, 2.5), False)


@pytest.fixture(scope="module")
def world():
    """robot_similar with a bowl, a cup and a spoon on the SinkArea, a PR2 and a Boxy off the map."""
    w = World(kitchen("robot_similar"))
    w.spawn("Bowl", w.pose_on("SinkArea", "Bowl", 0.12, -0.2))
    w.spawn("Cup", w.pose_on("SinkArea", "Cup", 0.12, 0.2, 0.5))
    w.spawn("Spoon", w.pose_on("SinkArea", "Spoon", 0.15, 0.0, math.pi / 2))
    Robot(w, "pr2")
    Robot(w, "boxy")
    yield w
    w.close()


@pytest.fixture
def pr2(world):
    world.reset()
    return world.robots["pr2"]


def sink_front(w: World) -> float:
    sink = w.piece("SinkArea")
    return sink.position[0] + sink.size[0] / 2


@pytest.mark.parametrize("name", sorted(KITCHENS))
def test_world_builds_every_kitchen_and_a_bowl_rests_on_its_sink(name):
    with World(kitchen(name)) as w:
        assert sorted(f.name for f in w.furniture.values()) == sorted(f.name for f in w.kitchen.furniture)
        assert w.furniture[w.floor].cls == "Floor"
        pose = w.pose_on("SinkArea", "Bowl", 0.1, 0.0)
        w.spawn("Bowl", pose)
        w.step(240)
        assert np.allclose(w.object_pose("bowl")[:3], pose[:3], atol=0.002)
        assert w.supports("bowl") == w.kitchen.surface("SinkArea")


def test_objects_rest_stably_on_the_sink_area(world):
    world.reset()
    world.step(480)
    sink = world.kitchen.surface("SinkArea")
    for name, obj in world.objects.items():
        pose = world.object_pose(name)
        assert np.linalg.norm(np.subtract(pose[:3], obj.spawn_pose[:3])) < 0.002, name
        assert abs(abs(float(np.dot(pose[3:], obj.spawn_pose[3:]))) - 1.0) < 1e-4, name  # no turn, no tilt
        assert world.supports(name) == sink, name
        assert pose[2] - obj.model.size[2] / 2 == pytest.approx(sink.top_z, abs=0.002)


def test_spawn_names_and_rejects_a_taken_name(world):
    body = world.spawn("Fork", world.pose_on("SinkArea", "Fork", 0.1, 0.6))
    try:
        assert world.objects["fork"].body == body
        with pytest.raises(ValueError, match="expected a new object name, got 'fork'"):
            world.spawn("Fork", world.pose_on("SinkArea", "Fork", 0.1, 0.7), name="fork")
        with pytest.raises(ValueError, match="expected an object class"):
            world.spawn("Teapot", [0, 0, 1, 0, 0, 0, 1])
    finally:
        world.remove("fork")
    assert "fork" not in world.objects


def test_reset_puts_objects_back(world, pr2):
    world.p.resetBasePositionAndOrientation(world.objects["cup"].body, [2.0, 2.0, 0.5], [0, 0, 0, 1],
                                            physicsClientId=world.client)
    world.reset()
    assert world.object_pose("cup") == pytest.approx(world.objects["cup"].spawn_pose, abs=1e-9)


def test_navigation_refuses_the_sink_area_and_outside_the_room(world, pr2):
    front = sink_front(world)
    inside = actions.navigate(pr2, world, (0.5, 1.5, 0.0))
    assert inside.failure is not None and inside.failure.kind == "navigation" and not inside.ok
    assert inside.failure.reason.startswith("footprint collides with SinkArea_")
    outside = actions.navigate(pr2, world, (-1.0, 1.5, 0.0))
    assert outside.failure is not None and outside.failure.kind == "navigation"
    assert "leaves the room (0.0, 0.0, 5.0, 4.2)" in outside.failure.reason
    assert pr2.base == pr2.home  # refused: not moved
    # 0.6 m in front of the counter's front face, facing it (quaternion form of the pose).
    pose = [front + 0.6, 1.5, 0.0, 0.0, 0.0, 1.0, 0.0]
    assert actions.navigate(pr2, world, pose).value == pytest.approx([front + 0.6, 1.5, 0, 0, 0, 1, 0], abs=1e-9)
    assert pr2.set_base(front + 0.2, 1.5, math.pi) is False  # the base's front would be inside the counter
    assert pr2.base == pytest.approx((front + 0.6, 1.5, math.pi))


def test_perception_sees_the_bowl_from_in_front_of_the_counter(world, pr2):
    assert actions.navigate(pr2, world, (sink_front(world) + 0.6, 1.5, math.pi)).ok
    pose = actions.perceive(pr2, world, "bowl").value
    assert pose == pytest.approx(world.object_pose("bowl"))
    tilt = pr2.joint_positions([pr2.head_tilt])[0]
    assert tilt > 0.3  # looking down at the counter
    assert actions.perceive(pr2, world, "cup").ok and actions.perceive(pr2, world, "spoon").ok


def test_perception_fails_too_far_and_outside_the_heads_range(world, pr2):
    assert actions.navigate(pr2, world, (4.0, 2.0, math.pi)).ok
    far = actions.perceive(pr2, world, "bowl")  # camera at (3.97, 2.0, 1.58), bowl at (0.535, 1.3, 0.896)
    assert far.failure is not None and far.failure.kind == "perception"
    assert far.failure.reason == "'bowl' is 3.57 m from the camera, farther than 2.5 m"
    # Boxy next to the counter facing away: its head (pan limit pi/2) cannot turn to it.
    boxy = world.robots["boxy"]
    assert actions.navigate(boxy, world, (sink_front(world) + 0.5, 1.5, 0.0)).ok
    behind = actions.perceive(boxy, world, "bowl")
    assert behind.failure is not None and behind.failure.kind == "perception"
    assert behind.failure.reason.startswith("the head cannot turn to")


def test_perception_fails_behind_a_wall():
    base = kitchen("robot_similar")
    with World(dataclasses.replace(base, furniture=base.furniture + (SCREEN,))) as w:
        w.spawn("Bowl", w.pose_on("SinkArea", "Bowl", 0.12, -0.2))
        robot = Robot(w, "pr2")
        assert actions.navigate(robot, w, (2.1, 1.7, math.pi)).ok
        hidden = actions.perceive(robot, w, "bowl")
        assert hidden.failure == Failure("perception", "'bowl' is occluded by Wall_screen")
        assert actions.navigate(robot, w, (sink_front(w) + 0.5, 1.5, math.pi)).ok
        assert actions.perceive(robot, w, "bowl").ok
