"""The simulated human demonstrator: sets a breakfast table for one person in a VR kitchen.

One episode (deterministic from its seed, ``numpy.random.default_rng(seed)``):
bowl, cup and spoon start at random stable poses on the SinkArea top; the person
walks (≈1 m/s, smooth path around furniture) to stand 0.30-0.55 m in front of the
counter near the object, reaches with one hand (right, or left for left-handed
people; the other hand in ≈10 % of trips), grasps it on a side drawn from the
object's ``grasps``, lifts it, carries it to the DiningTable and puts it down for a
person sitting at the kitchen's ``seat_side``: bowl 0.20-0.25 m in from that edge,
cup beyond-right of the bowl, spoon 0.13-0.17 m right of the bowl along the view
direction (mirrored for left-handed people). One object per trip.

Conventions (see also :mod:`sim.vr.kitchens`, :mod:`sim.vr.objects`):

* time in seconds from the episode's start; ticks at 60 Hz (±1.5 ms jitter);
* poses ``[x, y, z, qx, qy, qz, qw]``, metres, map frame right-handed, Z up; every
  object pose is the centre of its bounding box;
* the hand actors' pose is the wrist; the hand's +x axis points from the wrist to
  the fingers; at grasp start the wrist lies on the side of the grasped face
  (:func:`kb.pose.face_of_vector` of the wrist in the object frame gives it);
* the head ``CharacterCamera_<id>`` looks along its +X axis (Unreal camera), Z up;
  it yaws toward what the person looks at and pitches down toward it;
* contacts come from PyBullet proximity (boxes of the bounding boxes, 5 mm) at every
  tick; a ``GraspingSomething`` opens when the hand closes, except in "late
  logger" episodes (≈30 %) where it opens 1-5 ticks (0.01-0.09 s) after the
  object's contact with the counter ended, as in the real legacy logs.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from kb.pose import (poses_compose, poses_relative, quaternion_from_axes, quaternion_from_pitch, quaternion_from_yaw,
                     quaternion_multiply, quaternion_rotate)
from sim._common.bullet import contact_flags, contact_runs
from sim.vr._script import TICK, Script
from sim.vr.kitchens import FRONT_FACE, Furniture, Kitchen, kitchen as kitchen_by_name
from sim.vr.motion import Grid, grid_for, wrap
from sim.vr.objects import OBJECTS, ObjectModel
from sim.vr.profile import PROFILE, DemonstratorProfile
from sim.vr.vrlog import Actor, Event, MapEntity, make_id

__all__ = ["Demonstration", "demonstrate", "TICK", "CONTACT_DISTANCE", "TASK_CONTEXT", "QUIRK_RATE"]

#: Proximity (metres) under which two bodies are in contact.
CONTACT_DISTANCE = 0.005
#: The experiment's task context.
TASK_CONTEXT = "Set the table for breakfast for 1 person using 1 hand."
#: Share of episodes whose grasp events open after the object left the counter.
QUIRK_RATE = PROFILE.late_logger_rate
#: The order the objects are carried in.
ITEMS = ("Bowl", "Cup", "Spoon")

HAND_BOX = (0.18, 0.09, 0.035)          # wrist to finger tips, across the palm, thickness
_HAND_BOX_OFFSET = np.array([0.09, 0.0, 0.0])
_HAND_SIZE = (0.22, 0.2, 0.23)          # bounding box written to the semantic map (like RvYS)
_BONES = (("palm", (0.05, 0.0, 0.0)), ("thumb_01", (0.03, -0.035, -0.015)), ("index_01", (0.095, -0.02, 0.0)))


@dataclass
class Demonstration:
    """A simulated episode, ready to be written.

    Attributes
    ----------
    tag : episode id; kitchen : the kitchen with this episode's furniture names;
    times : tick times, seconds, shape (T,);
    actors : raw-log actors (furniture static, then objects, hands, head);
    events : the events, in file order; individuals : (name, class) the events mention;
    entities : semantic-map entities (furniture, objects, hands, head) at t = 0;
    summary : what the demonstrator chose (per grasp: object, hand, grasp, face, times,
        late-logger flag; placements), for tests and analysis; not written to the LogDir.
    """

    tag: str
    kitchen: Kitchen
    times: np.ndarray
    actors: list[Actor]
    events: list[Event]
    individuals: list[tuple[str, str]]
    entities: list[MapEntity]
    summary: dict = field(default_factory=dict)

    @property
    def end(self) -> float:
        """The episode's last tick time, seconds."""
        return float(self.times[-1])


