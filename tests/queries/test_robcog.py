"""knowrob_robcog-style queries (queries/robcog.pl) and Allen relations (queries/allen.pl) on the real logs.

The session engine holds u_0, u_1 (tests/data/robcog-2016) and RvYS (tests/data/robcog-rvys,
head and tail excerpts of its raw pose log). Queries run sandboxed, as the console sends them.
Expected values are read off the log files by hand; each comment names the OWL element or
the JSON tick a number comes from.
"""
from __future__ import annotations

import math
from typing import Any

import pytest

from kb.errors import QueryRejected

pytestmark = pytest.mark.prolog

KR = "http://knowrob.org/kb/knowrob.owl#"
LOG = "http://knowrob.org/kb/unreal_log.owl#"
OWL_NI = "http://www.w3.org/2002/07/owl#NamedIndividual"
TOL = 1e-6

# RawData_RvYS.head.json, actor RightHand_uNGy: pos x, y, z and rot x, y, z, w of the ticks
# at "timestamp" 0.0, 0.022319085896015167, 0.04912496730685234 and 0.08008821308612823.
HAND_T0 = [-2.7699999809265137, -1.709999918937683, 0.9699999690055847,
           -0.6830095052719116, 0.18301047384738922, -0.6830130815505981, 0.18302497267723083]
HAND_T1 = [-2.770000457763672, -0.8199999928474426, 0.029999999329447746,
           -0.6123676896095276, -0.35355421900749207, -0.35354331135749817, 0.6123824119567871]
HAND_T2 = [-2.629758596420288, -2.547254800796509, 1.6800665855407715,
           -0.48293018341064453, -0.5037466287612915, -0.19832609593868256, 0.6882473826408386]
HAND_T3 = [-2.698429822921753, -2.082164764404297, 1.1822614669799805,
           -0.2936437726020813, -0.6104985475540161, -0.004258871078491211, 0.735558807849884]
# The last head tick ("timestamp" 0.11328042298555374) and the tail's only tick (5.7426533699035645).
HAND_T5 = [-2.714428424835205, -2.251359462738037, 1.2979191541671753,
           -0.10222077369689941, -0.6187275052070618, 0.23653632402420044, 0.7421440482139587]
HAND_TAIL = [-2.927236795425415, -1.4468293190002441, 1.0626922845840454,
             -0.3386518359184265, -0.5178320407867432, -0.09728871285915375, 0.7795510292053223]


def one(engine: Any, query: str) -> dict[str, Any]:
    rows = engine.query(query, sandboxed=True)
    assert len(rows) == 1, rows
    return rows[0]


def close(a: list[float], b: list[float]) -> bool:
    return len(a) == len(b) and all(abs(x - y) < TOL for x, y in zip(a, b))


# -- symbolic ------------------------------------------------------------------------------------

def test_ep_inst_and_tags(engine: Any) -> None:
    # One UnrealExperiment individual per file: UnrealExperiment_xRyo (u_0_EventData.owl),
    # its knowrob:experiment "u_0"; u_1 likewise; UnrealExperiment_RvYS with "RvYS".
    rows = engine.query("ep_inst(Ep), ep_tag(Ep, Tag)", sandboxed=True)
    assert sorted(r["Tag"] for r in rows) == ["RvYS", "u_0", "u_1"]
    assert one(engine, "ep_tag(Ep, u_0)")["Ep"] == LOG + "UnrealExperiment_xRyo"


def test_u_occurs_returns_timepoint_iris(engine: Any) -> None:
    # u_0_EventData.owl, GraspingSomething_n58J: startTime timepoint_40.054924, endTime timepoint_53.80619.
    r = one(engine, f"ep_tag(Ep, u_0), u_occurs(Ep, '{LOG}GraspingSomething_n58J', S, E)")
    assert (r["S"], r["E"]) == (LOG + "timepoint_40.054924", LOG + "timepoint_53.80619")


def test_u_occurs_5_direct_types_only(engine: Any) -> None:
    # u_0 has four GraspingSomething individuals (_n58J, _aK7Z, _1nqV, _eFbW), each also an
    # owl:NamedIndividual; no event is typed with a superclass such as knowrob:Event.
    rows = engine.query("ep_tag(Ep, u_0), u_occurs(Ep, Ev, 'GraspingSomething', _, _)", sandboxed=True)
    assert sorted(r["Ev"] for r in rows) == sorted(
        LOG + n for n in ("GraspingSomething_n58J", "GraspingSomething_aK7Z",
                          "GraspingSomething_1nqV", "GraspingSomething_eFbW"))
    assert engine.query("ep_tag(Ep, u_0), u_occurs(Ep, _, 'Event', _, _)", sandboxed=True) == []
    types = engine.query(f"event_type('{LOG}GraspingSomething_n58J', T)", sandboxed=True)
    assert sorted(r["T"] for r in types) == sorted([KR + "GraspingSomething", OWL_NI])


