"""Playing a generated motion (frames of 147 values) on the humanoid and judging the grasp.

A frame holds the 20 parts' poses then the box's (``[x, y, z, qx, qy, qz, qw]``, metres,
map; parts in the body's ``parts`` order) at :data:`~sim.robot.humanoid.operator.FRAME_HZ`.
The executor turns frames into a controller :class:`~sim.robot.humanoid.operator.Track`:
the grasp-frame target is the generated ``wrist_l`` pose (the palm's centre) moved along its -z
to the URDF's grasp frame, interpolated to the control rate; the trigger is read from how
far the generated left thumb and index are closed relative to the wrist (pulled fully once
they are closed past 40 % of their range, as a trigger is pulled); neck and head from their
generated orientations. The same controller as the operator's plays it
(:func:`~sim.robot.humanoid.operator.run_track`), with real physics.
"""
from __future__ import annotations

import math

import numpy as np

from kb.pose import quaternion_conjugate, quaternion_multiply, quaternion_rotate, quaternion_slerp
from sim.robot.humanoid.body import HumanoidWorld
from sim.robot.humanoid.demos import lifted
from sim.robot.humanoid.operator import CONTROL_HZ, FRAME_HZ, Recording, Track, run_track

__all__ = ["SETTLE_TICKS", "execute_frames", "track_from_frames"]

#: Control ticks the last command is held after the motion, before success is judged.
SETTLE_TICKS = 30


def _flex(wrist_q: np.ndarray, finger_q: np.ndarray, axis_sign: float) -> np.ndarray:
    rel = np.array([quaternion_multiply(quaternion_conjugate(w), f) for w, f in zip(wrist_q, finger_q)])
    angle = 2 * np.arctan2(axis_sign * rel[:, 1], rel[:, 3])
    return np.asarray((angle + np.pi) % (2 * np.pi) - np.pi)


def track_from_frames(world: HumanoidWorld, frames: np.ndarray, hz: int = FRAME_HZ) -> Track:
    """The controller track that plays ``frames`` (T, 147) given at ``hz`` frames per second."""
    spec = world.spec
    parts = np.asarray(frames, dtype=float)[:, :len(spec.parts) * 7].reshape(len(frames), len(spec.parts), 7)
    idx = {name: k for k, name in enumerate(spec.parts)}
    wrist = parts[:, idx["wrist_l"]]
    wq = wrist[:, 3:] / np.linalg.norm(wrist[:, 3:], axis=1, keepdims=True)
    # The logged wrist is the palm's centre; the grasp frame is grasp_point below the wrist joint.
    offset = np.array([0.0, 0.0, -float(spec.data["hand"]["grasp_point"]) - spec.part_centres()[idx["wrist_l"]][2]])
    grasp = np.hstack([wrist[:, :3] + np.array([quaternion_rotate(q, offset) for q in wq]), wq])
    closed = (_flex(wq, parts[:, idx["thumb_l"], 3:], -1.0) + _flex(wq, parts[:, idx["index_l"], 3:], 1.0)) / 2
    fraction = (closed - spec.finger_open) / (spec.finger_closed - spec.finger_open)
    trigger = np.clip((fraction - 0.25) / 0.15, 0.0, 1.0)
    neck = np.array([_yaw(q) for q in parts[:, idx["neck"], 3:]])
    head = np.array([_pitch(quaternion_multiply(quaternion_conjugate(n), h))
                     for n, h in zip(parts[:, idx["neck"], 3:], parts[:, idx["head"], 3:])])
    per = CONTROL_HZ // hz
    n = (len(frames) - 1) * per + 1
    s = np.arange(n) / per
    i0 = np.minimum(np.floor(s).astype(int), len(frames) - 2)
    u = s - i0
    pos = grasp[i0, :3] * (1 - u)[:, None] + grasp[i0 + 1, :3] * u[:, None]
    quat = np.array([quaternion_slerp(grasp[i, 3:], grasp[i + 1, 3:], [w])[0] for i, w in zip(i0, u)])

    def lerp(v: np.ndarray) -> np.ndarray:
        return v[i0] * (1 - u) + v[i0 + 1] * u

    return Track(np.hstack([pos, quat]), lerp(trigger), lerp(neck), lerp(head), {})


def _yaw(q: np.ndarray) -> float:
    x, y, z, w = q
    return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


def _pitch(q: np.ndarray) -> float:
    x, y, z, w = q
    return math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x))))


def execute_frames(world: HumanoidWorld, frames: np.ndarray, box_pose: np.ndarray,
                   hz: int = FRAME_HZ) -> tuple[Recording, bool]:
    """Play ``frames`` (at ``hz``) with the box at ``box_pose``; the recording and whether the box ends lifted and held."""
    rec = run_track(world, track_from_frames(world, frames, hz), np.asarray(box_pose, dtype=float),
                    settle_ticks=SETTLE_TICKS)
    return rec, lifted(rec)