# --------------------------------------------------------------------------- scene


def _spread(rng: np.random.Generator, degrees: float) -> float:
    """A random angle within ``degrees`` either side of 0, radians."""
    return rng.uniform(-1, 1) * math.radians(degrees)


def _initial_objects(rng: np.random.Generator, sink: Furniture, profile: DemonstratorProfile
                     ) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Random stable, non-overlapping poses of the items on the sink counter's top."""
    placed: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    centres: list[tuple[np.ndarray, float]] = []
    face_yaw = sink.yaw + np.pi               # object +x away from a person standing at the counter's front
    for cls in ITEMS:
        model = OBJECTS[cls]
        r = model.radius
        margin = r + 0.04
        for _ in range(200):
            uv = np.array([rng.uniform(-sink.size[0] / 2 + margin, sink.size[0] / 2 - margin),
                           rng.uniform(-sink.size[1] / 2 + margin, sink.size[1] / 2 - margin)])
            xy = sink.from_local(uv)
            if all(np.linalg.norm(xy - c) >= r + rc + 0.03 for c, rc in centres):
                break
        else:
            raise RuntimeError(f"expected room for the {cls} on {sink.name}, found none")
        centres.append((xy, r))
        yaw = face_yaw + _spread(rng, profile.item_yaw_spread)
        placed[cls] = (np.array([xy[0], xy[1], sink.top_z + model.size[2] / 2 + 0.0005]), quaternion_from_yaw(yaw))
    return placed


def _free_point(grid: Grid, p: np.ndarray, toward: np.ndarray) -> np.ndarray:
    """``p`` moved toward ``toward`` until it lies on free floor."""
    for s in np.linspace(0, 1, 21):
        q = p + s * (toward - p)
        if grid.free(q):
            return q
    return toward


