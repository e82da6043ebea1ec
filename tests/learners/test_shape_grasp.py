"""The shape-grasp learner on hand-made data: registration, DMP, joint angles, demonstrations, plans."""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
import rdflib
from scipy.spatial.transform import Rotation

from kb.memory import Memory
from kb.pose import pose_compose
from learners.shape_grasp import (GraspPlanner, cluster_cloud, dmp_positions, load_classifier, load_hand,
                                  read_demonstrations, register)
from learners.shape_grasp.registration import tilt
from learners.shape_grasp.hand import HAND_PATH
from tests.learners.shape_demos import CLOSURE, COLOURS, GRASPS, UP, build_shape_memory, shape_points, view_png


def _angle_deg(q1: list[float], q2: list[float]) -> float:
    return float(np.degrees((Rotation.from_quat(q1) * Rotation.from_quat(q2).inv()).magnitude()))


def test_registration_recovers_a_known_transform() -> None:
    demo = shape_points("Hammer", seed=3)
    rot = Rotation.from_euler("xyz", [0.7, -1.2, 2.0])
    t = np.array([0.5, 0.1, 0.8])
    current = rot.apply(demo) + t
    reg = register(cluster_cloud(current, 8), cluster_cloud(demo, 8), tolerance=0.005)
    assert reg.match_rate == 1.0
    assert np.linalg.norm(reg.matrix[:3, 3] - t) < 0.001
    assert np.degrees((Rotation.from_matrix(reg.matrix[:3, :3]) * rot.inv()).magnitude()) < 1.0


def test_tilt_of_hand_computed_rotations() -> None:
    up = np.array([0.0, 0.0, 1.0])
    rots = np.stack([Rotation.from_euler("z", 1.3).as_matrix(), Rotation.from_euler("x", math.pi).as_matrix(),
                     Rotation.from_euler("y", math.radians(40)).as_matrix()])
    # a turn about the table's normal keeps the object upright; pi about x turns it over; 40 deg about y tilts 40 deg
    assert np.allclose(tilt(rots, up), [0.0, math.pi, math.radians(40)])
    # an object whose own up axis is -y (lying on its side in its frame): -90 deg about x stands it up (R(-y) = +z)
    assert np.allclose(tilt(Rotation.from_euler("x", -math.pi / 2).as_matrix(), np.array([0.0, -1.0, 0.0])), 0.0)
    assert np.allclose(tilt(rots, None), 0.0)


def test_registration_prior_keeps_a_symmetric_box_upright() -> None:
    # A 0.30 x 0.20 x 0.10 box grid matches itself equally under the four sign flips of its axes;
    # its up axis in its own frame is -z (it was demonstrated upside down in its frame), so the
    # prior must pick a flip that turns -z onto the map's +z: diag(1, -1, -1) or diag(-1, 1, -1).
    g = np.stack(np.meshgrid(np.linspace(-0.15, 0.15, 13), np.linspace(-0.1, 0.1, 9), np.linspace(-0.05, 0.05, 5),
                             indexing="ij"), axis=-1).reshape(-1, 3)
    box = cluster_cloud(g, 1)
    # tolerance: every point inside the box is within half the grid spacing (0.0125) of a grid point
    free = register(box, box, tolerance=0.013)
    assert free.match_rate == 1.0 and free.matrix[2, 2] == pytest.approx(1.0, abs=0.01)  # keeps z: turned over here
    held = register(box, box, tolerance=0.013, up=np.array([0.0, 0.0, -1.0]))
    assert held.match_rate == 1.0 and held.upright and held.tilt < math.radians(8.0)
    assert held.matrix[2, 2] == pytest.approx(-1.0, abs=0.01)


