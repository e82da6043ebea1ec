"""The seven motion parameters on the hand-made kitchen of ``handmade_kitchen.py``.

Every expected value below is computed by hand from the fixture's numbers; the
comments show the arithmetic.
"""
from __future__ import annotations

import math
from typing import Iterator

import pytest

from kb.errors import QueryError
from queries.params import Candidate, motion_parameter, parameter_goal
from tests.queries.handmade_kitchen import robot_kitchen, vr_episode

pytestmark = pytest.mark.prolog

S45 = math.sin(math.pi / 4)
YAW90 = [0.0, 0.0, S45, S45]
IDENTITY = [0.0, 0.0, 0.0, 1.0]


@pytest.fixture(scope="module")
def kitchen_engine(tmp_path_factory: pytest.TempPathFactory) -> Iterator[object]:
    from kb.memory import Memory
    from kb.settings import Settings
    from queries.engine import Engine

    m = Memory(Settings(data_dir=tmp_path_factory.mktemp("params") / "kb-data", _env_file=None))
    m.ingest(vr_episode())
    m.ingest(robot_kitchen())
    e = Engine(m)
    yield e
    e.close()


def one(engine, parameter: str, object_type: str, **options) -> Candidate:
    (c,) = motion_parameter(engine, parameter, object_type, "rk", **options)
    return c


def close(a, b, tol: float = 1e-5) -> bool:
    return len(a) == len(b) and all(abs(x - y) <= tol for x, y in zip(a, b))


def test_environments_are_maps_and_not_episodes(kitchen_engine) -> None:
    envs = {r["E"] for r in kitchen_engine.query("environment(E)")}
    assert envs == {"http://knowrob.org/kb/u_map.owl#SemanticEnvironmentMap_hv1",
                    "http://knowrob.org/kb/u_map.owl#SemanticEnvironmentMap_rk"}
    assert [r["T"] for r in kitchen_engine.query("episode(E), episode_tag(E, T)")] == ["hv1"]
    rows = kitchen_engine.query("environment_object(rk, O, C, P)")
    assert sorted(r["O"].rsplit("#")[1] for r in rows) == ["DiningTable_r", "Floor_r", "SinkArea_r"]


def test_likely_location_reanchored_with_scaling(kitchen_engine) -> None:
    # bowl in the VR sink frame: (0.1, 0.3, 0.485); the robot sink is 2x as wide (y: 0.3 -> 0.6),
    # as deep (x stays 0.1), 2 cm higher (z: 0.485 - 0.45 + 0.46 = 0.495), turned by 90 degrees:
    # (-1.0, 0.5, 0.46) + R90 (0.1, 0.6, 0.495) = (-1.6, 0.6, 0.955), yaw 90.
    c = one(kitchen_engine, "object_likely_location", "bowl")
    assert close(c.value, [-1.6, 0.6, 0.955, *YAW90]) and c.score == 1.0 and c.evidence == "hv1"
    # spoon (0.2, -0.2, 0.46) -> (0.2, -0.4, 0.47) -> (-1.0 + 0.4, 0.5 + 0.2, 0.93)
    assert close(one(kitchen_engine, "object_likely_location", "spoon").value, [-0.6, 0.7, 0.93, *YAW90])


def test_lookback_tolerance_decides_the_supporting_surface(kitchen_engine) -> None:
    # The bowl's contact with the sink ended at 1.95 s, 0.05 s before the grasp (2.0 s).
    assert motion_parameter(kitchen_engine, "object_likely_location", "bowl", "rk", lookback=0.04) == []
    assert len(motion_parameter(kitchen_engine, "object_likely_location", "bowl", "rk", lookback=0.05)) == 1
    with pytest.raises(ValueError, match="lookback"):
        parameter_goal("object_likely_location", "bowl", "rk", lookback=-1.0)


def test_subclasses_are_included(kitchen_engine) -> None:
    # Tableware covers the bowl and the spoon: two candidates.
    cs = motion_parameter(kitchen_engine, "object_likely_location", "Tableware", "rk")
    assert sorted(round(c.value[0], 5) for c in cs) == [-1.6, -0.6]


def test_base_for_perceiving_is_the_projected_head_moved_back(kitchen_engine) -> None:
    # head (1.3, 0.3, 1.7) in the sink frame (-0.7, 0.3, 1.25): 0.4 m in front of the edge,
    # which is kept (-0.7), y scales to 0.6; on the robot sink (-1.6, -0.2, 1.72) looking
    # along R90 (+x) = +y; moved back by pr2's 0.20 m: (-1.6, -0.4, 0), yaw 90; boxy 0.30 m.
    assert close(one(kitchen_engine, "base_location_for_perceiving", "bowl").value, [-1.6, -0.4, 0.0, *YAW90])
    assert close(one(kitchen_engine, "base_location_for_perceiving", "bowl", robot="boxy").value,
                 [-1.6, -0.5, 0.0, *YAW90])


