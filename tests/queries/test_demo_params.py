"""The motion parameters on batches of the simulated VR demonstrator, in the robot's kitchens.

A small part of each batch is generated (the first episodes of LikeReal, 3Var and LeftSide;
same seeds as the full batches) and ingested with the robot kitchens' semantic maps.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Iterator

import pytest
from typer.testing import CliRunner

from queries.params import motion_parameter
from tests.robot_memory import robot_memory

pytestmark = [pytest.mark.prolog, pytest.mark.sim]

LIKE_REAL = "subclass_of(Object, 'bowl'), episode(Episode), occurs(Episode, Event, GraspStart, GraspTime), " \
    "type(Event, 'GraspingSomething'), property(Event, 'objectActedOn', Object), " \
    "occurs(Episode, TouchEvent, TouchStart, TouchEnd), type(TouchEvent, 'TouchingSituation'), " \
    "property(TouchEvent, 'inContact', Object), property(TouchEvent, 'inContact', Surface), " \
    "not(Object==Surface), time_between(GraspStart, TouchStart, TouchEnd), " \
    "actor_pose(Episode, Object, GraspStart, ObjectPose), actor_pose(Episode, Surface, GraspStart, SurfPose)"


@pytest.fixture(scope="module")
def demo(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[object, Path]]:
    from queries.engine import Engine
    from sim.vr.batches import generate_batch

    root = tmp_path_factory.mktemp("demo")
    dirs = generate_batch("LikeReal", root / "logs", limit=12, jobs=2)
    dirs += generate_batch("3Var", root / "logs", limit=4, jobs=2)
    dirs += generate_batch("LeftSide", root / "logs", limit=3, jobs=2)
    memory = robot_memory(root, *dirs, kitchens=("robot_similar", "robot_modified"))
    settings = memory.settings
    engine = Engine(memory)
    yield engine, settings.data_dir
    engine.close()


def inside(furniture, pose, margin: float = 0.0) -> bool:
    """The pose's position lies over the furniture's top (its frame, yaw only)."""
    dx, dy = pose[0] - furniture.position[0], pose[1] - furniture.position[1]
    c, s = math.cos(-furniture.yaw), math.sin(-furniture.yaw)
    lx, ly = c * dx - s * dy, s * dx + c * dy
    return abs(lx) <= furniture.size[0] / 2 - margin and abs(ly) <= furniture.size[1] / 2 - margin


def test_verbatim_query_finds_the_sink_in_every_like_real_episode(demo) -> None:
    engine, _ = demo
    rows = engine.query(LIKE_REAL.replace("episode(Episode)", "episode(Episode), episode_tag(Episode, Tag), "
                                          "sub_atom(Tag, 0, _, _, 'LikeReal_')"))
    # the bowl is grasped from the sink counter; the other parties touching it at grasp start
    # are hands. The verbatim query has no lookback, so in an episode whose contact with the
    # counter ended just before the grasp opened only the hand is found.
    kinds = {(r["Tag"], r["Surface"].split("#")[1].split("_")[0]) for r in rows}
    assert {k for _, k in kinds} <= {"SinkArea", "RightHand", "LeftHand"}
    with_sink = {t for t, k in kinds if k == "SinkArea"}
    assert 6 <= len(with_sink) <= 12


def test_like_real_locations_lie_on_the_robot_sink_counter(demo) -> None:
    from sim.vr.kitchens import KITCHENS

    engine, _ = demo
    sink = KITCHENS["robot_similar"].surface("SinkArea")
    for t in ("bowl", "cup", "spoon"):
        cands = motion_parameter(engine, "object_likely_location", t, "robot_similar", batch="LikeReal")
        assert len(cands) == 12, t        # the lookback finds the counter in every episode
        for c in cands:
            assert inside(sink, c.value, margin=0.02), (t, c.value)
            assert sink.top_z < c.value[2] < sink.top_z + 0.12   # lifted a little when the logger was late
    # the modified kitchen's sink counter is elsewhere; the transfer follows it
    sink_m = KITCHENS["robot_modified"].surface("SinkArea")
    cands = motion_parameter(engine, "object_likely_location", "bowl", "robot_modified", batch="3Var")
    assert cands and all(inside(sink_m, c.value) for c in cands)


def test_placements_set_the_table_for_the_person(demo) -> None:
    from sim.vr.kitchens import KITCHENS

    engine, _ = demo
    table = KITCHENS["robot_similar"].surface("DiningTable")
    for batch, sign in (("3Var", -1), ("LeftSide", +1)):
        bowl = motion_parameter(engine, "object_placement_location", "bowl", "robot_similar", batch=batch)[0].value
        spoon = motion_parameter(engine, "object_placement_location", "spoon", "robot_similar", batch=batch)[0].value
        base = motion_parameter(engine, "base_location_for_placing", "bowl", "robot_similar", batch=batch)[0].value
        assert inside(table, bowl) and inside(table, spoon)
        # the person stands where the robot base goes; their left is +90 degrees from their view
        yaw = 2 * math.atan2(base[5], base[6])
        left = (-math.sin(yaw), math.cos(yaw))
        lateral = (spoon[0] - bowl[0]) * left[0] + (spoon[1] - bowl[1]) * left[1]
        assert 0.08 < sign * lateral < 0.25, (batch, lateral)      # right of the bowl, or left for LeftSide
        assert not inside(table, base)


def test_grasps_and_arms_from_the_demonstrations(demo) -> None:
    engine, _ = demo
    bowl = motion_parameter(engine, "grasp", "bowl", "robot_similar", batch="LikeReal")
    assert bowl[0].value == "top" and bowl[0].evidence == {"demonstrations": 12}
    cup = {c.value for c in motion_parameter(engine, "grasp", "cup", "robot_similar", batch="LikeReal")}
    assert cup <= {"handle", "top", "front", "left-side"} and "handle" in cup
    assert motion_parameter(engine, "arm", "bowl", "robot_similar", batch="LikeReal")[0].value == "right"
    assert motion_parameter(engine, "arm", "bowl", "robot_similar", batch="LeftSide")[0].value == "left"


def test_base_locations_are_collision_free_in_the_modified_kitchen(demo) -> None:
    engine, _ = demo
    for p in ("base_location_for_perceiving", "base_location_for_grasping", "base_location_for_placing"):
        for robot in ("pr2", "boxy"):
            cands = motion_parameter(engine, p, "cup", "robot_modified", robot=robot, batch="3Var")
            free = engine.query(
                "kb_params:motion_parameter(" + p + ", cup, [environment(robot_modified), robot(" + robot +
                "), batch('3Var')], [candidate(P, _, _)|_]), kb_params:robot_body(" + robot + ", Props), "
                "member(footprint(L, W), Props), "
                "kb_params:env_map(robot_modified, M), (kb_params:base_pose_free(M, footprint(L, W), P) -> F = yes ; F = no)")
            assert cands and free[0]["F"] == "yes", (p, robot)


def test_plot_placements_writes_a_png(demo, tmp_path: Path) -> None:
    from server.cli import app

    _, data_dir = demo
    out = tmp_path / "spoons.png"
    r = CliRunner().invoke(app, ["--data-dir", str(data_dir), "demo-data", "plot-placements", "--out", str(out)])
    assert r.exit_code == 0, r.output
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    lines = {ln.split(":")[0]: ln for ln in r.output.splitlines() if "placements" in ln}
    assert "3Var: 12 placements" in lines["3Var"] and "to the person's right" in lines["3Var"]
    assert "+0.1" in lines["3Var"] and "-0.1" in lines["LeftSide"]     # median right / left of the bowl