def test_dmp_reproduces_and_reaches_a_shifted_goal() -> None:
    t = np.linspace(0.0, 2.0, 101)
    s = t / 2
    m = 10 * s ** 3 - 15 * s ** 4 + 6 * s ** 5  # minimum jerk: at rest at both ends
    y = np.c_[0.3 * m, 0.1 * np.sin(np.pi * s), 0.5 - 0.4 * m]
    tt, yy = dmp_positions(t, y, y[0], y[-1])
    again = np.column_stack([np.interp(t, tt, yy[:, k]) for k in range(3)])
    assert np.abs(again - y).max() < 0.01  # within 1 cm of the demonstration everywhere
    goal = y[-1] + np.array([0.1, -0.05, 0.02])
    _, shifted = dmp_positions(t, y, y[0] + 0.05, goal)
    assert np.linalg.norm(shifted[-1] - goal) < 0.002 and np.linalg.norm(shifted[0] - (y[0] + 0.05)) < 1e-9


def test_joint_angles_of_hand_made_bones() -> None:
    doc = json.loads(HAND_PATH.read_text())
    angles = {j["name"]: 0.05 * (k + 1) for k, j in enumerate(doc["joints"])}
    # The bones built here with scipy from the file alone: child = parent · origin · Rot(axis, angle).
    frames = {doc["palm"]: (Rotation.from_euler("z", 0.3), np.array([0.2, -0.1, 1.0]))}
    for j in doc["joints"]:
        pr, pt = frames[j["parent"]]
        o = Rotation.from_euler("xyz", j["origin"]["rpy"])  # URDF rpy: fixed axes x, y, z
        frames[j["child"]] = (pr * o * Rotation.from_rotvec(np.asarray(j["axis"], float) * angles[j["name"]]),
                              pt + pr.apply(j["origin"]["xyz"]))
    bones = {k: [*p, *r.as_quat()] for k, (r, p) in frames.items()}
    got = load_hand().joint_angles(bones)
    assert np.allclose(got, [0.05 * (k + 1) for k in range(16)], atol=1e-6)


@pytest.fixture(scope="module")
def shape_memory(tmp_path_factory: pytest.TempPathFactory) -> Memory:
    return build_shape_memory(tmp_path_factory.mktemp("shape"))


def test_demonstrations_read_back(shape_memory: Memory) -> None:
    hand = load_hand()
    demos = read_demonstrations(shape_memory, hand)
    assert [(d.episode, d.cls) for d in demos] == [("CupDemo0", "Cup"), ("CupDemo1", "Cup"),
                                                  ("HammerDemo0", "Hammer"), ("HammerDemo1", "Hammer")]
    for d in demos:
        assert np.allclose(d.grasp[:3], GRASPS[d.cls][:3], atol=1e-4)
        assert _angle_deg(list(d.grasp[3:]), list(GRASPS[d.cls][3:])) < 0.01
        assert np.allclose(d.preshape, hand.preshape, atol=1e-4) and np.allclose(d.closure, CLOSURE, atol=1e-4)
        assert np.allclose(pose_compose(d.object_pose, d.approach[0])[:3], UP[:3], atol=1e-4)
        assert len(d.images) == 3
        assert np.allclose(d.cloud, shape_points(d.cls, seed=int(d.episode[-1]) + (2 if d.cls == "Cup" else 0)),
                           atol=1e-5)


