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

Conventions (see also :mod:`sim.kitchens`, :mod:`sim.objects`):

* time in seconds from the episode's start; ticks at 60 Hz (±1.5 ms jitter);
* poses ``[x, y, z, qx, qy, qz, qw]``, metres, map frame right-handed, Z up; every
  object pose is the centre of its bounding box;
* the hand actors' pose is the wrist; the hand's +x axis points from the wrist to
  the fingers; at grasp start the wrist lies on the side of the grasped face
  (:func:`sim.objects.face_from_offset` of the wrist in the object frame gives it);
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

from sim import _motion as m
from sim._motion import resample, smooth, smoothstep as _smoothstep, wrap as _wrap
from sim._bullet import contact_flags, contact_runs
from sim.kitchens import FRONT_FACE, Furniture, Kitchen, kitchen as kitchen_by_name, make_id
from sim.objects import OBJECTS, ObjectModel
from sim.vrlog import Actor, Event, MapEntity

__all__ = ["Demonstration", "demonstrate", "TICK", "CONTACT_DISTANCE", "TASK_CONTEXT", "QUIRK_RATE"]

#: Seconds between raw-log ticks.
TICK = 1.0 / 60.0
#: Proximity (metres) under which two bodies are in contact.
CONTACT_DISTANCE = 0.005
#: The experiment's task context.
TASK_CONTEXT = "Set the table for breakfast for 1 person using 1 hand."
#: Share of episodes whose grasp events open after the object left the counter.
QUIRK_RATE = 0.3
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


# --------------------------------------------------------------------------- motion script


