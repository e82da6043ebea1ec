"""The two robot bodies and the manipulation primitives: IK, grasp, place, reach."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from sim.robot import actions
from sim.vr.kitchens import kitchen
from sim.robot.robots import ROBOTS, ROBOTS_DIR, InvalidRobotFile, Robot, load_robot
from sim.robot.world import World

pytestmark = pytest.mark.sim


@pytest.fixture(scope="module")
def world():
    """robot_similar with a bowl and a cup on the SinkArea, a PR2 and a Boxy off the map."""
    w = World(kitchen("robot_similar"))
    w.spawn("Bowl", w.pose_on("SinkArea", "Bowl", 0.12, -0.2))
    w.spawn("Cup", w.pose_on("SinkArea", "Cup", 0.12, 0.2))
    Robot(w, "pr2")
    Robot(w, "boxy")
    w.settle()
    yield w
    w.close()


@pytest.fixture
def pr2(world):
    world.reset()
    return world.robots["pr2"]


def at_sink(world: World, robot: Robot, gap: float = 0.12) -> tuple[float, float, float]:
    """Facing the sink counter, ``gap`` metres between its front face and the base."""
    sink = world.piece("SinkArea")
    return (sink.position[0] + sink.size[0] / 2 + robot.spec.footprint[0] / 2 + gap, 1.5, math.pi)


def at_table(world: World, robot: Robot, gap: float = 0.12) -> tuple[float, float, float]:
    """At the DiningTable's seat side (+y), facing it."""
    table = world.piece("DiningTable")
    return (table.position[0], table.position[1] + table.size[1] / 2 + robot.spec.footprint[0] / 2 + gap, -math.pi / 2)


def test_robot_constants():
    pr2, boxy = ROBOTS["pr2"], ROBOTS["boxy"]
    assert (pr2.footprint, pr2.vr_base_offset, pr2.reach) == ((0.66, 0.66), 0.20, (0.45, 0.85))
    assert (boxy.footprint, boxy.vr_base_offset, boxy.reach) == ((0.84, 0.64), 0.30, (0.50, 0.75))
    assert pr2.footprint_radius == pytest.approx(0.467, abs=1e-3)
    assert boxy.footprint_radius == pytest.approx(0.528, abs=1e-3)
    assert pr2.max_perception_distance == boxy.max_perception_distance == 2.5
    assert (pr2.grasp_distance, pr2.arm_length, pr2.arm_shift) == ((0.64, 0.70), 0.901, 0.10)
    assert (boxy.grasp_distance, boxy.arm_length, boxy.arm_shift) == ((0.68, 0.76), 0.70, 0.0)
    assert pr2.field_of_view == boxy.field_of_view == (math.radians(60), math.radians(45))
    assert (pr2.urdf, boxy.urdf) == ("pr2.urdf", "boxy.urdf")
    assert pr2.arms == boxy.arms == ("left", "right")


def test_the_robots_come_from_their_data_files():
    assert sorted(p.stem for p in ROBOTS_DIR.glob("*.json") if p.stem != "hand16") == sorted(ROBOTS)
    assert all(load_robot(ROBOTS_DIR / f"{name}.json") == spec for name, spec in ROBOTS.items())


@pytest.mark.parametrize("change, match", [
    (lambda d: d.pop("footprint"), r"expected footprint in .*pr2\.json to be two numbers, got no such key"),
    (lambda d: d.update(park=[0.1]), r"expected park in .*pr2\.json to be 7 numbers \(radians\), got \[0\.1\]"),
    (lambda d: d.update(arm_length="long"), r"expected arm_length in .*pr2\.json to be a number, got 'long'"),
    (lambda d: d.update(arm_reach=0.9), r"expected .*pr2\.json to be an object of the keys .*, got 'arm_reach'"),
    (lambda d: d.update(name="boxy"), r"expected name in .*pr2\.json to be the file's name 'pr2', got 'boxy'"),
])
def test_a_bad_robot_file_is_named_with_its_key(tmp_path, change, match):
    data = json.loads((ROBOTS_DIR / "pr2.json").read_text(encoding="utf-8"))
    change(data)
    path = tmp_path / "pr2.json"
    path.write_text(json.dumps(data), encoding="utf-8")
    with pytest.raises(InvalidRobotFile, match=match):
        load_robot(path)