def _grasp_pose(rng: np.random.Generator, model: ObjectModel, grasp: str, op: np.ndarray, oq: np.ndarray,
                forward: np.ndarray, profile: DemonstratorProfile) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Wrist pose at grasp (world) and the approach direction (unit, world), for a grasp of an object at (op, oq)."""
    face = model.grasp_face(grasp)
    n = model.face_normal(face)
    half = np.asarray(model.size) / 2
    if face == "top":
        local = np.array([rng.uniform(*profile.top_grasp_xy), rng.uniform(*profile.top_grasp_xy),
                          rng.uniform(*profile.top_grasp_height)])
        if model.cls in ("Spoon", "Fork"):
            local[0] = rng.uniform(*profile.top_grasp_cutlery)
    else:
        k = int(np.argmax(np.abs(n)))
        local = n * (half[k] + rng.uniform(*profile.side_grasp_distance))
        other = 1 - k if k < 2 else 0
        local[other] = rng.uniform(*profile.side_grasp_across)
        local[2] = rng.uniform(*profile.side_grasp_height)
        if grasp == "handle":
            local[0] = rng.uniform(*profile.handle_along)
    p = op + quaternion_rotate(oq, local)
    approach = op - p
    approach[2] *= 0.6 if face != "top" else 1.0
    approach /= np.linalg.norm(approach)
    hint = np.array([forward[0], forward[1], 0.0]) if face == "top" else np.array([0.0, 0.0, 1.0])
    return p, quaternion_from_axes(approach, hint), approach


# --------------------------------------------------------------------------- the episode


@dataclass
class _Scene:
    """Who sets the table where: the episode's kitchen and names, and the person's traits."""

    kitchen: Kitchen
    grid: Grid
    sink: Furniture
    table: Furniture
    side: float                      # +1: items to the person's right
    dominant: str
    eye: float
    speed: float
    quirk: bool
    names: dict[str, str]
    hand_names: dict[str, str]
    head_name: str


@dataclass
class _Setting:
    """The table setting, in the seated person's frame: seat-side centre ``c``, outward normal ``n``,
    edge direction ``along`` (their right) and half length; per item its target ``(xy, yaw)``."""

    c: np.ndarray
    n: np.ndarray
    along: np.ndarray
    half: float
    view_yaw: float
    bowl_xy: np.ndarray
    targets: dict[str, tuple[np.ndarray, float]]


def _scene(kitchen_name: str, tag: str, seed: int, left_handed: bool, rng: np.random.Generator,
           profile: DemonstratorProfile) -> _Scene:
    kit = kitchen_by_name(kitchen_name).renamed(make_id(tag, seed, "kitchen"))
    dominant = "left" if left_handed else "right"
    eye = rng.uniform(*profile.eye_height)
    speed = rng.uniform(*profile.walk_speed)
    quirk = bool(rng.random() < profile.late_logger_rate)
    names = {cls: f"{cls}_{make_id(tag, seed, cls)}" for cls in ITEMS}
    hand_names = {"right": f"RightHand_{make_id(tag, seed, 'RightHand')}",
                  "left": f"LeftHand_{make_id(tag, seed, 'LeftHand')}"}
    head_name = f"CharacterCamera_{make_id(tag, seed, 'CharacterCamera')}"
    return _Scene(kit, grid_for(kitchen_name), kit.surface("SinkArea"), kit.surface("DiningTable"),
                  -1.0 if left_handed else 1.0, dominant, eye, speed, quirk, names, hand_names, head_name)


def _table_setting(rng: np.random.Generator, scene: _Scene, profile: DemonstratorProfile) -> _Setting:
    """Where bowl, cup and spoon go for a person sitting at the seat side (f = view direction, r = their right)."""
    P, side = profile, scene.side
    seat_c, seat_n, seat_along, seat_half = scene.table.face(scene.kitchen.seat_side)
    f = -seat_n
    r = seat_along
    bowl_xy = seat_c + f * rng.uniform(*P.bowl_in) + r * rng.uniform(*P.bowl_sideways)
    cup_xy = bowl_xy + f * rng.uniform(*P.cup_beyond) + side * r * rng.uniform(*P.cup_aside)
    spoon_xy = bowl_xy + side * r * rng.uniform(*P.spoon_aside) + f * rng.uniform(*P.spoon_along)
    f_yaw = math.atan2(f[1], f[0])
    targets = {
        "Bowl": (bowl_xy, f_yaw + _spread(rng, P.placed_yaw_spread)),
        "Cup": (cup_xy, f_yaw + _spread(rng, P.placed_yaw_spread)),
        "Spoon": (spoon_xy, f_yaw + _spread(rng, P.spoon_yaw_spread)),
    }
    return _Setting(seat_c, seat_n, seat_along, seat_half, f_yaw, bowl_xy, targets)


def _start(rng: np.random.Generator, scene: _Scene, start_objects: dict[str, tuple[np.ndarray, np.ndarray]],
           profile: DemonstratorProfile) -> Script:
    """The script with the person standing before the sink counter, looking at the bowl for a moment."""
    sink, grid = scene.sink, scene.grid
    sink_c, sink_n, sink_along, sink_half = sink.face(FRONT_FACE)
    start = (sink_c + sink_n * rng.uniform(*profile.start_distance)
             + sink_along * rng.uniform(*profile.start_along) * min(1.0, sink_half))
    start = _free_point(grid, start, sink_c + sink_n * 0.6)
    start_yaw = math.atan2(-sink_n[1], -sink_n[0]) + rng.uniform(*profile.start_yaw)
    script = Script(rng, grid, {scene.names[c]: v for c, v in start_objects.items()},
                    np.array([start[0], start[1], start_yaw]), scene.eye, profile)
    script.look = start_objects["Bowl"][0].copy()
    script.hold(rng.uniform(*profile.start_pause))
    return script


def _fetch(rng: np.random.Generator, script: Script, scene: _Scene, cls: str, relax: dict,
           profile: DemonstratorProfile) -> dict:
    """Walk to the sink counter, grasp the item ``cls`` and lift it; returns the trip so far."""
    P, sink, grid = profile, scene.sink, scene.grid
    model = OBJECTS[cls]
    name = scene.names[cls]
    hand = scene.dominant if rng.random() >= P.other_hand_rate else ("left" if scene.dominant == "right" else "right")
    hs = -1.0 if hand == "right" else 1.0              # the hand's side in the body frame (+y = left)
    grasp = str(rng.choice(list(model.grasps), p=list(model.grasps.values())))
    op, oq = script.objects[name]
    sink_along = sink.face(FRONT_FACE)[2]
    # Stand in front of the counter, the object a little toward the grasping hand.
    uv = sink.to_local(op[:2])
    d = rng.uniform(*P.stand_distance)
    facing = sink.yaw + np.pi
    right_dir = np.array([math.sin(facing), -math.cos(facing)])
    lateral = sink.to_local(op[:2] + right_dir * (-hs) * rng.uniform(*P.stand_toward_hand)
                            + sink_along * rng.uniform(*P.stand_jitter))[1]
    lateral = float(np.clip(lateral, -sink.size[1] / 2 + 0.1, sink.size[1] / 2 - 0.1))
    stand = sink.from_local(np.array([sink.size[0] / 2 + d, lateral]))
    stand = _free_point(grid, stand, sink.from_local(np.array([sink.size[0] / 2 + d, uv[1] * 0.5])))
    script.look = op.copy()
    script.walk(stand, facing + _spread(rng, P.stand_yaw_spread), scene.speed, relax)
    script.hold(rng.uniform(*P.pause_before_reach))
    forward = np.array([math.cos(script.base[2]), math.sin(script.base[2])])
    gp, gq, approach = _grasp_pose(rng, model, grasp, op, oq, forward, P)
    script.move_hand(hand, gp - approach * 0.09, gq, rng.uniform(*P.reach))
    script.move_hand(hand, gp, gq, rng.uniform(*P.approach))
    k_close = script.k
    script.attach(hand, name)
    script.hold(rng.uniform(*P.close))
    lift = np.array([0.0, 0.0, rng.uniform(*P.lift_height)])
    lift_range = script.move_hand(hand, gp + lift, gq, rng.uniform(*P.lift))
    return {"cls": cls, "object": name, "hand": hand, "hs": hs, "hand_name": scene.hand_names[hand], "grasp": grasp,
            "face": model.grasp_face(grasp), "k_close": k_close, "lift": lift_range}


def _deliver(rng: np.random.Generator, script: Script, scene: _Scene, setting: _Setting, trip: dict,
             profile: DemonstratorProfile) -> None:
    """Carry the trip's item to the table, put it down at its target and let go; completes ``trip``."""
    P, table, cls, hand, hs = profile, scene.table, trip["cls"], trip["hand"], trip["hs"]
    model = OBJECTS[cls]
    # Carry pose: in front of the body, the object's bottom above every counter top.
    wp, wq = script.last_hand[hand]
    cp, cq = script.objects[trip["object"]]
    below = wp[2] - (cp[2] - model.size[2] / 2)
    carry_top = max(scene.sink.top_z, table.top_z)
    carry_body = (np.array([0.33, hs * 0.12, carry_top + 0.08 + below]), script.offset[hand][1])
    target_xy, target_yaw = setting.targets[cls]
    script.look = np.array([target_xy[0], target_xy[1], table.top_z])
    # Stand at the seat side, the target a little toward the hand.
    tr = np.dot(target_xy - setting.c, setting.along)
    lat = float(np.clip(tr - (-hs) * rng.uniform(*P.seat_toward_hand), -setting.half + 0.05, setting.half - 0.05))
    stand_t = setting.c + setting.n * rng.uniform(*P.stand_distance) + setting.along * lat
    stand_t = _free_point(scene.grid, stand_t, setting.c + setting.n * 0.5)
    script.walk(stand_t, setting.view_yaw + _spread(rng, P.stand_yaw_spread), scene.speed, {hand: carry_body})
    script.hold(rng.uniform(*P.pause_before_place))
    # Put it down: the wrist keeps its grasp on the object, the object ends at the target.
    _, rp, rq = script.held(hand)
    tq = quaternion_from_yaw(target_yaw)
    tp = np.array([target_xy[0], target_xy[1], table.top_z + model.size[2] / 2 + 0.0005])
    # wrist2map = target2map ∘ wrist2object, wrist2object = object2wrist⁻¹
    ip, iq = poses_relative(rp, rq, np.zeros(3), np.array([0.0, 0.0, 0.0, 1.0]))
    place_p, place_q = poses_compose(tp, tq, ip, iq)
    script.move_hand(hand, place_p + np.array([0, 0, rng.uniform(*P.hover_height)]), place_q, rng.uniform(*P.hover))
    descent = script.move_hand(hand, place_p, place_q, rng.uniform(*P.descend))
    script.hold(rng.uniform(*P.release))
    trip["k_release"] = script.k
    script.release(hand)
    back = np.array([-math.cos(script.base[2]), -math.sin(script.base[2]), 0.0]) * 0.05 + np.array([0, 0, 0.08])
    script.move_hand(hand, place_p + back, place_q, rng.uniform(*P.retreat))
    trip.update(descent=descent, target=(float(tp[0]), float(tp[1]), float(target_yaw)))