def test_base_for_grasping_relative_to_the_given_object_pose(kitchen_engine) -> None:
    # The head is (-0.8, 0, 0.765) from the bowl in the sink's axes; on the robot's sink (axes
    # turned by 90 degrees) that is (0, -0.8) from the object: bowl at (-1.0, 0.55) -> head
    # (-1.0, -0.25), base (-1.0, -0.45): 1.0 m from the bowl, farther than the PR2's grasp_distance
    # window (0.64-0.70), so it moves along that line to 0.70 m: (-1.0, -0.15), facing the bowl.
    c = one(kitchen_engine, "base_location_for_grasping", "bowl", object_pose=[-1.0, 0.55, 0.955, *IDENTITY])
    assert close(c.value, [-1.0, -0.15, 0.0, *YAW90])
    # Without a pose: around the re-anchored likely location (-1.6, 0.6), i.e. as for perceiving
    # (-1.6, -0.4), then 0.70 m from it.
    assert close(one(kitchen_engine, "base_location_for_grasping", "bowl").value, [-1.6, -0.1, 0.0, *YAW90])


def test_grasp_side_and_arm(kitchen_engine) -> None:
    # wrist 0.095 m above the bowl -> top; 0.1 m on the spoon's -x side (0.02 up) -> front
    assert one(kitchen_engine, "grasp", "bowl") == Candidate(1, "top", 1.0, {"demonstrations": 1})
    assert one(kitchen_engine, "grasp", "spoon").value == "front"
    assert one(kitchen_engine, "arm", "bowl") == Candidate(1, "right", 1.0, {"demonstrations": 1})


def test_face_names_follow_the_object_frame(kitchen_engine) -> None:
    rows = kitchen_engine.query(
        "findall(F, (member(V, [[0,0,1],[0,0,-1],[-1,0.2,0],[1,0,0.3],[0,1,0],[0.1,-1,0.5]]), "
        "kb_transform:face_of_vector(V, F)), F0)", limit=1)
    assert rows[0]["F0"] == ["top", "bottom", "front", "back", "left-side", "right-side"]


def test_bowl_placement_relative_to_the_table_side(kitchen_engine) -> None:
    # The person stood at the VR table's -x side; the bowl 0.22 m in from that edge, 0.05 m to
    # the left, 0.035 m above the top. The robot table's -x side is free, its edge 1.6 m long
    # instead of 1.2 (0.05 -> 0.0667): (0.5 + 0.22, -1.5 + 0.0667, 0.72 + 0.035).
    c = one(kitchen_engine, "object_placement_location", "bowl")
    assert close(c.value, [0.72, -1.5 + 0.05 * 0.8 / 0.6, 0.755, *IDENTITY])


def test_spoon_right_of_the_bowl(kitchen_engine) -> None:
    # The spoon lay 0.15 m to the person's right of the bowl and 0.02 m further in, 0.025 m lower.
    c = one(kitchen_engine, "object_placement_location", "spoon")
    assert close(c.value, [0.74, -1.5 + 0.05 * 0.8 / 0.6 - 0.15, 0.73, *IDENTITY])
    # With the bowl put at the table's +y side instead, "right" turns with the person:
    # side frame yaw -90, so (0.02, -0.15) -> (-0.15, -0.02): (0.85, -1.02). The robot still stands
    # at the query's side (-x, edge x = 0.5), and 0.35 m in is beyond the PR2's reach over an
    # edge (0.70 - 0.33 - 0.03 = 0.34 m), so the spoon comes 1 cm towards that edge: x = 0.84.
    c = one(kitchen_engine, "object_placement_location", "spoon", reference_pose=[1.0, -1.0, 0.755, *IDENTITY])
    assert close(c.value, [0.84, -1.02, 0.73, 0.0, 0.0, -S45, S45])