def test_bodies_match_their_specs(world, pr2):
    boxy = world.robots["boxy"]
    for robot in (pr2, boxy):
        (x0, y0, _), (x1, y1, _) = world.p.getAABB(robot.body, -1, physicsClientId=world.client)
        assert (round(x1 - x0, 2), round(y1 - y0, 2)) == robot.spec.footprint
        assert len(robot.arms) == 2 and all(len(a.joints) == 7 for a in robot.arms.values())
        assert robot.camera_pose()[2] == pytest.approx(robot.spec.camera_height, abs=1e-6)
    pr2.set_torso(0.0)
    assert pr2.camera_pose()[2] == pytest.approx(1.28, abs=1e-6)
    # Arm length: the straight arm from the shoulder-lift joint to the tool frame.
    for robot in (pr2, boxy):
        robot.set_arm("left", [0.0] * 7)
        shoulder = np.array(robot.link_pose(robot.arms["left"].joints[1])[:3])
        assert np.linalg.norm(np.array(robot.tool_pose("left")[:3]) - shoulder) == pytest.approx(robot.spec.arm_length)


def test_pr2_grasps_a_bowl_from_the_top_and_it_moves_with_the_gripper(world, pr2):
    assert actions.navigate(pr2, world, at_sink(world, pr2)).ok
    before = world.object_pose("bowl")
    lifted = actions.grasp(pr2, world, "bowl", "top", "left").value
    assert lifted, lifted
    held = pr2.held["left"]
    assert held.name == "bowl" and held.grasp == "top"
    assert world.p.getConstraintInfo(held.constraint, physicsClientId=world.client)[4] == world.p.JOINT_FIXED
    assert np.subtract(lifted[:3], before[:3]) == pytest.approx([0, 0, actions.LIFT], abs=0.003)
    # The tool came down from above, 3 cm below the bowl's rim.
    tool = np.array(pr2.tool_pose("left"))
    assert tool[:3] - lifted[:3] == pytest.approx([0, 0, 0.035 - 0.03], abs=0.005)
    # The bowl follows the gripper: physics steps (the constraint) and arm motion alike.
    world.step(60)
    assert world.object_pose("bowl")[:3] == pytest.approx(lifted[:3], abs=0.003)
    q = pr2.arm_positions("left")
    q[0] += 0.2
    pr2.set_arm("left", q)
    moved = np.array(pr2.tool_pose("left")[:3]) - tool[:3]
    assert np.linalg.norm(moved) > 0.1
    assert np.array(world.object_pose("bowl")[:3]) - lifted[:3] == pytest.approx(moved, abs=0.003)


def test_place_on_the_dining_table(world, pr2):
    assert actions.navigate(pr2, world, at_sink(world, pr2)).ok
    assert actions.grasp(pr2, world, "bowl", "top", "left").ok
    assert actions.park_arms(pr2, world) == actions.Outcome(True)
    assert actions.navigate(pr2, world, at_table(world, pr2)).ok
    target = world.pose_on("DiningTable", "Bowl", 0.0, 0.15)
    rest = actions.place(pr2, world, "bowl", target, "left").value
    assert rest, rest
    assert "left" not in pr2.held and not world.p.getNumConstraints(physicsClientId=world.client)
    assert rest[:3] == pytest.approx(target[:3], abs=0.01)
    assert world.supports("bowl") == world.piece("DiningTable")
    world.step(240)
    assert world.object_pose("bowl")[:3] == pytest.approx(rest[:3], abs=0.002)