def _actors(scene: _Scene, tracks: dict, head: np.ndarray) -> tuple[list[Actor], list[MapEntity]]:
    """Actors of the raw log and entities of the semantic map: furniture, items, hands (with bones), head."""
    names, hand_names, n = scene.names, scene.hand_names, len(tracks["base"])
    actors = [Actor(fu.name, np.asarray([fu.pose()]), static=True) for fu in scene.kitchen.furniture]
    entities = []
    for c in ITEMS:
        pose = np.concatenate(tracks[names[c]], axis=1)
        actors.append(Actor(names[c], pose))
        entities.append(MapEntity(names[c], c, tuple(pose[0]), OBJECTS[c].size, True))
    for h in ("right", "left"):
        p, q = tracks[h]
        pose = np.concatenate([p, q], axis=1)
        suffix = "_r" if h == "right" else "_l"
        mirror = np.array([1.0, 1.0 if h == "right" else -1.0, 1.0])
        bones = [("armature" + suffix, pose)]
        for bname, off in _BONES:
            bp = p + quaternion_rotate(q, np.tile(np.asarray(off) * mirror, (n, 1)))
            bones.append((bname + suffix, np.concatenate([bp, q], axis=1)))
        actors.append(Actor(hand_names[h], pose, bones))
        cls = "RightHand" if h == "right" else "LeftHand"
        entities.append(MapEntity(hand_names[h], cls, tuple(pose[0]), _HAND_SIZE, True, skeletal=True))
    actors.append(Actor(scene.head_name, head))
    entities.append(MapEntity(scene.head_name, "CharacterCamera", tuple(head[0]), (0.0, 0.0, 0.0), True))
    return actors, entities


