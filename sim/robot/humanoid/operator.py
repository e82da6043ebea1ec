"""A simulated VR operator teleoperating the humanoid's left hand, and the controller both share.

The operator holds a VR controller: its 6-D pose is the target of the left hand's grasp frame
(solved by IK every control tick) and its trigger closes the fingers. This is simulated — no
person and no headset are involved — but the operator behaves like one: reaction time,
movement speed, a curved path, where the hand lands on the box, when the trigger is pulled,
how high the box is lifted all vary per demonstration, and the operator closes the loop
visually (the command is nudged by the error between where the hand should be and where it
is, as a person watching the hand does). Every random range is a field of
:class:`OperatorProfile` with where it comes from; the draws run in a fixed order.

A motion is a :class:`Track`: control ticks at :data:`CONTROL_HZ` with the grasp frame's
target pose, the trigger (0 open .. 1 closed) and the neck and head angles.
:func:`run_track` plays a track on a :class:`~sim.robot.humanoid.body.HumanoidWorld` with real
physics and records frames at :data:`FRAME_HZ`: the 20 parts' poses and the box's pose.
Poses are ``[x, y, z, qx, qy, qz, qw]``, metres, map.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from kb.pose import quaternion_multiply
from sim.robot.humanoid.body import TIME_STEP, HumanoidWorld

__all__ = ["APPROACHES", "CONTROL_HZ", "FRAME_HZ", "OperatorProfile", "PROFILE", "Recording", "Track", "grasp_orientation",
           "plan_demonstration", "run_track"]

#: Control ticks per second (IK and commands) and recorded frames per second.
CONTROL_HZ = 60
FRAME_HZ = 20
#: The approach directions and the side (+1 left, -1 right, 0 none) the hand comes from.
APPROACHES: dict[str, float] = {"above": 0.0, "above-right": -1.0, "above-left": 1.0}
#: The hand's forward pitch in a top grasp (fingers forward-down), radians.
GRASP_PITCH = -0.35
#: The last straight-down part of every approach: its height (m) and its control ticks.
FINAL_DROP = 0.06
FINAL_TICKS = 24


@dataclass(frozen=True)
class OperatorProfile:
    """The ranges a simulated operator's motion is drawn from (uniform unless said otherwise).

    Each range comes from what people do when they reach and grasp, as the motor-control
    literature describes it; the exact numbers are this project's choice.

    Attributes
    ----------
    reaction : s, (lo, hi); idle before the reach starts (simple reaction times 0.2-0.5 s).
    reach_time : s, (lo, hi); the transport to the pre-grasp point (reaches of 40 cm take ~1 s).
    descend_time : s, (lo, hi); the final approach onto the box (slower, precise phase).
    pause : s, (lo, hi); between arriving and pulling the trigger, and before lifting.
    close_time : s, (lo, hi); the trigger pull.
    lift_time : s, (lo, hi); the lift.
    hold_time : s, (lo, hi); holding the box up at the end.
    lift_height : m, (lo, hi); how high the box is lifted.
    pregrasp_height : m, (lo, hi); how far above the grasp point the approach ends.
    side_offset : m, (lo, hi); how far aside the pre-grasp point is for the side approaches.
    approach_roll : rad, (lo, hi); the hand's tilt towards the approach side at the pre-grasp point.
    path_bump : m, (lo, hi); the peak sideways/upward deviation of the reach from a straight line
        (hand paths are slightly curved).
    landing_xy : m; the grasp point's standard deviation from the box centre, per horizontal axis
        (endpoint scatter of aimed reaches, a few mm).
    landing_z : m, (lo, hi); the grasp point's height above the box centre.
    yaw : rad; standard deviation of the hand's yaw about the vertical.
    rest_jitter : m; standard deviation of the start posture's grasp point (where the hand rests).
    feedback : 1/tick; the gain of the operator's visual correction of the hand's position error.
    head_gain : (lo, hi); the fraction of the gaze turn done by the neck (the rest by the eyes).
    """

    reaction: tuple[float, float] = (0.2, 0.5)
    reach_time: tuple[float, float] = (0.9, 1.4)
    descend_time: tuple[float, float] = (0.5, 0.8)
    pause: tuple[float, float] = (0.1, 0.25)
    close_time: tuple[float, float] = (0.3, 0.45)
    lift_time: tuple[float, float] = (0.6, 0.9)
    hold_time: tuple[float, float] = (0.4, 0.6)
    lift_height: tuple[float, float] = (0.10, 0.14)
    pregrasp_height: tuple[float, float] = (0.09, 0.13)
    side_offset: tuple[float, float] = (0.08, 0.12)
    approach_roll: tuple[float, float] = (0.25, 0.4)
    path_bump: tuple[float, float] = (0.0, 0.04)
    landing_xy: float = 0.004
    landing_z: tuple[float, float] = (0.008, 0.02)
    yaw: float = 0.05
    rest_jitter: float = 0.01
    feedback: float = 0.15
    head_gain: tuple[float, float] = (0.5, 0.8)


#: The profile the demonstrations are drawn with.
PROFILE = OperatorProfile()


@dataclass
class Track:
    """Control ticks of one motion: ``grasp`` (N, 7) grasp-frame targets, ``trigger`` (N,) 0..1,
    ``neck`` and ``head`` (N,) radians, ``events`` tick indices by name (``close``, ``lift``)."""

    grasp: np.ndarray
    trigger: np.ndarray
    neck: np.ndarray
    head: np.ndarray
    events: dict[str, int]


@dataclass
class Recording:
    """Frames of a played motion at :data:`FRAME_HZ`: ``times`` (T,) s from 0, ``parts`` (T, 20, 7),
    ``box`` (T, 7), ``trigger`` (T,), and per frame whether the box touches the desk / the hand."""

    times: np.ndarray
    parts: np.ndarray
    box: np.ndarray
    trigger: np.ndarray
    desk_contact: np.ndarray
    hand_contact: np.ndarray


def _u(rng: np.random.Generator, r: tuple[float, float]) -> float:
    return float(rng.uniform(r[0], r[1]))


def _min_jerk(n: int) -> np.ndarray:
    s = np.linspace(0.0, 1.0, max(n, 2))
    return 10 * s**3 - 15 * s**4 + 6 * s**5


def grasp_orientation(roll: float, yaw: float = 0.0) -> np.ndarray:
    """The grasp frame's orientation: yaw about z, then the side tilt (roll about x), then the forward pitch."""
    q_yaw = [0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)]
    q_roll = [math.sin(roll / 2), 0.0, 0.0, math.cos(roll / 2)]
    q_pitch = [0.0, math.sin(GRASP_PITCH / 2), 0.0, math.cos(GRASP_PITCH / 2)]
    return quaternion_multiply(q_yaw, quaternion_multiply(q_roll, q_pitch))