def test_base_for_placing_from_the_head_at_release(kitchen_engine) -> None:
    # head (-0.75, 2.1, 1.7) in the VR side frame (-0.35, 0.1, 0.95) -> robot side frame at
    # (0.5, -1.5, 0.72): (0.15, -1.4), back by 0.2 along +x: (-0.05, -1.4). That is
    # D = hypot(0.77, 0.0333) = 0.7707 m from the placement T = (0.72, -1.4333), beyond the
    # PR2's grasp_distance (0.64-0.70): moved to T + (B - T) * 0.70 / D = (0.02066, -1.40306),
    # facing T: yaw atan2(-0.03027, 0.69934) = -0.04326 rad.
    yaw = math.atan2(-1.4333333 + 1.4030588, 0.72 - 0.0206550)
    assert close(one(kitchen_engine, "base_location_for_placing", "bowl").value,
                 [0.0206550, -1.4030588, 0.0, 0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)])
    c = one(kitchen_engine, "base_location_for_placing", "bowl", target_pose=[0.8, -1.2, 0.755, *IDENTITY])
    # head 0.57 m before and 0.05 m left of the bowl -> (0.23, -1.15) -> base (0.03, -1.15),
    # D = hypot(0.77, 0.05) = 0.77162 -> (0.8 - 0.77 * 0.9072, -1.2 + 0.05 * 0.9072).
    k = 0.70 / math.hypot(0.77, 0.05)
    x, y = 0.8 - 0.77 * k, -1.2 + 0.05 * k
    yaw = math.atan2(-1.2 - y, 0.8 - x)
    assert close(c.value, [x, y, 0.0, 0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)])


def test_heuristics_sample_surfaces_and_reach_rings(kitchen_engine) -> None:
    locs = motion_parameter(kitchen_engine, "object_likely_location", "bowl", "rk", source="heuristics", samples=8)
    assert len(locs) == 8 and all(c.evidence == "heuristic" and c.score == 1 / 8 for c in locs)
    for c in locs:   # on the sink (top 0.92) or the table (top 0.72), 0.035 above it
        assert round(c.value[2], 6) in (0.955, 0.755)
    again = motion_parameter(kitchen_engine, "object_likely_location", "bowl", "rk", source="heuristics", samples=8)
    other = motion_parameter(kitchen_engine, "object_likely_location", "bowl", "rk", source="heuristics", samples=8, seed=1)
    assert again == locs and other != locs
    target = [-1.0, 0.55, 0.955, *IDENTITY]
    bases = motion_parameter(kitchen_engine, "base_location_for_grasping", "bowl", "rk", source="heuristics",
                             object_pose=target, fit="none")   # the literature's: the ring, facing the target
    assert len(bases) == 10
    for c in bases:
        x, y, z = c.value[:3]
        assert 0.45 <= math.hypot(x - target[0], y - target[1]) <= 0.85 and z == 0.0
        yaw = 2 * math.atan2(c.value[5], c.value[6])   # facing the target
        assert abs(math.remainder(yaw - math.atan2(target[1] - y, target[0] - x), 2 * math.pi)) < 1e-6
    fitted = motion_parameter(kitchen_engine, "base_location_for_grasping", "bowl", "rk", source="heuristics",
                              object_pose=target)   # the robot fit: the PR2's window 0.64..0.70 m, or aside by 0.1/0.2 m
    assert len(fitted) == 10
    assert all(0.64 - 1e-9 <= math.hypot(c.value[0] - target[0], c.value[1] - target[1]) <= math.hypot(0.70, 0.2)
               for c in fitted)
    grasps = motion_parameter(kitchen_engine, "grasp", "bowl", "rk", source="heuristics")
    assert sorted(c.value for c in grasps) == sorted(["top", "front", "left-side", "right-side"])
    assert [c.value for c in grasps] != sorted(c.value for c in grasps)      # shuffled, not listed
    assert sorted(c.value for c in motion_parameter(kitchen_engine, "arm", "bowl", "rk", source="heuristics")) == [
        "left", "right"]


def test_base_candidates_off_the_furniture(kitchen_engine) -> None:
    # A heuristic base never overlaps the sink, the table or leaves the room (8 x 8 around 0).
    rows = kitchen_engine.query(
        "kb_params:motion_parameter(base_location_for_perceiving, bowl, [environment(rk), source(heuristics), "
        "samples(30)], Cs), member(candidate(P, _, _), Cs), \\+ kb_params:base_pose_free(rk_map, footprint(0.66, 0.66), P)"
        .replace("rk_map", "'http://knowrob.org/kb/u_map.owl#SemanticEnvironmentMap_rk'"))
    assert rows == []


def test_errors_name_what_is_wrong(kitchen_engine) -> None:
    with pytest.raises(QueryError, match="environment"):
        motion_parameter(kitchen_engine, "grasp", "bowl", "no_such_kitchen")
    with pytest.raises(QueryError, match="robot"):
        motion_parameter(kitchen_engine, "base_location_for_placing", "bowl", "rk", robot="hal9000")
    with pytest.raises(QueryError, match="model"):
        motion_parameter(kitchen_engine, "grasp", "bowl", "rk", source="learned")
    with pytest.raises(ValueError, match="7 finite numbers"):
        parameter_goal("grasp", "bowl", "rk", object_pose=[1, 2, 3])
    with pytest.raises(ValueError, match="parameter"):
        parameter_goal("teleport", "bowl", "rk")