def _contacts(scene: _Scene, tracks: dict) -> dict:
    """Per tick, which items touch furniture and hands (PyBullet proximity of their boxes)."""
    names, hand_names, n = scene.names, scene.hand_names, len(tracks["base"])
    geometry = {names[c]: (*tracks[names[c]], OBJECTS[c].size) for c in ITEMS}
    for h in ("right", "left"):
        p, q = tracks[h]
        bp = p + quaternion_rotate(q, np.tile(_HAND_BOX_OFFSET, (n, 1)))
        geometry[hand_names[h]] = (bp, q, HAND_BOX)
    return contact_flags(geometry, [(f.name, f.size, f.pose()) for f in scene.kitchen.furniture],
                         [hand_names[h] for h in ("right", "left")], [names[c] for c in ITEMS], CONTACT_DISTANCE)


def demonstrate(kitchen_name: str, tag: str, seed: int, left_handed: bool = False,
                profile: DemonstratorProfile = PROFILE) -> Demonstration:
    """Simulate one table-setting episode in the kitchen ``kitchen_name``.

    Same ``(kitchen_name, tag, seed, left_handed, profile)`` gives the same result; ``seed``
    alone fixes the motion (individual names derive from tag and seed). The random draws
    come from ``profile``'s ranges, always in the same order.
    """
    rng = np.random.default_rng(seed)
    scene = _scene(kitchen_name, tag, seed, left_handed, rng, profile)
    start_objects = _initial_objects(rng, scene.sink, profile)
    setting = _table_setting(rng, scene, profile)
    script = _start(rng, scene, start_objects, profile)
    trips = []
    relax: dict = {}
    for i, cls in enumerate(ITEMS):
        trip = _fetch(rng, script, scene, cls, relax, profile)
        _deliver(rng, script, scene, setting, trip, profile)
        relax = {trip["hand"]: script.rest[trip["hand"]]}
        trips.append(trip)
        if i + 1 < len(ITEMS):
            script.look = script.objects[scene.names[ITEMS[i + 1]]][0].copy()
    script.look = np.array([setting.bowl_xy[0], setting.bowl_xy[1], scene.table.top_z])
    script.hold(rng.uniform(*profile.final_pause))

    tracks = script.assemble()
    n = len(tracks["base"])
    jitter = rng.uniform(*profile.clock_jitter, n)
    jitter[0] = 0.0
    # The logger's clock is a float32: raw timestamps and timepoints share these values.
    times = (np.arange(n) * TICK + jitter).astype(np.float32).astype(np.float64)
    head_p, head_q = _head(rng, tracks, scene.eye, profile)
    contacts = _contacts(scene, tracks)
    events, grasps = _events(tag, seed, times, contacts, trips, scene.sink, scene.table, scene.quirk, rng, profile)
    actors, entities = _actors(scene, tracks, np.concatenate([head_p, head_q], axis=1))

    kit, names, hand_names = scene.kitchen, scene.names, scene.hand_names
    mentioned = dict.fromkeys(name for e in events for _, name in e.links)
    classes = {fu.name: fu.cls for fu in kit.furniture}
    classes.update({names[c]: c for c in ITEMS})
    classes.update({hand_names["right"]: "RightHand", hand_names["left"]: "LeftHand"})
    individuals = [(nm, classes[nm]) for nm in mentioned]
    summary = {
        "tag": tag, "kitchen": kitchen_name, "seed": seed, "left_handed": left_handed, "late_logger": scene.quirk,
        "eye_height": float(scene.eye), "grasps": grasps, "head": scene.head_name,
        "hands": dict(hand_names), "objects": dict(names), "sink": scene.sink.name, "table": scene.table.name,
        "seat_side": kit.seat_side, "duration": float(times[-1]),
    }
    return Demonstration(tag, kit, times, actors, events, individuals, entities, summary)