def test_place_off_the_table_edge_falls(world, pr2):
    assert actions.navigate(pr2, world, at_sink(world, pr2)).ok
    assert actions.grasp(pr2, world, "bowl", "top", "left").ok
    assert actions.navigate(pr2, world, at_table(world, pr2)).ok
    target = world.pose_on("DiningTable", "Bowl", 0.0, 0.46)  # centre 6 cm beyond the edge
    fell = actions.place(pr2, world, "bowl", target, "left")
    assert fell.failure is not None and fell.failure.kind == "manipulation"
    assert fell.failure.reason.startswith("object fell: 'bowl' ended on Floor_")


def test_grasp_refuses_a_grasp_the_object_has_not(world, pr2):
    assert actions.navigate(pr2, world, at_sink(world, pr2)).ok
    no = actions.grasp(pr2, world, "bowl", "handle", "left")
    assert no.failure is not None and no.failure.kind == "manipulation" and not no.ok
    assert no.failure.reason == "grasp 'handle' is not among the Bowl's grasps ['front', 'left-side', 'right-side', 'top']"
    with pytest.raises(ValueError, match="expected an arm among"):
        actions.grasp(pr2, world, "bowl", "top", "middle")


def test_failed_grasp_leaves_the_robot_as_it_was(world, pr2):
    assert actions.navigate(pr2, world, at_sink(world, pr2, gap=0.05)).ok  # too close: the elbow hits the counter
    q = pr2.arm_positions("left")
    failed = actions.grasp(pr2, world, "bowl", "top", "left")
    assert failed.failure is not None and failed.failure.kind == "manipulation"
    assert failed.failure.reason == "the left arm would collide with SinkArea_Szpm on the way to the pre-grasp pose"
    assert pr2.arm_positions("left") == pytest.approx(q) and not pr2.held


@pytest.mark.parametrize("name", ["pr2", "boxy"])
def test_an_object_1_2_m_away_is_out_of_reach(world, name):
    world.reset()
    robot = world.robots[name]
    bowl = world.object_pose("bowl")
    assert actions.navigate(robot, world, (bowl[0] + 1.2, bowl[1], math.pi)).ok
    for g in ("top", "front"):
        far = actions.grasp(robot, world, "bowl", g, "left")
        assert far.failure is not None and far.failure.kind == "manipulation"
        assert far.failure.reason.startswith("the pre-grasp pose of the left arm is out of reach (IK misses by")


def test_boxy_grasps_the_bowl_closer(world):
    world.reset()
    boxy = world.robots["boxy"]
    assert actions.navigate(boxy, world, at_sink(world, boxy, gap=0.05)).ok
    assert actions.grasp(boxy, world, "bowl", "top", "left").ok


def test_ik_respects_joint_limits(world, pr2):
    assert actions.navigate(pr2, world, at_sink(world, pr2)).ok
    rng = np.random.default_rng(7)
    base = np.array(pr2.base_pose()[:3])
    solved = 0
    for arm in ("left", "right"):
        for _ in range(25):
            target = base + rng.uniform([-0.9, -0.7, 0.4], [-0.2, 0.7, 1.4])
            quat = rng.normal(size=4)
            q, _, _ = pr2.solve_ik(arm, [*target, *(quat / np.linalg.norm(quat))])
            if q is not None:
                solved += 1
                assert pr2.within_limits(arm, q)
                pr2.set_arm(arm, q)
                assert np.linalg.norm(np.array(pr2.tool_pose(arm)[:3]) - target) <= 0.02
    assert solved >= 5
    states = pr2.joint_positions(pr2.movable)
    assert np.all(states >= pr2.lower - 1e-9) and np.all(states <= pr2.upper + 1e-9)


def test_runs_are_deterministic(world, pr2):
    def run():
        world.reset()
        actions.navigate(pr2, world, at_sink(world, pr2))
        actions.grasp(pr2, world, "cup", "top", "right")
        actions.navigate(pr2, world, at_table(world, pr2))
        return actions.place(pr2, world, "cup", world.pose_on("DiningTable", "Cup", -0.2, 0.15), "right")

    first = run()
    assert first.ok and run() == first