def _segment(p0: np.ndarray, p1: np.ndarray, r0: float, r1: float, n: int, bump: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    s = _min_jerk(n)
    pos = p0 + (p1 - p0) * s[:, None] + bump * np.sin(np.pi * s)[:, None]
    return pos, r0 + (r1 - r0) * s


def plan_demonstration(world: HumanoidWorld, box_pose: np.ndarray, approach: str, rng: np.random.Generator,
                       profile: OperatorProfile = PROFILE) -> Track:
    """The controller track of one demonstration: reach, approach from ``approach``, grasp, lift, hold."""
    side = APPROACHES[approach]
    box = np.asarray(box_pose, dtype=float)
    ticks = {k: max(2, int(round(_u(rng, getattr(profile, k)) * CONTROL_HZ)))
             for k in ("reaction", "reach_time", "descend_time", "close_time", "lift_time", "hold_time")}
    pause1, pause2 = (max(1, int(round(_u(rng, profile.pause) * CONTROL_HZ))) for _ in range(2))
    start = np.asarray(world.grasp_pose()[:3]) + rng.normal(0.0, profile.rest_jitter, 3)
    grasp = box[:3] + np.array([rng.normal(0, profile.landing_xy), rng.normal(0, profile.landing_xy),
                                _u(rng, profile.landing_z)])
    up, aside = _u(rng, profile.pregrasp_height), _u(rng, profile.side_offset) * side
    roll = _u(rng, profile.approach_roll) * side
    yaw = float(rng.normal(0.0, profile.yaw))
    pre = grasp + np.array([0.0, aside, up])
    hover = grasp + np.array([0.0, 0.0, FINAL_DROP])
    bump = np.array([0.0, rng.uniform(-1, 1), rng.uniform(0, 1)]) * _u(rng, profile.path_bump)
    lift = grasp + np.array([0.0, 0.0, _u(rng, profile.lift_height)])
    r_start = 0.0
    parts = [
        (np.repeat(start[None], ticks["reaction"], 0), np.full(ticks["reaction"], r_start)),
        _segment(start, pre, r_start, roll, ticks["reach_time"], bump),
        _segment(pre, hover, roll, 0.0, ticks["descend_time"], np.zeros(3)),
        _segment(hover, grasp, 0.0, 0.0, FINAL_TICKS, np.zeros(3)),
        (np.repeat(grasp[None], pause1 + ticks["close_time"] + pause2, 0),
         np.zeros(pause1 + ticks["close_time"] + pause2)),
        _segment(grasp, lift, 0.0, 0.0, ticks["lift_time"], np.zeros(3)),
        (np.repeat(lift[None], ticks["hold_time"], 0), np.zeros(ticks["hold_time"])),
    ]
    pos = np.concatenate([p for p, _ in parts])
    rolls = np.concatenate([r for _, r in parts])
    quats = np.array([grasp_orientation(r, yaw) for r in rolls])
    n = len(pos)
    close_at = sum(len(p) for p, _ in parts[:4]) + pause1
    lift_at = close_at + ticks["close_time"] + pause2
    trigger = np.clip((np.arange(n) - close_at) / ticks["close_time"], 0.0, 1.0)
    gain = _u(rng, profile.head_gain)
    look = np.clip(np.arange(n) / max(ticks["reaction"] + ticks["reach_time"] // 2, 1), 0.0, 1.0)
    neck = gain * math.atan2(box[1], box[0]) * look
    head = gain * math.atan2(world.spec.base_position[2] + 0.6 - box[2], math.hypot(box[0], box[1])) * look
    return Track(np.hstack([pos, quats]), trigger, neck, head, {"close": close_at, "lift": lift_at})


def run_track(world: HumanoidWorld, track: Track, box_pose: np.ndarray, feedback: float = PROFILE.feedback,
              settle_ticks: int = 0) -> Recording:
    """Play ``track`` from the rest posture with the box at ``box_pose``; frames at :data:`FRAME_HZ`.

    Each control tick solves IK for the target plus the accumulated visual correction
    (``feedback`` times the position error, at most 5 cm), commands arm, fingers, neck and
    head, and steps the physics; ``settle_ticks`` more ticks hold the last command.
    """
    world.reset(box_pose)
    world.step(24)
    steps = int(round(1.0 / (TIME_STEP * CONTROL_HZ)))
    per_frame = CONTROL_HZ // FRAME_HZ
    n = len(track.grasp) + settle_ticks
    correction = np.zeros(3)
    frames: dict[str, list[object]] = {k: [] for k in ("parts", "box", "trigger", "desk", "hand")}
    for i in range(n):
        k = min(i, len(track.grasp) - 1)
        target = np.asarray(track.grasp[k], dtype=float)
        if i % per_frame == 0:
            frames["parts"].append(world.part_poses())
            frames["box"].append(world.box_pose())
            frames["trigger"].append(float(track.trigger[k]))
            frames["desk"].append(world.box_touches("desk"))
            frames["hand"].append(world.box_touches("hand"))
        command = target.copy()
        command[:3] += correction
        world.command_left(world.solve_left(command), float(track.trigger[k]), float(track.neck[k]), float(track.head[k]))
        world.step(steps)
        error = target[:3] - np.asarray(world.grasp_pose()[:3])
        correction = np.clip(correction + feedback * error, -0.05, 0.05)
    t = len(frames["parts"])
    return Recording(np.arange(t) / FRAME_HZ, np.array(frames["parts"]), np.array(frames["box"]),
                     np.array(frames["trigger"]), np.array(frames["desk"]), np.array(frames["hand"]))