def _head(rng: np.random.Generator, tracks: dict, eye: float, profile: DemonstratorProfile
          ) -> tuple[np.ndarray, np.ndarray]:
    """Head (camera) track: eye height, bobbing while walking, turning and pitching toward the gaze target."""
    base, look, walking = tracks["base"], tracks["look"], tracks["walking"]
    n = len(base)
    t = np.arange(n) * TICK
    yaw_body = base[:, 2]
    p = np.stack([base[:, 0], base[:, 1], np.full(n, eye)], axis=1)
    want_yaw = np.empty(n)
    want_pitch = np.empty(n)
    yaw = yaw_body[0]
    pitch = 0.3
    out_yaw = np.empty(n)
    out_pitch = np.empty(n)
    alpha = TICK / 0.18
    sway_phase = rng.uniform(*profile.head_sway_phase, 3)
    for i in range(n):
        d = look[i] - p[i]
        horiz = math.hypot(d[0], d[1])
        target = math.atan2(d[1], d[0]) if horiz > 0.05 else yaw_body[i]
        rel = float(wrap(target - yaw_body[i]))
        want_yaw[i] = yaw_body[i] + max(-1.1, min(1.1, rel))
        want_pitch[i] = min(1.1, max(-0.1, math.atan2(eye - look[i][2], max(horiz, 0.05))))
        yaw = yaw + alpha * float(wrap(want_yaw[i] - yaw))
        pitch = pitch + alpha * (want_pitch[i] - pitch)
        out_yaw[i], out_pitch[i] = yaw, pitch
    # Looking down leans the head forward and lowers it, so rotations come with moves.
    fwd = np.stack([np.cos(out_yaw), np.sin(out_yaw)], axis=1)
    lean = 0.14 * np.sin(out_pitch.clip(0, None))
    p[:, :2] += fwd * lean[:, None]
    p[:, 2] -= 0.06 * np.sin(out_pitch.clip(0, None))
    bob = np.where(walking, 0.012 * np.sin(2 * np.pi * 1.9 * t), 0.0)
    p[:, 2] += bob
    p += 0.004 * np.sin(2 * np.pi * 0.17 * t[:, None] + sway_phase)
    q = quaternion_multiply(quaternion_from_yaw(out_yaw), quaternion_from_pitch(out_pitch))
    return p, q