@pytest.mark.parametrize("cls", ["Hammer", "Cup"])
def test_plan_for_an_unseen_orientation(shape_memory: Memory, cls: str, tmp_path: Path) -> None:
    planner = GraspPlanner(shape_memory, models=tmp_path / "models")
    pose = [0.4, -0.2, 0.85, *Rotation.from_euler("xyz", [2.5, 0.4, -1.0]).as_quat()]
    local = shape_points(cls, seed=99)
    o = Rotation.from_quat(pose[3:])
    points = o.apply(local) + pose[:3]
    views = [view_png(local, COLOURS[cls], k) for k in range(3)]
    plan = planner.plan(points, list(UP), views, steps=20)
    truth = pose_compose(pose, GRASPS[cls])
    assert plan.cls == cls and plan.class_probability > 0.5
    assert np.linalg.norm(np.asarray(plan.grasp_pose[:3]) - truth[:3]) < 0.01
    assert _angle_deg(plan.grasp_pose[3:], truth[3:]) < 5.0
    assert plan.trajectory.shape == (20, 8)
    assert np.allclose(plan.trajectory[0, 1:4], UP[:3], atol=1e-6)
    assert np.linalg.norm(plan.trajectory[-1, 1:4] - np.asarray(plan.grasp_pose[:3])) < 0.005
    assert np.allclose(plan.trajectory[:, 4:], plan.grasp_pose[3:])
    assert plan.closure == pytest.approx([CLOSURE] * 16, abs=1e-4)
    line = planner.plan(points, list(UP), cls=cls, motion="line", steps=3)
    mid = (np.asarray(UP[:3]) + np.asarray(line.grasp_pose[:3])) / 2
    assert np.allclose(line.trajectory[1, 1:4], mid, atol=1e-9)
    _, info = load_classifier(tmp_path / "models")
    assert info.kind == "shape-class" and info.counts == {"Cup": 6, "Hammer": 6} and info.n_records == 12


def test_plan_errors(shape_memory: Memory) -> None:
    planner = GraspPlanner(shape_memory)
    points = shape_points("Hammer")
    with pytest.raises(ValueError, match=r"expected a class with demonstrations \(\['Cup', 'Hammer'\]\), got 'Lamp'"):
        planner.plan(points, list(UP), cls="Lamp")
    with pytest.raises(ValueError, match="expected views to recognise the class from or the class, got neither"):
        planner.plan(points, list(UP))
    with pytest.raises(ValueError, match=r"expected a registration among \('clusters', 'whole'\), got 'icp'"):
        planner.plan(points, list(UP), cls="Cup", registration="icp")
    assert math.isfinite(planner.plan(points, list(UP), cls="Hammer", registration="whole").match_rate)


def test_refresh_follows_demonstrations_only(tmp_path: Path) -> None:
    from tests.conftest import ROBCOG_2016, ingest_paths

    memory = build_shape_memory(tmp_path, per_class=1)
    planner = GraspPlanner(memory)
    planner.refresh()
    demos = planner.demos
    assert [d.episode for d in demos] == ["CupDemo0", "HammerDemo0"]
    ingest_paths(memory, ROBCOG_2016 / "u_0_EventData.owl")  # an episode without clouds
    planner.refresh()
    assert planner.demos is demos  # not read again
    memory.delete("CupDemo0")
    planner.refresh()
    assert [d.episode for d in planner.demos] == ["HammerDemo0"] and planner.classifier is None


def test_the_squeeze_depth_of_a_grasp_event() -> None:
    import rdflib

    from learners.shape_grasp.demos import squeeze_of

    kr = "http://knowrob.org/kb/knowrob.owl#"
    g, ev, other = rdflib.Graph(), rdflib.URIRef(kr + "Grasp_1"), rdflib.URIRef(kr + "Grasp_2")
    g.add((ev, rdflib.URIRef(kr + "squeezeDepth"), rdflib.Literal("0 2.2 1.1 0.66")))
    g.add((other, rdflib.URIRef(kr + "squeezeDepth"), rdflib.Literal("0 2.2 x")))
    assert squeeze_of(g, ev, 4).tolist() == [0.0, 2.2, 1.1, 0.66]
    assert squeeze_of(g, rdflib.URIRef(kr + "Grasp_3"), 4) is None
    with pytest.raises(ValueError, match="expected one knowrob:squeezeDepth of 16 numbers on .*Grasp_1"):
        squeeze_of(g, ev, 16)
    with pytest.raises(ValueError, match=r"Grasp_2, got \['0 2.2 x'\]"):
        squeeze_of(g, other, 4)


