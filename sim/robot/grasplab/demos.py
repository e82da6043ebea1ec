"""Simulated VR demonstrations of grasps, written as legacy USemLog episodes.

One demonstration: the object rests on the table at a given yaw; the three captures are taken
(t = 0); the operator's hand (:func:`operator_motion`, the free hand of :class:`GraspLab`
following the controller) reaches from its "up" pose, pre-shaping on the way, closes its fingers
to the operator's closure over 0.8 s, squeezes (:func:`squeezed`, the grasp's own depth) for 0.4 s
and lifts the object 0.15 m. Physics runs at 120 Hz; the log is written at 30 Hz.

Episode directory ``<out>/<tag>/`` (the legacy layout of ``sim/vr/batches.py`` plus two
folders the contract adds):

* ``SemanticMap.owl`` (the table, the object, the hand), ``Episodes/EventData_<tag>/EventData_<tag>.owl``
  (``GraspingSomething`` from the start to the end of the closing, ``PickUpSituation`` for the lift,
  both ``objectActedOn`` the object and ``performedBy`` the hand; the grasp carries
  ``knowrob:squeezeDepth``, what finger tracking measures of the squeeze: how far the operator's
  tracked flexion targets go past the closure, 16 radians in ``hand16.json``'s joint order as one
  space-separated ``xsd:string``, the way legacy logs write poses), ``Episodes/RawData_<tag>.json``
  (the hand ``Hand_<id>``: its pose is the palm's, its bones ``palm`` and the 16 finger links;
  the object ``<Class>_<id>``);
* ``PointClouds/<Class>_<id>.ply`` and ``Images/<Class>_<id>_<k>.png`` (k = 0, 1, 2).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from kb.pose import pose_compose, quaternion_from_yaw
from sim.robot.grasplab.camera import png_bytes, write_ply
from sim.robot.grasplab.hand import squeeze_depths, squeezed
from sim.robot.grasplab.operator import comfortable_tool2obj, grasp_of, operator_motion
from sim.robot.grasplab.perception import capture_object
from sim.robot.grasplab.world import OBJECTS, TIME_STEP, GraspLab, settle
from sim.vr.vrlog import Actor, Event, MapEntity, event_data_text, make_id, raw_data_text, semantic_map_text

__all__ = ["Demonstration", "demonstrate", "write_episode", "OBJECT_POSITION", "TASK_CONTEXT", "SQUEEZE_PROPERTY"]

#: Where the object stands on the table (map, metres); the robot's base is at the origin.
OBJECT_POSITION = (0.50, 0.0)
TASK_CONTEXT = "Grasping complex-shaped objects (simulated VR operator)"
_TABLE_SIZE = (1.2, 1.2, 0.05)
#: The grasp event's squeeze depth (``xsd:string`` of 16 radians), written as the legacy logs write poses.
SQUEEZE_PROPERTY = "knowrob:squeezeDepth"


@dataclass
class Demonstration:
    """What one simulated demonstration produced (before it is written)."""

    tag: str
    name: str
    yaw: float
    times: np.ndarray
    palm: np.ndarray
    bones: list[tuple[str, np.ndarray]]
    object_poses: np.ndarray
    points: np.ndarray
    crops: list[np.ndarray]
    close_start: float
    close_end: float
    lift_end: float
    lifted: float
    squeeze: list[float] = field(default_factory=list)
    summary: dict[str, Any] = field(default_factory=dict)


def _finger_targets(grasp_pre: np.ndarray, closure: np.ndarray, open_: np.ndarray, t: float,
                    reach: float, closing: float, squeeze: np.ndarray) -> np.ndarray:
    """Open → pre-shape over the first 60 % of the reach, pre-shape → closure while closing, then the squeeze."""
    if t <= reach:
        return open_ + min(1.0, t / (0.6 * reach)) * (grasp_pre - open_)
    if t > reach + closing:
        return squeeze
    return grasp_pre + min(1.0, (t - reach) / closing) * (closure - grasp_pre)


def demonstrate(name: str, yaw: float, seed: int, tag: str) -> Demonstration:
    """Simulate one demonstration of object ``name`` standing at ``yaw`` (rad about +z)."""
    rng = np.random.default_rng(seed)
    grasp = grasp_of(name)
    with GraspLab(robot=False) as lab:
        body = lab.add_object(name, [*OBJECT_POSITION, 0.002, *quaternion_from_yaw(yaw).tolist()])
        obj0 = settle(lab, body)
        lab.time = 0.0
        cap = capture_object(lab, body, with_arm=False)
        motion = operator_motion(pose_compose(obj0, comfortable_tool2obj(grasp, obj0)), rng)
        lab.place_free_hand(motion.tool[0])
        lab.set_fingers(lab.hand.open, reset=True)
        pre, clo, opn = (np.asarray(v, float) for v in (grasp.preshape, grasp.closure, lab.hand.open))
        # SIMULATED finger tracking: the tracked flexion targets go ``depths`` past the closure, the
        # simulated fingers stop where the object and the motors' torque stop them.
        depths = squeeze_depths(lab.hand, grasp.squeeze)
        squeeze = np.asarray(squeezed(lab.hand, grasp.closure, depths), float)
        per_tick = int(round((motion.times[1] - motion.times[0]) / TIME_STEP))
        palms, bones, objs, angles = [], [], [], []
        for i, t in enumerate(motion.times):
            if i:
                lab.move_free_hand(motion.tool[i])
                lab.set_fingers(_finger_targets(pre, clo, opn, float(t), motion.close_start,
                                                motion.close_end - motion.close_start, squeeze).tolist())
                lab.step(per_tick)
            bp = lab.bone_poses()
            palms.append(bp[0][1])
            bones.append([b for _, b in bp])
            objs.append(lab.object_pose(body))
            angles.append(lab.finger_angles())
        lifted = float(objs[-1][2] - obj0[2])
    names = [lab.hand.palm, *lab.hand.links]
    arr = np.asarray(bones)
    return Demonstration(tag, name, yaw, motion.times, np.asarray(palms),
                         [(n, arr[:, k]) for k, n in enumerate(names)], np.asarray(objs), cap.points, cap.crops,
                         motion.close_start, motion.close_end, motion.lift_end, lifted, depths,
                         {"seed": seed, "object": name, "yaw": yaw, "lifted_m": round(lifted, 4),
                          "closure": np.round(angles[int(np.searchsorted(motion.times, motion.close_end))], 3).tolist()})


def _squeeze_text(depths: list[float]) -> str:
    """The squeeze depths as :data:`SQUEEZE_PROPERTY`'s text: radians, space-separated, trailing zeros dropped."""
    return " ".join(f"{v:.4f}".rstrip("0").rstrip(".") if v else "0" for v in depths)