def test_plan_level_names_use_the_default_context(kitchen_engine) -> None:
    q = kitchen_engine.query
    assert close(q("object_likely_location(bowl, P)")[0]["P"], [-1.6, 0.6, 0.955, *YAW90])
    assert [r["G"] for r in q("grasp_pose(bowl, G)")] == ["top"]
    assert [r["A"] for r in q("arm_to_use(A)")] == ["right"]
    assert close(q("placing_location(bowl, P)")[0]["P"], [0.72, -1.5 + 0.05 * 0.8 / 0.6, 0.755, *IDENTITY])
    assert q("gripper_opening(spoon, M)")[0]["M"] == pytest.approx(0.055)
    assert q("gripper_opening(bowl, M)")[0]["M"] == pytest.approx(0.10)
    assert q("grasping_force(cup, F)")[0]["F"] == 40
    # top grasp of a bowl (height 0.07): 10 cm above the rim, at the rim 2 cm below the top, lifted
    t = q("picking_trajectory(bowl, right, top, [0,0,1,0,0,0,1], T)")[0]["T"]
    top = [0.0, S45, 0.0, S45]
    assert close(t[0], [0, 0, 1.115, *top]) and close(t[1], [0, 0, 1.015, *top]) and close(t[2], [0, 0, 1.115, *top])
    t = q("placing_trajectory(cup, left, handle, [1,0,0.8,0,0,0,1], T)")[0]["T"]
    # the handle is on the cup's -y face (width 0.115 with the handle): gripper at
    # y = -(0.0575 - 0.02), approaching along +y; retreat 0.1 further out
    assert close(t[1], [1, -0.0375, 0.8, 0, 0, S45, S45]) and close(t[2], [1, -0.1375, 0.8, 0, 0, S45, S45])
    with pytest.raises(QueryError, match="grasp"):
        q("picking_trajectory(spoon, right, handle, [0,0,1,0,0,0,1], T)")
    rows = q("location_grounding([a, location, [on, [an, object, [type, dining_table]]], "
             "[for, [an, object, [type, spoon]]]], P)")
    assert close(rows[0]["P"], [0.74, -1.5 + 0.05 * 0.8 / 0.6 - 0.15, 0.73, *IDENTITY])
    rows = q("location_grounding([a, location, [visible_for, boxy], [object, [an, object, [type, bowl]]]], P)")
    assert close(rows[0]["P"], [-1.6, -0.5, 0.0, *YAW90])


def test_action_grounding(kitchen_engine) -> None:
    rows = kitchen_engine.query(
        "action_grounding([an, action, [type, searching], [object, [an, object, [type, bowl]]]], Ps)")
    (params,) = [r["Ps"] for r in rows]
    assert [p[0] for p in params] == ["object_likely_location", "base_location_for_perceiving"]
    assert close(params[0][1][0]["args"][0], [-1.6, 0.6, 0.955, *YAW90])
    rows = kitchen_engine.query(
        "action_grounding([an, action, [type, transporting], [object, [an, object, [type, bowl]]], "
        "[robot, boxy], [source, heuristics]], Ps)")
    assert [p[0] for p in rows[0]["Ps"]] == ["object_likely_location", "base_location_for_perceiving",
                                              "base_location_for_grasping", "grasp", "arm",
                                              "object_placement_location", "base_location_for_placing"]
    assert all(c["args"][2] == "heuristic" for p in rows[0]["Ps"] for c in p[1])
    with pytest.raises(QueryError, match="action_designator"):
        kitchen_engine.query("action_grounding([an, action, [type, juggling]], Ps)")


def test_parameters_are_allowed_in_the_sandbox(kitchen_engine) -> None:
    rows = kitchen_engine.query("grasp(bowl, rk, Cs)", sandboxed=True)
    assert rows[0]["Cs"][0]["args"][0] == "top"


def test_object_knowledge_matches_the_simulated_objects(kitchen_engine) -> None:
    from sim.vr.objects import OBJECTS

    rows = kitchen_engine.query("kb_params:object_model(C, S, Gs, _)")
    assert {r["C"]: r["S"] for r in rows} == {c: list(m.size) for c, m in OBJECTS.items()}
    for r in rows:   # the robot knows every grasp the people used
        assert set(OBJECTS[r["C"]].grasps) <= set(r["Gs"])