def _robot_grasp(memory: Memory, root: Path, tag: str, demonstration: str, held: bool, error: str = "") -> None:
    """Ingest the robot episode ``tag``: one grasp of a cup carried from ``demonstration`` ("": no plan, ``error``)."""
    from kb.readers import discover, read_episode
    from sim.robot.grasplab.trial import TrialResult
    from sim.robot.grasplab.triallog import GraspTrialLog

    start, end = [0.5, 0.0, 0.8, 0.0, 0.0, 0.0, 1.0], [0.5, 0.0, 0.95, 0.0, 0.0, 0.0, 1.0]
    plan = {"episode": demonstration} if demonstration else {}
    result = TrialResult(held, 10.0 if held else 0.5, 0.15 if held else 0.0, plan, 0.001, 14.5,
                         error, [0.3, 0.0, 1.3, 0.0, 0.0, 0.0, 1.0], [0.5, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0], start, end)
    folder = root / tag
    folder.mkdir(parents=True)
    for name, data in GraspTrialLog(tag, "Cup", result).files().items():
        (folder / name).write_bytes(data)
    for src in discover([folder]):
        memory.ingest(read_episode(src))


def test_the_robots_own_grasps_rank_near_tied_demonstrations(tmp_path: Path) -> None:
    from learners.shape_grasp.experience import grasp_outcomes

    memory = build_shape_memory(tmp_path)
    planner = GraspPlanner(memory)
    pose = [0.4, -0.2, 0.85, *Rotation.from_euler("xyz", [0.0, 0.0, 0.7]).as_quat()]
    points = Rotation.from_quat(pose[3:]).apply(shape_points("Cup", seed=99)) + pose[:3]
    first = planner.plan(points, list(UP), cls="Cup", steps=5).episode
    other = {"CupDemo0": "CupDemo1", "CupDemo1": "CupDemo0"}[first]
    _robot_grasp(memory, tmp_path / "robot", "GraspTrial_1", first, held=False)
    assert memory.info("GraspTrial_1").generation == "robot"
    assert grasp_outcomes(memory.graph("GraspTrial_1")) == [(first, False)]
    assert memory.poses("GraspTrial_1").pose_at(next(a for a in memory.poses("GraspTrial_1").actors()
                                                      if a.startswith("Cup_")), 14.5) == pytest.approx(
        [0.5, 0.0, 0.95, 0.0, 0.0, 0.0, 1.0], abs=1e-4)
    # Failed once, never held: the near-tied other demonstration goes first; without experience it does not.
    assert planner.plan(points, list(UP), cls="Cup", steps=5).episode == other
    assert planner.plan(points, list(UP), cls="Cup", steps=5, experience=False).episode == first
    # Held twice against one failure: no longer failing.
    _robot_grasp(memory, tmp_path / "robot", "GraspTrial_2", first, held=True)
    _robot_grasp(memory, tmp_path / "robot", "GraspTrial_3", first, held=True)
    assert planner.plan(points, list(UP), cls="Cup", steps=5).episode == first
    assert (planner.experience.of(first).held, planner.experience.of(first).failed) == (2, 1)
    assert (planner.experience.of(other).held, planner.experience.of(other).failed) == (0, 0)
    # A trial whose plan was refused names no demonstration: it counts for none; its failure is linked.
    _robot_grasp(memory, tmp_path / "robot", "GraspTrial_4", "", held=False, error="HTTP 422: no class")
    assert grasp_outcomes(memory.graph("GraspTrial_4")) == []
    g = memory.graph("GraspTrial_4")
    kr = "http://knowrob.org/kb/knowrob.owl#"
    failures = list(g.objects(None, rdflib.URIRef(kr + "failure")))
    assert len(failures) == 1 and (failures[0], rdflib.RDF.type, rdflib.URIRef(kr + "ManipulationFailure")) in g
    assert [str(o) for o in g.objects(failures[0], rdflib.URIRef(kr + "failureReason"))] == ["HTTP 422: no class"]
    planner.plan(points, list(UP), cls="Cup", steps=5)
    assert set(planner.experience.records) == {first}