def test_acted_on_and_contacts(engine: Any) -> None:
    # GraspingSomething_1nqV acts on MondaminBottle_32sydn, typed knowrob:Bottle.
    r = one(engine, f"acted_on('{LOG}GraspingSomething_1nqV', T), u_acted_on('{LOG}GraspingSomething_1nqV', N)")
    assert (r["T"], r["N"]) == (KR + "Bottle", "MondaminBottle_32sydn")
    # TouchingSituation_KU7O: knowrob_sim:inContact Island_4e7Es and MondaminBottle_32sydn (the 2016
    # spelling, which knowrob_robcog itself misses); obj_type of the island gives its class.
    island = one(engine, f"obj_type('{LOG}Island_4e7Es', T)")["T"]
    rows = engine.query(f"in_contact('{LOG}TouchingSituation_KU7O', A, B)", sandboxed=True)
    assert sorted((r["A"], r["B"]) for r in rows) == sorted([(island, KR + "Bottle"), (KR + "Bottle", island)])
    # The 2016 logs name no hand.
    assert engine.query(f"performed_by('{LOG}GraspingSomething_1nqV', H)", sandboxed=True) == []


# -- poses (RvYS) --------------------------------------------------------------------------------

def test_actor_pose_iri_is_rounded_to_ms(engine: Any) -> None:
    # TouchingSituation_NxHx (EventData_RvYS.owl) starts at timepoint_0.049125. knowrob_robcog reads
    # it as 0.049 s: before the tick at 0.04912496730685234, so the pose of the tick at 0.0223...;
    # the memory's actor_pose/4 reads 0.049125 s and gets that later tick.
    q = (f"ep_tag(Ep, 'RvYS'), u_occurs(Ep, '{LOG}TouchingSituation_NxHx', S, _), "
         "robcog:actor_pose(Ep, 'RightHand_uNGy', S, P), actor_pose(Ep, 'RightHand_uNGy', S, Q)")
    r = one(engine, q)
    assert r["S"] == LOG + "timepoint_0.049125"
    assert close(r["P"], HAND_T1)
    assert close(r["Q"], HAND_T2)


def test_actor_pose_at_episode_end(engine: Any) -> None:
    # The episode ends at timepoint_5.742653 (UnrealExperiment_RvYS endTime); rounded to 5.743 it
    # is after the tail tick at 5.7426533699035645; read exactly it is before it (the memory then
    # has the last head tick, 0.11328...).
    tp = LOG + "timepoint_5.742653"
    r = one(engine, f"robcog:actor_pose('RvYS', 'RightHand_uNGy', '{tp}', P), "
                    f"actor_pose('RvYS', 'RightHand_uNGy', '{tp}', Q)")
    assert close(r["P"], HAND_TAIL)
    assert close(r["Q"], HAND_T5)


def test_actor_pose_number_and_before_first(engine: Any) -> None:
    r = one(engine, "robcog:actor_pose('RvYS', 'RightHand_uNGy', 0.03, P)")
    assert close(r["P"], HAND_T1)
    # No sample before 0.0 (the first tick): knowrob_robcog's empty list.
    assert one(engine, "robcog:actor_pose('RvYS', 'RightHand_uNGy', -1.0, P)")["P"] == []


def test_actor_traj_decimated(engine: Any) -> None:
    # Ticks in [0, 0.1]: 0.0, 0.02232, 0.04912, 0.08009, 0.09187. DT 0.03 counted from 0: 0.0 and 0.02232
    # are not more than 0.03 after 0; 0.04912 is; 0.08009 is 0.031 after it; 0.09187 only 0.012 after that.
    traj = one(engine, "actor_traj('RvYS', 'RightHand_uNGy', 0.0, 0.1, 0.03, T)")["T"]
    assert len(traj) == 2 and close(traj[0], HAND_T2) and close(traj[1], HAND_T3)
    # No tick in [1, 2] (the excerpts skip it): the latest pose before 1.0, the tick at 0.11328.
    traj = one(engine, "actor_traj('RvYS', 'RightHand_uNGy', 1.0, 2.0, 0.03, T)")["T"]
    assert len(traj) == 1 and close(traj[0], HAND_T5)