class _Script:
    """Builds the tick-by-tick motion of body, hands, objects and gaze, phase after phase."""

    def __init__(self, rng: np.random.Generator, grid: m.Grid, objects: dict[str, tuple[np.ndarray, np.ndarray]],
                 base: np.ndarray, eye: float) -> None:
        self.rng = rng
        self.grid = grid
        self.k = 0
        self.base = base.astype(float)                    # x, y, yaw
        self.eye = eye
        z_rest = eye - 0.83
        self.rest = {h: (np.array([0.08, s * 0.24, z_rest]),
                         m.q_from_axes(np.array([0.25, 0.0, -1.0]), np.array([1.0, 0.0, 0.0])))
                     for h, s in (("right", -1.0), ("left", 1.0))}
        self.offset = dict(self.rest)                     # wrist pose in the body frame, per hand
        self.objects = {n: (p.copy(), q.copy()) for n, (p, q) in objects.items()}
        self.attached: dict[str, tuple[str, np.ndarray, np.ndarray] | None] = {"right": None, "left": None}
        self.look = np.zeros(3)
        self.blocks: list[dict] = []
        self.tremor = {h: (rng.uniform(0, 2 * np.pi, (2, 3)), rng.uniform(0.7, 1.4, 3)) for h in ("right", "left")}
        self.last_hand = {h: self._body_to_world(self.base, *self.offset[h]) for h in ("right", "left")}

    # -- helpers
    @staticmethod
    def _body_to_world(base: np.ndarray, p: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        qb = m.qyaw(base[2])
        return m.compose(np.array([base[0], base[1], 0.0]), qb, p, q)

    def _tremor(self, hand: str, ks: np.ndarray) -> np.ndarray:
        phase, freq = self.tremor[hand]
        t = ks[:, None] * TICK
        return 0.003 * np.sin(2 * np.pi * 0.23 * freq * t + phase[0]) + 0.0015 * np.sin(2 * np.pi * 1.1 * freq * t + phase[1])

    def _emit(self, bases: np.ndarray, hands: dict[str, tuple[np.ndarray, np.ndarray]] | None = None,
              walking: bool = False, offsets: dict[str, tuple[np.ndarray, np.ndarray]] | None = None) -> None:
        """Append a block of ``len(bases)`` ticks. Hands in ``hands`` follow those world poses,
        hands in ``offsets`` those body-frame poses (n, 3)/(n, 4); the others keep their body-frame pose."""
        n = len(bases)
        ks = np.arange(self.k, self.k + n)
        hands = dict(hands or {})
        offsets = dict(offsets or {})
        block = {"k0": self.k, "base": bases, "look": np.tile(self.look, (n, 1)), "walking": walking, "hands": {},
                 "objects": {}}
        for h in ("right", "left"):
            if h in hands:
                p, q = hands[h]
            else:
                if h in offsets:
                    p_off, q_off = offsets[h]
                else:
                    p_off, q_off = np.tile(self.offset[h][0], (n, 1)), np.tile(self.offset[h][1], (n, 1))
                qb = m.qyaw(bases[:, 2])
                p = np.stack([bases[:, 0], bases[:, 1], np.zeros(n)], axis=1) + m.qrot(qb, p_off)
                q = m.qmul(qb, q_off)
            if self.attached[h] is None:
                p = p + self._tremor(h, ks)
            block["hands"][h] = (p, q)
            self.last_hand[h] = (p[-1].copy(), q[-1].copy())
            att = self.attached[h]
            if att is not None:
                name, rp, rq = att
                op, oq = p + m.qrot(q, np.tile(rp, (n, 1))), m.qmul(q, np.tile(rq, (n, 1)))
                block["objects"][name] = (op, oq)
                self.objects[name] = (op[-1].copy(), oq[-1].copy())
        for name, (p, q) in self.objects.items():
            if name not in block["objects"]:
                block["objects"][name] = (np.tile(p, (n, 1)), np.tile(q, (n, 1)))
        self.blocks.append(block)
        self.k += n
        self.base = bases[-1].copy()

    def ticks(self, seconds: float) -> int:
        return max(1, int(round(seconds / TICK)))

    # -- phases
    def hold(self, seconds: float) -> tuple[int, int]:
        n = self.ticks(seconds)
        k0 = self.k
        self._emit(np.tile(self.base, (n, 1)))
        return k0, self.k

    def walk(self, goal: np.ndarray, goal_yaw: float, speed: float,
             blend: dict[str, tuple[np.ndarray, np.ndarray]] | None = None, blend_s: float = 0.45) -> tuple[int, int]:
        """Walk to ``goal`` (x, y) and turn to ``goal_yaw``; returns the tick range. Hands in
        ``blend`` move to those body-frame poses during the first ``blend_s`` seconds."""
        k0 = self.k
        start = self.base[:2].copy()
        path = self.grid.path(start, goal)
        pts = resample(path, 0.05)
        if len(pts) > 4:
            pts = smooth(pts, 7)
        seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
        arc = np.concatenate([[0.0], np.cumsum(seg)])
        length = float(arc[-1])
        turn = abs(_wrap(goal_yaw - self.base[2]))
        duration = max(length / speed + 0.5, 0.5 + 0.35 * turn)
        n = self.ticks(duration)
        t = np.arange(1, n + 1) * TICK
        ramp = min(0.45, duration / 2)
        v = np.minimum(1.0, np.minimum(t / ramp, (duration - t + TICK) / ramp).clip(0, None))
        v = v * v * (3 - 2 * v)
        s = np.cumsum(v)
        s = s / s[-1] * length
        xy = np.stack([np.interp(s, arc, pts[:, 0]), np.interp(s, arc, pts[:, 1])], axis=1)
        d = np.diff(pts, axis=0)
        heading_pts = np.unwrap(np.arctan2(d[:, 1], d[:, 0])) if len(d) else np.array([self.base[2]])
        heading = np.interp(s, arc[:-1] + seg / 2, heading_pts) if len(d) else np.full(n, self.base[2])
        tau0 = min(0.6, duration / 2)
        a = _smoothstep(np.clip(t / tau0, 0, 1))
        b = _smoothstep(np.clip((t - (duration - min(0.8, duration / 2))) / min(0.8, duration / 2), 0, 1))
        if length < 0.15:
            a = np.zeros(n)
        yaw = self.base[2] + a * _wrap(heading - self.base[2])
        yaw = yaw + b * _wrap(goal_yaw - yaw)
        yaw = np.unwrap(yaw)
        offsets = {}
        for h, (p1, q1) in (blend or {}).items():
            p0, q0 = self.offset[h]
            w = np.minimum(1.0, m.min_jerk(self.ticks(blend_s)))
            w = np.concatenate([w, np.ones(max(0, n - len(w)))])[:n]
            offsets[h] = (p0 + w[:, None] * (p1 - p0), m.qslerp(q0, q1, w))
            self.offset[h] = (p1, q1)
        self._emit(np.stack([xy[:, 0], xy[:, 1], yaw], axis=1), walking=length > 0.15, offsets=offsets)
        return k0, self.k

    def move_hand(self, hand: str, p1: np.ndarray, q1: np.ndarray, seconds: float) -> tuple[int, int]:
        """Move a hand to a world pose (minimum jerk, slerp) while the body stands."""
        k0 = self.k
        n = self.ticks(seconds)
        p0, q0 = self.last_hand[hand]
        s = m.min_jerk(n)
        p = p0 + s[:, None] * (p1 - p0)
        q = m.qslerp(q0, q1, s)
        self._emit(np.tile(self.base, (n, 1)), {hand: (p, q)})
        qb = m.qyaw(self.base[2])
        self.offset[hand] = m.relative(np.array([self.base[0], self.base[1], 0.0]), qb, p1, q1)
        return k0, self.k

    def attach(self, hand: str, name: str) -> None:
        p, q = self.last_hand[hand]
        op, oq = self.objects[name]
        rp, rq = m.relative(p, q, op, oq)
        self.attached[hand] = (name, rp, rq)

    def release(self, hand: str) -> None:
        self.attached[hand] = None

    def assemble(self) -> dict:
        """Concatenate the blocks into per-track arrays."""
        out: dict = {"base": np.concatenate([b["base"] for b in self.blocks]),
                     "look": np.concatenate([b["look"] for b in self.blocks]),
                     "walking": np.concatenate([np.full(len(b["base"]), b["walking"]) for b in self.blocks])}
        for h in ("right", "left"):
            out[h] = (np.concatenate([b["hands"][h][0] for b in self.blocks]),
                      np.concatenate([b["hands"][h][1] for b in self.blocks]))
        for name in self.objects:
            out[name] = (np.concatenate([b["objects"][name][0] for b in self.blocks]),
                         np.concatenate([b["objects"][name][1] for b in self.blocks]))
        return out


# --------------------------------------------------------------------------- scene


def _initial_objects(rng: np.random.Generator, sink: Furniture) -> dict[str, tuple[np.ndarray, np.ndarray]]:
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
        yaw = face_yaw + rng.uniform(-1, 1) * math.radians(25)
        placed[cls] = (np.array([xy[0], xy[1], sink.top_z + model.size[2] / 2 + 0.0005]), m.qyaw(yaw))
    return placed


def _free_point(grid: m.Grid, p: np.ndarray, toward: np.ndarray) -> np.ndarray:
    """``p`` moved toward ``toward`` until it lies on free floor."""
    for s in np.linspace(0, 1, 21):
        q = p + s * (toward - p)
        if grid.free(q):
            return q
    return toward


def _grasp_pose(rng: np.random.Generator, model: ObjectModel, grasp: str, op: np.ndarray, oq: np.ndarray,
                forward: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Wrist pose at grasp (world) and the approach direction (unit, world), for a grasp of an object at (op, oq)."""
    face = model.grasp_face(grasp)
    n = model.face_normal(face)
    half = np.asarray(model.size) / 2
    if face == "top":
        local = np.array([rng.uniform(-0.02, 0.02), rng.uniform(-0.02, 0.02), rng.uniform(0.085, 0.12)])
        if model.cls in ("Spoon", "Fork"):
            local[0] = rng.uniform(-0.04, 0.04)
    else:
        k = int(np.argmax(np.abs(n)))
        local = n * (half[k] + rng.uniform(0.05, 0.08))
        other = 1 - k if k < 2 else 0
        local[other] = rng.uniform(-0.02, 0.02)
        local[2] = rng.uniform(0.0, 0.03)
        if grasp == "handle":
            local[0] = rng.uniform(-0.01, 0.01)
    p = op + m.qrot(oq, local)
    approach = op - p
    approach[2] *= 0.6 if face != "top" else 1.0
    approach /= np.linalg.norm(approach)
    hint = np.array([forward[0], forward[1], 0.0]) if face == "top" else np.array([0.0, 0.0, 1.0])
    return p, m.q_from_axes(approach, hint), approach


# --------------------------------------------------------------------------- the episode


def demonstrate(kitchen_name: str, tag: str, seed: int, left_handed: bool = False) -> Demonstration:
    """Simulate one table-setting episode in the kitchen ``kitchen_name``.

    Same ``(kitchen_name, tag, seed, left_handed)`` gives the same result; ``seed``
    alone fixes the motion (individual names derive from tag and seed).
    """
    base_kitchen = kitchen_by_name(kitchen_name)
    rng = np.random.default_rng(seed)
    kit = base_kitchen.renamed(make_id(tag, seed, "kitchen"))
    grid = m.grid_for(kitchen_name)
    sink = kit.surface("SinkArea")
    table = kit.surface("DiningTable")
    side = -1.0 if left_handed else 1.0                     # +1: items to the person's right
    dominant = "left" if left_handed else "right"
    eye = rng.uniform(1.55, 1.80)
    speed = rng.uniform(1.05, 1.3)
    quirk = bool(rng.random() < QUIRK_RATE)

    names = {cls: f"{cls}_{make_id(tag, seed, cls)}" for cls in ITEMS}
    hand_names = {"right": f"RightHand_{make_id(tag, seed, 'RightHand')}",
                  "left": f"LeftHand_{make_id(tag, seed, 'LeftHand')}"}
    head_name = f"CharacterCamera_{make_id(tag, seed, 'CharacterCamera')}"

    start_objects = _initial_objects(rng, sink)

    # The table setting, in the seated person's frame: f = view direction, r = their right.
    seat_c, seat_n, seat_along, seat_half = table.face(kit.seat_side)
    f = -seat_n
    r = seat_along
    bowl_xy = seat_c + f * rng.uniform(0.20, 0.25) + r * rng.uniform(-0.05, 0.05)
    cup_xy = bowl_xy + f * rng.uniform(0.17, 0.22) + side * r * rng.uniform(0.15, 0.20)
    spoon_xy = bowl_xy + side * r * rng.uniform(0.13, 0.17) + f * rng.uniform(-0.02, 0.02)
    f_yaw = math.atan2(f[1], f[0])
    targets = {
        "Bowl": (bowl_xy, f_yaw + rng.uniform(-1, 1) * math.radians(25)),
        "Cup": (cup_xy, f_yaw + rng.uniform(-1, 1) * math.radians(25)),
        "Spoon": (spoon_xy, f_yaw + rng.uniform(-1, 1) * math.radians(5)),
    }

    sink_c, sink_n, sink_along, sink_half = sink.face(FRONT_FACE)
    start = sink_c + sink_n * rng.uniform(0.6, 0.85) + sink_along * rng.uniform(-0.3, 0.3) * min(1.0, sink_half)
    start = _free_point(grid, start, sink_c + sink_n * 0.6)
    start_yaw = math.atan2(-sink_n[1], -sink_n[0]) + rng.uniform(-0.5, 0.5)
    script = _Script(rng, grid, {names[c]: v for c, v in start_objects.items()},
                     np.array([start[0], start[1], start_yaw]), eye)
    script.look = start_objects["Bowl"][0].copy()
    script.hold(rng.uniform(0.2, 0.5))

    carry_top = max(sink.top_z, table.top_z)
    trips = []
    relax: dict = {}
    for cls in ITEMS:
        model = OBJECTS[cls]
        name = names[cls]
        hand = dominant if rng.random() >= 0.1 else ("left" if dominant == "right" else "right")
        hs = -1.0 if hand == "right" else 1.0              # the hand's side in the body frame (+y = left)
        grasp = str(rng.choice(list(model.grasps), p=list(model.grasps.values())))
        op, oq = script.objects[name]
        # Stand in front of the counter, the object a little toward the grasping hand.
        uv = sink.to_local(op[:2])
        d = rng.uniform(0.30, 0.55)
        facing = sink.yaw + np.pi
        right_dir = np.array([math.sin(facing), -math.cos(facing)])
        lateral = sink.to_local(op[:2] + right_dir * (-hs) * rng.uniform(0.0, 0.15) + sink_along * rng.uniform(-0.05, 0.05))[1]
        lateral = float(np.clip(lateral, -sink.size[1] / 2 + 0.1, sink.size[1] / 2 - 0.1))
        stand = sink.from_local(np.array([sink.size[0] / 2 + d, lateral]))
        stand = _free_point(grid, stand, sink.from_local(np.array([sink.size[0] / 2 + d, uv[1] * 0.5])))
        script.look = op.copy()
        script.walk(stand, facing + rng.uniform(-1, 1) * math.radians(5), speed, relax)
        script.hold(rng.uniform(0.05, 0.2))
        forward = np.array([math.cos(script.base[2]), math.sin(script.base[2])])
        gp, gq, approach = _grasp_pose(rng, model, grasp, op, oq, forward)
        script.move_hand(hand, gp - approach * 0.09, gq, rng.uniform(0.4, 0.6))
        script.move_hand(hand, gp, gq, rng.uniform(0.2, 0.35))
        k_close = script.k
        script.attach(hand, name)
        script.hold(rng.uniform(0.08, 0.2))
        lift = np.array([0.0, 0.0, rng.uniform(0.10, 0.15)])
        lift_range = script.move_hand(hand, gp + lift, gq, rng.uniform(0.3, 0.45))
        # Carry pose: in front of the body, the object's bottom above every counter top.
        wp, wq = script.last_hand[hand]
        cp, cq = script.objects[name]
        below = wp[2] - (cp[2] - model.size[2] / 2)
        carry_body = (np.array([0.33, hs * 0.12, carry_top + 0.08 + below]), script.offset[hand][1])
        target_xy, target_yaw = targets[cls]
        script.look = np.array([target_xy[0], target_xy[1], table.top_z])
        # Stand at the seat side, the target a little toward the hand.
        tr = np.dot(target_xy - seat_c, seat_along)
        lat = float(np.clip(tr - (-hs) * rng.uniform(0.0, 0.12), -seat_half + 0.05, seat_half - 0.05))
        stand_t = seat_c + seat_n * rng.uniform(0.30, 0.55) + seat_along * lat
        stand_t = _free_point(grid, stand_t, seat_c + seat_n * 0.5)
        script.walk(stand_t, f_yaw + rng.uniform(-1, 1) * math.radians(5), speed, {hand: carry_body})
        script.hold(rng.uniform(0.05, 0.15))
        # Put it down: the wrist keeps its grasp on the object, the object ends at the target.
        name_att, rp, rq = script.attached[hand]
        tq = m.qyaw(target_yaw)
        tp = np.array([target_xy[0], target_xy[1], table.top_z + model.size[2] / 2 + 0.0005])
        # wrist = target ∘ (object⁻¹ ∘ wrist)
        ip, iq = m.relative(rp, rq, np.zeros(3), np.array([0.0, 0.0, 0.0, 1.0]))
        place_p, place_q = m.compose(tp, tq, ip, iq)
        script.move_hand(hand, place_p + np.array([0, 0, rng.uniform(0.07, 0.1)]), place_q, rng.uniform(0.35, 0.5))
        descent = script.move_hand(hand, place_p, place_q, rng.uniform(0.25, 0.4))
        script.hold(rng.uniform(0.08, 0.18))
        k_release = script.k
        script.release(hand)
        back = np.array([-math.cos(script.base[2]), -math.sin(script.base[2]), 0.0]) * 0.05 + np.array([0, 0, 0.08])
        script.move_hand(hand, place_p + back, place_q, rng.uniform(0.2, 0.3))
        relax = {hand: script.rest[hand]}
        trips.append({"cls": cls, "object": name, "hand": hand, "hand_name": hand_names[hand], "grasp": grasp,
                      "face": model.grasp_face(grasp), "k_close": k_close, "k_release": k_release,
                      "lift": lift_range, "descent": descent, "target": (float(tp[0]), float(tp[1]), float(target_yaw))})
        nxt = ITEMS.index(cls) + 1
        if nxt < len(ITEMS):
            script.look = script.objects[names[ITEMS[nxt]]][0].copy()
    script.look = np.array([bowl_xy[0], bowl_xy[1], table.top_z])
    script.hold(rng.uniform(1.2, 1.5))

    tracks = script.assemble()
    n = len(tracks["base"])
    jitter = rng.uniform(-0.0015, 0.0015, n)
    jitter[0] = 0.0
    # The logger's clock is a float32: raw timestamps and timepoints share these values.
    times = (np.arange(n) * TICK + jitter).astype(np.float32).astype(np.float64)
    head_p, head_q = _head(rng, tracks, eye)

    # Physics: contacts of objects with furniture and hands.
    geometry = {names[c]: (*tracks[names[c]], OBJECTS[c].size) for c in ITEMS}
    for h in ("right", "left"):
        p, q = tracks[h]
        bp = p + m.qrot(q, np.tile(_HAND_BOX_OFFSET, (n, 1)))
        geometry[hand_names[h]] = (bp, q, HAND_BOX)
    contacts = contact_flags(geometry, [(f.name, f.size, f.pose()) for f in kit.furniture],
                             [hand_names[h] for h in ("right", "left")], [names[c] for c in ITEMS], CONTACT_DISTANCE)

    events, grasps = _events(tag, seed, times, contacts, trips, sink, table, quirk, rng)

    # Actors of the raw log and entities of the semantic map.
    actors = [Actor(fu.name, np.asarray([fu.pose()]), static=True) for fu in kit.furniture]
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
            bp = p + m.qrot(q, np.tile(np.asarray(off) * mirror, (n, 1)))
            bones.append((bname + suffix, np.concatenate([bp, q], axis=1)))
        actors.append(Actor(hand_names[h], pose, bones))
        cls = "RightHand" if h == "right" else "LeftHand"
        entities.append(MapEntity(hand_names[h], cls, tuple(pose[0]), _HAND_SIZE, True, skeletal=True))
    head = np.concatenate([head_p, head_q], axis=1)
    actors.append(Actor(head_name, head))
    entities.append(MapEntity(head_name, "CharacterCamera", tuple(head[0]), (0.0, 0.0, 0.0), True))

    mentioned = dict.fromkeys(name for e in events for _, name in e.links)
    classes = {fu.name: fu.cls for fu in kit.furniture}
    classes.update({names[c]: c for c in ITEMS})
    classes.update({hand_names["right"]: "RightHand", hand_names["left"]: "LeftHand"})
    individuals = [(nm, classes[nm]) for nm in mentioned]
    summary = {
        "tag": tag, "kitchen": kitchen_name, "seed": seed, "left_handed": left_handed, "late_logger": quirk,
        "eye_height": float(eye), "grasps": grasps, "head": head_name,
        "hands": dict(hand_names), "objects": dict(names), "sink": sink.name, "table": table.name,
        "seat_side": kit.seat_side, "duration": float(times[-1]),
    }
    return Demonstration(tag, kit, times, actors, events, individuals, entities, summary)


def _head(rng: np.random.Generator, tracks: dict, eye: float) -> tuple[np.ndarray, np.ndarray]:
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
    sway_phase = rng.uniform(0, 2 * np.pi, 3)
    for i in range(n):
        d = look[i] - p[i]
        horiz = math.hypot(d[0], d[1])
        target = math.atan2(d[1], d[0]) if horiz > 0.05 else yaw_body[i]
        rel = float(_wrap(target - yaw_body[i]))
        want_yaw[i] = yaw_body[i] + max(-1.1, min(1.1, rel))
        want_pitch[i] = min(1.1, max(-0.1, math.atan2(eye - look[i][2], max(horiz, 0.05))))
        yaw = yaw + alpha * float(_wrap(want_yaw[i] - yaw))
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
    q = m.qmul(m.qyaw(out_yaw), m.qpitch(out_pitch))
    return p, q


def _events(tag: str, seed: int, times: np.ndarray, contacts: dict, trips: list[dict], sink: Furniture,
            table: Furniture, quirk: bool, rng: np.random.Generator) -> tuple[list[Event], list[dict]]:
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
            k_grasp = leave + int(rng.integers(1, 6))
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
