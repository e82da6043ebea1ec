"""The one module that imports pybullet: boxes in a DIRECT-mode world and proximity checks.

Poses are ``[x, y, z, qx, qy, qz, qw]`` (metres, map frame; PyBullet uses the
same x-y-z-w quaternion order, so no conversion is needed).
"""
from __future__ import annotations

from typing import Sequence

import numpy as np

__all__ = ["BoxWorld", "require_pybullet", "contact_flags", "contact_runs"]


def require_pybullet():
    """The pybullet module; ImportError naming the package to install if it is missing."""
    try:
        import pybullet
    except ImportError as e:  # pragma: no cover - the venv has it
        raise ImportError("sim needs PyBullet: pip install pybullet==3.2.7 (Python 3.11, x86_64 wheels)") from e
    return pybullet


class BoxWorld:
    """A physics client in DIRECT mode holding static boxes that are moved by hand.

    No dynamics is stepped: bodies are placed with ``resetBasePositionAndOrientation``
    and proximity is read with ``getClosestPoints``.
    """

    def __init__(self) -> None:
        self._p = require_pybullet()
        self.client = self._p.connect(self._p.DIRECT)

    def add_box(self, size: Sequence[float], pose: Sequence[float]) -> int:
        """A box of ``size`` (depth, width, height, metres) at ``pose``; returns its body id."""
        p = self._p
        shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=[s / 2 for s in size], physicsClientId=self.client)
        return p.createMultiBody(baseMass=0, baseCollisionShapeIndex=shape, basePosition=list(pose[:3]),
                                 baseOrientation=list(pose[3:]), physicsClientId=self.client)

    def move(self, body: int, pose: Sequence[float]) -> None:
        """Place ``body`` at ``pose``."""
        self._p.resetBasePositionAndOrientation(body, list(pose[:3]), list(pose[3:]), physicsClientId=self.client)

    def near(self, a: int, b: int, distance: float) -> bool:
        """Whether bodies ``a`` and ``b`` are closer than ``distance`` metres (or penetrate)."""
        return bool(self._p.getClosestPoints(a, b, distance, physicsClientId=self.client))

    def close(self) -> None:
        """Disconnect the client."""
        if self.client is not None:
            self._p.disconnect(physicsClientId=self.client)
            self.client = None

    def __enter__(self) -> "BoxWorld":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _aabb_half(q: np.ndarray, size) -> np.ndarray:
    """World AABB half extents of boxes of ``size`` rotated by quaternions (T, 4)."""
    h = np.asarray(size, dtype=float) / 2
    x, y, z, w = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    r = np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1)], 1)
    return np.abs(r) @ h


def contact_flags(tracks: dict[str, tuple[np.ndarray, np.ndarray, tuple]], statics: list[tuple[str, tuple, list]],
                  hands: list[str], objects: list[str], distance: float) -> dict[tuple[str, str], np.ndarray]:
    """Per (object, other) pair in contact at some tick: a boolean per tick.

    ``tracks``: name -> (positions (T, 3), quaternions (T, 4), box size) of the moving boxes;
    ``statics``: (name, size, pose) of fixed boxes; each object is checked against every
    static box and every hand. Bodies closer than ``distance`` metres are in contact
    (``getClosestPoints``); an AABB test skips pairs that are far apart."""
    n = len(next(iter(tracks.values()))[0])
    result: dict[tuple[str, str], np.ndarray] = {}
    with BoxWorld() as world:
        bodies = {}
        for name, (p, q, size) in tracks.items():
            bodies[name] = world.add_box(size, [*p[0], *q[0]])
        for name, size, pose in statics:
            bodies[name] = world.add_box(size, pose)
        placed = {name: -1 for name in tracks}
        half = {name: _aabb_half(q, size) for name, (p, q, size) in tracks.items()}
        # (object, other, the other's track name if it moves, its centre and AABB half
        # extents: (3,) for a static box, (T, 3) for a hand)
        pairs: list[tuple[str, str, str | None, np.ndarray, np.ndarray]] = []
        for o in objects:
            for name, size, pose in statics:
                fp = np.asarray(pose, dtype=float)
                pairs.append((o, name, None, fp[:3], _aabb_half(fp[None, 3:], size)[0]))
            for h in hands:
                pairs.append((o, h, h, tracks[h][0], half[h]))
        for o, other, moving, fc, fh in pairs:
            po, qo, _ = tracks[o]
            gap = np.abs(po - fc) - half[o] - fh
            candidates = np.flatnonzero((gap <= distance + 1e-3).all(axis=1))
            flags = np.zeros(n, dtype=bool)
            for i in candidates.tolist():
                for name in (o, moving) if moving else (o,):
                    if placed[name] != i:
                        p, q, _ = tracks[name]
                        world.move(bodies[name], [*p[i], *q[i]])
                        placed[name] = i
                flags[i] = world.near(bodies[o], bodies[other], distance)
            if flags.any():
                result[(o, other)] = flags
    return result


def contact_runs(flags: np.ndarray, max_gap: int = 3) -> list[tuple[int, int]]:
    """Contact intervals as (first tick, first tick after) with gaps shorter than ``max_gap`` ticks merged."""
    idx = np.flatnonzero(flags)
    if not len(idx):
        return []
    runs = []
    start = prev = int(idx[0])
    for i in idx[1:].tolist():
        if i - prev > max_gap:
            runs.append((start, prev + 1))
            start = i
        prev = i
    runs.append((start, prev + 1))
    return runs
