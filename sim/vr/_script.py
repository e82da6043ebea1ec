"""The motion script of a demonstration: body, hands, carried objects and gaze, tick by tick.

Ticks are :data:`TICK` seconds apart; the body is ``(x, y, yaw)`` (metres, radians, map);
hand and object poses are position arrays (n, 3), metres, map, and quaternion arrays
(n, 4), x-y-z-w (:mod:`kb.pose`).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from kb.pose import (poses_compose, poses_relative, quaternion_from_axes, quaternion_from_yaw, quaternion_multiply,
                     quaternion_rotate, quaternion_slerp)
from sim.vr.motion import Grid, min_jerk, resample, smooth, smoothstep, wrap
from sim.vr.profile import PROFILE, DemonstratorProfile

__all__ = ["TICK", "Script"]

#: Seconds between raw-log ticks.
TICK = 1.0 / 60.0

#: A position array (n, 3) and a quaternion array (n, 4).
_Track = tuple[np.ndarray, np.ndarray]


@dataclass
class _Block:
    """A run of ticks from tick ``k0``: body (n, 3), gaze point (n, 3), hand and object tracks by name."""

    k0: int
    base: np.ndarray
    look: np.ndarray
    walking: bool
    hands: dict[str, _Track] = field(default_factory=dict)
    objects: dict[str, _Track] = field(default_factory=dict)


class Script:
    """Builds the tick-by-tick motion of body, hands, objects and gaze, phase after phase."""

    def __init__(self, rng: np.random.Generator, grid: Grid, objects: dict[str, tuple[np.ndarray, np.ndarray]],
                 base: np.ndarray, eye: float, profile: DemonstratorProfile = PROFILE) -> None:
        self.rng = rng
        self.grid = grid
        self.k = 0
        self.base = base.astype(float)                    # x, y, yaw
        self.eye = eye
        z_rest = eye - 0.83
        self.rest = {h: (np.array([0.08, s * 0.24, z_rest]),
                         quaternion_from_axes(np.array([0.25, 0.0, -1.0]), np.array([1.0, 0.0, 0.0])))
                     for h, s in (("right", -1.0), ("left", 1.0))}
        self.offset = dict(self.rest)                     # wrist pose in the body frame, per hand
        self.objects = {n: (p.copy(), q.copy()) for n, (p, q) in objects.items()}
        self.attached: dict[str, tuple[str, np.ndarray, np.ndarray] | None] = {"right": None, "left": None}
        self.look = np.zeros(3)
        self.blocks: list[_Block] = []
        self.tremor = {h: (rng.uniform(*profile.tremor_phase, (2, 3)), rng.uniform(*profile.tremor_frequency, 3))
                       for h in ("right", "left")}
        self.last_hand = {h: self._body_to_world(self.base, *self.offset[h]) for h in ("right", "left")}

    # -- helpers
    @staticmethod
    def _body_to_world(base: np.ndarray, p: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        qb = quaternion_from_yaw(base[2])
        return poses_compose(np.array([base[0], base[1], 0.0]), qb, p, q)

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
        block = _Block(self.k, bases, np.tile(self.look, (n, 1)), walking)
        for h in ("right", "left"):
            if h in hands:
                p, q = hands[h]
            else:
                if h in offsets:
                    p_off, q_off = offsets[h]
                else:
                    p_off, q_off = np.tile(self.offset[h][0], (n, 1)), np.tile(self.offset[h][1], (n, 1))
                qb = quaternion_from_yaw(bases[:, 2])
                p = np.stack([bases[:, 0], bases[:, 1], np.zeros(n)], axis=1) + quaternion_rotate(qb, p_off)
                q = quaternion_multiply(qb, q_off)
            if self.attached[h] is None:
                p = p + self._tremor(h, ks)
            block.hands[h] = (p, q)
            self.last_hand[h] = (p[-1].copy(), q[-1].copy())
            att = self.attached[h]
            if att is not None:
                name, rp, rq = att
                op, oq = p + quaternion_rotate(q, np.tile(rp, (n, 1))), quaternion_multiply(q, np.tile(rq, (n, 1)))
                block.objects[name] = (op, oq)
                self.objects[name] = (op[-1].copy(), oq[-1].copy())
        for name, (p, q) in self.objects.items():
            if name not in block.objects:
                block.objects[name] = (np.tile(p, (n, 1)), np.tile(q, (n, 1)))
        self.blocks.append(block)
        self.k += n
        self.base = bases[-1].copy()

    def ticks(self, seconds: float) -> int:
        """Ticks in ``seconds`` (at least one)."""
        return max(1, int(round(seconds / TICK)))

    # -- phases
    def hold(self, seconds: float) -> tuple[int, int]:
        """Stand still for ``seconds``; returns the tick range."""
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
        turn = abs(wrap(goal_yaw - self.base[2]))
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
        a = smoothstep(np.clip(t / tau0, 0, 1))
        b = smoothstep(np.clip((t - (duration - min(0.8, duration / 2))) / min(0.8, duration / 2), 0, 1))
        if length < 0.15:
            a = np.zeros(n)
        yaw = self.base[2] + a * wrap(heading - self.base[2])
        yaw = yaw + b * wrap(goal_yaw - yaw)
        yaw = np.unwrap(yaw)
        offsets = {}
        for h, (p1, q1) in (blend or {}).items():
            p0, q0 = self.offset[h]
            w = np.minimum(1.0, min_jerk(self.ticks(blend_s)))
            w = np.concatenate([w, np.ones(max(0, n - len(w)))])[:n]
            offsets[h] = (p0 + w[:, None] * (p1 - p0), quaternion_slerp(q0, q1, w))
            self.offset[h] = (p1, q1)
        self._emit(np.stack([xy[:, 0], xy[:, 1], yaw], axis=1), walking=length > 0.15, offsets=offsets)
        return k0, self.k

    def move_hand(self, hand: str, p1: np.ndarray, q1: np.ndarray, seconds: float) -> tuple[int, int]:
        """Move a hand to a world pose (minimum jerk, slerp) while the body stands."""
        k0 = self.k
        n = self.ticks(seconds)
        p0, q0 = self.last_hand[hand]
        s = min_jerk(n)
        p = p0 + s[:, None] * (p1 - p0)
        q = quaternion_slerp(q0, q1, s)
        self._emit(np.tile(self.base, (n, 1)), {hand: (p, q)})
        qb = quaternion_from_yaw(self.base[2])
        self.offset[hand] = poses_relative(np.array([self.base[0], self.base[1], 0.0]), qb, p1, q1)
        return k0, self.k

    def attach(self, hand: str, name: str) -> None:
        """The object ``name`` moves with ``hand`` from now on, as it is held now."""
        p, q = self.last_hand[hand]
        op, oq = self.objects[name]
        rp, rq = poses_relative(p, q, op, oq)
        self.attached[hand] = (name, rp, rq)

    def release(self, hand: str) -> None:
        """``hand`` lets go of what it holds."""
        self.attached[hand] = None

    def held(self, hand: str) -> tuple[str, np.ndarray, np.ndarray]:
        """What ``hand`` holds: the object's name and its position (3,) and quaternion (4,) in the wrist frame."""
        att = self.attached[hand]
        if att is None:
            raise ValueError(f"expected the {hand!r} hand to hold an object, it holds none")
        return att

    def assemble(self) -> dict:
        """Concatenate the blocks into per-track arrays."""
        out: dict = {"base": np.concatenate([b.base for b in self.blocks]),
                     "look": np.concatenate([b.look for b in self.blocks]),
                     "walking": np.concatenate([np.full(len(b.base), b.walking) for b in self.blocks])}
        for h in ("right", "left"):
            out[h] = (np.concatenate([b.hands[h][0] for b in self.blocks]),
                      np.concatenate([b.hands[h][1] for b in self.blocks]))
        for name in self.objects:
            out[name] = (np.concatenate([b.objects[name][0] for b in self.blocks]),
                         np.concatenate([b.objects[name][1] for b in self.blocks]))
        return out