def test_traveled_distance(engine: Any) -> None:
    # Over the two kept samples above: one step from HAND_T2 to HAND_T3.
    r = one(engine, "actor_traveled_distance('RvYS', 'RightHand_uNGy', 0.0, 0.1, 0.03, D), "
                    "actor_traveled_distance_xy('RvYS', 'RightHand_uNGy', 0.0, 0.1, 0.03, Dxy)")
    assert abs(r["D"] - math.dist(HAND_T2[:3], HAND_T3[:3])) < TOL
    assert abs(r["Dxy"] - math.dist(HAND_T2[:2], HAND_T3[:2])) < TOL


def test_bones(engine: Any) -> None:
    # The 17 bones of RightHand_uNGy in the head's ticks, sorted.
    names = one(engine, "bones_names('RvYS', 'RightHand_uNGy', B)")["B"]
    assert names == ["armature_r", "index_01_r", "index_02_r", "index_03_r", "middle_01_r", "middle_02_r",
                     "middle_03_r", "palm_r", "pinky_01_r", "pinky_02_r", "pinky_03_r", "ring_01_r",
                     "ring_02_r", "ring_03_r", "thumb_01_r", "thumb_02_r", "thumb_03_r"]
    # palm_r at the tick 0.022319085896015167: pos and rot (x, y, z, w) of that bone entry.
    palm = [-2.7737035751342773, -0.8177183270454407, 0.032141514122486115,
            -0.15892578661441803, -0.20688854157924652, -0.6783743500709534, -0.6868389844894409]
    r = one(engine, "robcog:bone_pose('RvYS', 'RightHand_uNGy', palm_r, 0.03, P), "
                    "bone_traj('RvYS', 'RightHand_uNGy', palm_r, 0.02, 0.03, 0.0, T)")
    assert close(r["P"], palm)
    assert len(r["T"]) == 1 and close(r["T"][0], palm)


# -- Allen relations on the real events --------------------------------------------------------

def test_allen_on_real_events(engine: Any) -> None:
    # u_0: GraspingSomething_aK7Z 19.470436..55.527302 contains GraspingSomething_n58J 40.054924..53.80619,
    # which is before GraspingSomething_1nqV 62.336189..72.763374.
    g = {n: f"'{LOG}GraspingSomething_{n}'" for n in ("aK7Z", "n58J", "1nqV")}
    assert engine.query(f"contains({g['aK7Z']}, {g['n58J']}), during({g['n58J']}, {g['aK7Z']}), "
                        f"before({g['n58J']}, {g['1nqV']})", sandboxed=True) == [{}]
    assert engine.query(f"{g['n58J']} during [40, 54]", sandboxed=True) == [{}]
    assert engine.query(f"overlaps({g['n58J']}, {g['aK7Z']})", sandboxed=True) == []


def test_allen_enumerates_u_0_grasps_within(engine: Any) -> None:
    # The four u_0 grasps: _n58J (40.05..53.81), _eFbW (57.40..72.82) and _1nqV (62.34..72.76) lie
    # inside [40, 73]; _aK7Z (19.47..55.53) begins before it.
    rows = engine.query("ep_tag(Ep, u_0), u_occurs(Ep, Ev, 'GraspingSomething', _, _), Ev during [40, 73]",
                        sandboxed=True)
    assert sorted(r["Ev"] for r in rows) == [LOG + "GraspingSomething_1nqV", LOG + "GraspingSomething_eFbW",
                                             LOG + "GraspingSomething_n58J"]


# -- sandbox -------------------------------------------------------------------------------------

def test_sandbox_keeps_the_memory_actor_pose(engine: Any) -> None:
    # Unqualified actor_pose/4 is kb's: it fails before the first sample instead of returning [].
    assert engine.query("actor_pose('RvYS', 'RightHand_uNGy', -1.0, P)", sandboxed=True) == []


def test_sandbox_denies_loading_robcog(engine: Any) -> None:
    # Queries load no code; the predicates are there already.
    with pytest.raises(QueryRejected):
        engine.query("use_module(library(robcog))", sandboxed=True)


def test_predicate_table_lists_robcog_and_allen(engine: Any) -> None:
    rows = engine.raw("kb:kb_predicate(N/Ar, _, _), format(atom(A), '~w/~w', [N, Ar])")
    names = {str(r["A"]) for r in rows}
    assert {"u_occurs/5", "actor_traj/6", "robcog:actor_pose/4", "bones_names/3", "during/2", "met_by/2"} <= names