def write_episode(demo: Demonstration, out_dir: Path) -> Path:
    """Write ``demo`` as a legacy USemLog episode directory ``<out_dir>/<tag>``; returns it."""
    tag = demo.tag
    cls = str(OBJECTS[demo.name]["class"])
    obj = f"{cls}_{make_id(tag, 'object')}"
    hand = f"Hand_{make_id(tag, 'hand')}"
    table = f"Table_{make_id(tag, 'table')}"
    root = Path(out_dir) / tag
    (root / "Episodes" / f"EventData_{tag}").mkdir(parents=True, exist_ok=True)
    squeeze = ((SQUEEZE_PROPERTY, _squeeze_text(demo.squeeze)),) if demo.squeeze else ()
    events = [Event(f"GraspingSomething_{make_id(tag, 'grasp')}", "knowrob:GraspingSomething", "Grasp",
                    demo.close_start, demo.close_end, (("knowrob:objectActedOn", obj), ("knowrob:performedBy", hand)),
                    squeeze),
              Event(f"PickUpSituation_{make_id(tag, 'lift')}", "knowrob:PickUpSituation", "PickUp",
                    demo.close_end, demo.lift_end, (("knowrob:objectActedOn", obj), ("knowrob:performedBy", hand)))]
    (root / "Episodes" / f"EventData_{tag}" / f"EventData_{tag}.owl").write_text(
        event_data_text(tag, events, [(obj, cls), (hand, "Hand")], float(demo.times[-1]), TASK_CONTEXT,
                        f"ShapeGrasps_{tag}"), encoding="utf-8")
    actors = [Actor(hand, demo.palm, demo.bones), Actor(obj, demo.object_poses),
              Actor(table, np.array([[0.45, 0.0, -0.025, 0.0, 0.0, 0.0, 1.0]]), static=True)]
    # Every tick is written (threshold 0): the fingers move while the hand stands still.
    (root / "Episodes" / f"RawData_{tag}.json").write_text(raw_data_text(demo.times, actors, threshold=0.0),
                                                          encoding="utf-8")
    size = tuple(float(v) for v in OBJECTS[demo.name]["size"])
    entities = [MapEntity(table, "Table", (0.45, 0.0, -0.025, 0.0, 0.0, 0.0, 1.0), _TABLE_SIZE, False),
                MapEntity(obj, cls, tuple(float(v) for v in demo.object_poses[0]), (size[0], size[1], size[2]), True),
                MapEntity(hand, "Hand", tuple(float(v) for v in demo.palm[0]), (0.03, 0.095, 0.23), True, skeletal=True)]
    (root / "SemanticMap.owl").write_text(semantic_map_text(entities, make_id(tag, "map")), encoding="utf-8")
    write_ply(root / "PointClouds" / f"{obj}.ply", demo.points)
    (root / "Images").mkdir(exist_ok=True)
    for k, crop in enumerate(demo.crops):
        (root / "Images" / f"{obj}_{k}.png").write_bytes(png_bytes(crop))
    return root
