"""One teleoperated grasp as a legacy USemLog episode: SemanticMap, EventData and RawData files.

The writers are the VR demonstrator's (:mod:`sim.vr.vrlog`), so the memory reads these
episodes like any 2017-19 VR log (generation ``"2017"``):

* the humanoid is one skeletal actor ``Humanoid_<id>`` whose pose is its pelvis and whose
  bones are its 20 moving parts (``head``, ``neck``, ``shoulder_l`` … ``pinky_r``, the link
  frames in world coordinates); it is written whenever any bone moved more than 0.5 cm;
* the box is the dynamic actor ``Box_<id>``, the desk the static ``Desk_<id>``;
* events: ``knowrob_u:TouchingSituation`` box-desk until the box leaves the desk,
  ``knowrob:GraspingSomething`` from the trigger pull to the end (``objectActedOn`` the box,
  ``performedBy`` the humanoid) and ``knowrob:PickUpSituation`` from the lift-off;
* the experiment's ``taskContext`` says what was demonstrated:
  ``"Grasp the box with the left hand from <approach> at position <p>"``.

Layout: ``<out>/<tag>/SemanticMap.owl``, ``<out>/<tag>/Episodes/EventData_<tag>/EventData_<tag>.owl``,
``<out>/<tag>/Episodes/RawData_<tag>.json``.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from sim.robot.humanoid.body import HumanoidSpec
from sim.robot.humanoid.operator import Recording
from sim.vr.vrlog import Actor, Event, MapEntity, event_data_text, make_id, raw_data_text, semantic_map_text

__all__ = ["TASK_CONTEXT", "actor_names", "write_episode"]

#: The experiment's taskContext; the learner parses approach and position back from it.
TASK_CONTEXT = "Grasp the box with the left hand from {approach} at position {position}"


def actor_names(tag: str) -> dict[str, str]:
    """The episode's actor names: ``humanoid``, ``box``, ``desk``."""
    return {"humanoid": f"Humanoid_{make_id(tag, 'humanoid')}", "box": f"Box_{make_id(tag, 'box')}",
            "desk": f"Desk_{make_id(tag, 'desk')}"}


def _first(flags: np.ndarray, default: int) -> int:
    idx = np.flatnonzero(flags)
    return int(idx[0]) if len(idx) else default


def write_episode(out: Path, tag: str, spec: HumanoidSpec, rec: Recording, approach: str, position: str) -> Path:
    """Write the episode of recording ``rec``; returns its directory ``out/tag``."""
    names = actor_names(tag)
    n = len(rec.times)
    end = float(rec.times[-1])
    base = np.array([*spec.base_position, 0.0, 0.0, 0.0, 1.0])
    desk_pose = (spec.desk_centre[0], spec.desk_centre[1], spec.desk_size[2] / 2, 0.0, 0.0, 0.0, 1.0)
    entities = [
        MapEntity(names["desk"], "Desk", desk_pose, spec.desk_size, dynamic=False),
        MapEntity(names["box"], "Box", tuple(float(v) for v in rec.box[0]), spec.box_size, dynamic=True),
        MapEntity(names["humanoid"], "Humanoid", tuple(float(v) for v in base), (0.3, 0.4, 1.2), dynamic=True,
                  skeletal=True),
    ]
    root = out / tag
    episodes = root / "Episodes"
    (episodes / f"EventData_{tag}").mkdir(parents=True, exist_ok=True)
    (root / "SemanticMap.owl").write_text(semantic_map_text(entities, tag), encoding="utf-8")
    actors = [
        Actor(names["desk"], np.array([desk_pose]), static=True),
        Actor(names["box"], rec.box),
        Actor(names["humanoid"], np.repeat(base[None], n, 0),
              bones=[(part, rec.parts[:, k]) for k, part in enumerate(spec.parts)], moved_by_bones=True),
    ]
    (episodes / f"RawData_{tag}.json").write_text(raw_data_text(rec.times, actors), encoding="utf-8")
    close = _first(rec.trigger > 0.0, n - 1)
    off_desk = _first(~rec.desk_contact, n - 1)
    t = rec.times
    events = [
        Event(f"TouchingSituation_{make_id(tag, 'touch')}", "knowrob_u:TouchingSituation",
              f"Contact-{names['box']}-{names['desk']}", 0.0, float(t[max(off_desk - 1, 0)]),
              (("knowrob_u:inContact", names["box"]), ("knowrob_u:inContact", names["desk"]))),
        Event(f"GraspingSomething_{make_id(tag, 'grasp')}", "knowrob:GraspingSomething", f"Grasp_{names['box']}",
              float(t[close]), end, (("knowrob:objectActedOn", names["box"]), ("knowrob:performedBy", names["humanoid"]))),
    ]
    if rec.desk_contact.any() and not rec.desk_contact[-1]:
        events.append(Event(f"PickUpSituation_{make_id(tag, 'pickup')}", "knowrob:PickUpSituation",
                            f"PickUp_{names['box']}", float(t[off_desk]), end,
                            (("knowrob:objectActedOn", names["box"]), ("knowrob:performedBy", names["humanoid"]))))
    text = event_data_text(tag, events, [(names["box"], "Box"), (names["desk"], "Desk"),
                                         (names["humanoid"], "Humanoid")], end,
                           TASK_CONTEXT.format(approach=approach, position=position), f"{tag}_teleoperation")
    (episodes / f"EventData_{tag}" / f"EventData_{tag}.owl").write_text(text, encoding="utf-8")
    return root