def _events(tag: str, seed: int, times: np.ndarray, contacts: dict, trips: list[dict], sink: Furniture,
            table: Furniture, quirk: bool, rng: np.random.Generator, profile: DemonstratorProfile
            ) -> tuple[list[Event], list[dict]]:
    """The episode's events (contacts from the contact flags, then per trip a grasp, a pick-up and a
    put-down) in file order, and what the summary says of each grasp."""
    n = len(times)
    end_t = float(times[-1])

    def t_at(k: int) -> float:
        return float(times[min(k, n - 1)])

    counter = iter(range(10 ** 6))

    def ev_name(cls: str) -> str:
        return f"{cls}_{make_id(tag, seed, 'event', next(counter))}"

    events: list[Event] = []
    runs = {pair: contact_runs(flags) for pair, flags in sorted(contacts.items())}
    for (a, b), rs in runs.items():
        for k0, k1 in rs:
            events.append(Event(ev_name("TouchingSituation"), "knowrob_u:TouchingSituation", f"Contact-{a}-{b}",
                                t_at(k0), t_at(k1), (("knowrob_u:inContact", b), ("knowrob_u:inContact", a))))
    grasps = []
    for trip in trips:
        obj, hand = trip["object"], trip["hand_name"]
        source_runs = runs.get((obj, sink.name), [])
        # The counter contact that the lift ends.
        leave = next((k1 for k0, k1 in source_runs if k0 <= trip["k_close"] < k1 + 2), None)
        if leave is None:
            raise RuntimeError(f"expected {obj} on {sink.name} when grasped in {tag}, found no contact")
        k_grasp = trip["k_close"]
        if quirk:
            # The logger notices the grasp 1-5 ticks (0.01-0.09 s) after the object left the counter.
            k_grasp = leave + int(rng.integers(*profile.late_ticks))
        k_rel = trip["k_release"]
        dest_runs = runs.get((obj, table.name), [])
        arrive = next((k0 for k0, k1 in dest_runs if k0 >= trip["descent"][0] - 2), None)
        if arrive is None:
            raise RuntimeError(f"expected {obj} on {table.name} after the put-down in {tag}, found no contact")
        g = Event(ev_name("GraspingSomething"), "knowrob:GraspingSomething", f"Grasp-{obj}", t_at(k_grasp), t_at(k_rel),
                  (("knowrob:objectActedOn", obj), ("knowrob:performedBy", hand)))
        pick = Event(ev_name("PickUpSituation"), "knowrob:PickUpSituation", f"PickUp-{obj}", t_at(leave),
                     t_at(max(trip["lift"][1], leave + 1)), (("knowrob:objectActedOn", obj), ("knowrob:performedBy", hand)))
        put = Event(ev_name("PutDownSituation"), "knowrob:PutDownSituation", f"PutDown-{obj}",
                    t_at(min(trip["descent"][0], arrive - 1)), t_at(arrive),
                    (("knowrob:objectActedOn", obj), ("knowrob:performedBy", hand)))
        events += [g, pick, put]
        grasps.append({"object": obj, "cls": trip["cls"], "hand": hand, "grasp": trip["grasp"], "face": trip["face"],
                       "start": g.start, "end": g.end, "source": sink.name, "destination": table.name,
                       "contact_end": t_at(leave), "late_logger": quirk, "target": trip["target"]})
    events.sort(key=lambda e: (e.start, e.name))
    assert all(e.end <= end_t for e in events)
    return events, grasps
