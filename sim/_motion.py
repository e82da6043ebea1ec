"""Pose math and walking paths for the demonstrator (numpy only).

Poses are a position ``p`` (shape (..., 3), metres, map) and a quaternion ``q``
(shape (..., 4), x-y-z-w); ``compose(a, b)`` is ``a ∘ b`` (b expressed in a's frame).
"""
from __future__ import annotations

import heapq
import math
from functools import lru_cache

import numpy as np

__all__ = ["qmul", "qrot", "qconj", "qyaw", "qslerp", "q_from_axes", "compose", "relative", "min_jerk",
           "Grid", "grid_for", "wrap", "smoothstep", "resample", "smooth", "qpitch"]


def qmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product of x-y-z-w quaternions, broadcasting."""
    ax, ay, az, aw = np.moveaxis(np.asarray(a, dtype=float), -1, 0)
    bx, by, bz, bw = np.moveaxis(np.asarray(b, dtype=float), -1, 0)
    return np.stack([aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw,
                     aw * bw - ax * bx - ay * by - az * bz], axis=-1)


def qconj(q: np.ndarray) -> np.ndarray:
    """Inverse of a unit quaternion."""
    q = np.asarray(q, dtype=float)
    return np.concatenate([-q[..., :3], q[..., 3:]], axis=-1)


def qrot(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate vectors ``v`` (..., 3) by unit quaternions ``q`` (..., 4)."""
    q = np.asarray(q, dtype=float)
    v = np.asarray(v, dtype=float)
    u = q[..., :3]
    w = q[..., 3:]
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


def qyaw(yaw) -> np.ndarray:
    """Rotation about +z by ``yaw`` radians (scalar or array)."""
    yaw = np.asarray(yaw, dtype=float)
    z = np.zeros_like(yaw)
    return np.stack([z, z, np.sin(yaw / 2), np.cos(yaw / 2)], axis=-1)


def qpitch(pitch) -> np.ndarray:
    """Rotation about +y by ``pitch`` radians (positive tilts +x downwards)."""
    pitch = np.asarray(pitch, dtype=float)
    z = np.zeros_like(pitch)
    return np.stack([z, np.sin(pitch / 2), z, np.cos(pitch / 2)], axis=-1)


def qslerp(q0: np.ndarray, q1: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Spherical interpolation from ``q0`` to ``q1`` at fractions ``s`` (shape (n,)); returns (n, 4)."""
    q0 = np.asarray(q0, dtype=float)
    q1 = np.asarray(q1, dtype=float)
    d = float(np.dot(q0, q1))
    if d < 0:
        q1, d = -q1, -d
    s = np.asarray(s, dtype=float)[:, None]
    if d > 0.9995:
        q = q0 + s * (q1 - q0)
    else:
        th = math.acos(min(d, 1.0))
        q = (np.sin((1 - s) * th) * q0 + np.sin(s * th) * q1) / math.sin(th)
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def q_from_axes(x: np.ndarray, hint: np.ndarray) -> np.ndarray:
    """The rotation whose x axis is ``x`` and whose z axis is ``hint`` made orthogonal to it."""
    x = np.asarray(x, dtype=float)
    x = x / np.linalg.norm(x)
    h = np.asarray(hint, dtype=float)
    z = h - np.dot(h, x) * x
    if np.linalg.norm(z) < 1e-6:
        z = np.array([0.0, 0.0, 1.0]) if abs(x[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
        z = z - np.dot(z, x) * x
    z = z / np.linalg.norm(z)
    y = np.cross(z, x)
    m = np.stack([x, y, z], axis=1)
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    if tr > 0:
        s = math.sqrt(tr + 1.0) * 2
        q = [(m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, 0.25 * s]
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2]) * 2
        q = [0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s, (m[2, 1] - m[1, 2]) / s]
    elif m[1, 1] > m[2, 2]:
        s = math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2]) * 2
        q = [(m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s, (m[0, 2] - m[2, 0]) / s]
    else:
        s = math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1]) * 2
        q = [(m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s, (m[1, 0] - m[0, 1]) / s]
    q = np.array(q)
    return q / np.linalg.norm(q)


def compose(pa, qa, pb, qb) -> tuple[np.ndarray, np.ndarray]:
    """``a ∘ b``: pose b (given in frame a) in a's parent frame."""
    return np.asarray(pa) + qrot(qa, pb), qmul(qa, qb)


def relative(pa, qa, pb, qb) -> tuple[np.ndarray, np.ndarray]:
    """``a⁻¹ ∘ b``: pose b expressed in frame a."""
    qi = qconj(qa)
    return qrot(qi, np.asarray(pb) - np.asarray(pa)), qmul(qi, qb)


def min_jerk(n: int) -> np.ndarray:
    """Minimum-jerk progress 0 → 1 over ``n`` ticks (the last one reaches 1), shape (n,)."""
    tau = np.arange(1, n + 1) / n
    return tau ** 3 * (10 - 15 * tau + 6 * tau ** 2)


def wrap(a):
    """Angles wrapped to [-pi, pi)."""
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


def smoothstep(x: np.ndarray) -> np.ndarray:
    """3x² - 2x³ on [0, 1]."""
    return x * x * (3 - 2 * x)


def resample(path: np.ndarray, step: float) -> np.ndarray:
    """A polyline (k, 2) resampled every ``step`` metres along its length."""
    seg = np.linalg.norm(np.diff(path, axis=0), axis=1)
    arc = np.concatenate([[0.0], np.cumsum(seg)])
    if arc[-1] < 1e-9:
        return path[:1].repeat(2, axis=0)
    s = np.linspace(0, arc[-1], max(2, int(arc[-1] / step) + 1))
    return np.stack([np.interp(s, arc, path[:, 0]), np.interp(s, arc, path[:, 1])], axis=1)


def smooth(pts: np.ndarray, window: int) -> np.ndarray:
    """Moving average that keeps both ends."""
    pad = window // 2
    ext = np.concatenate([np.repeat(pts[:1], pad, 0), pts, np.repeat(pts[-1:], pad, 0)])
    kernel = np.ones(window) / window
    out = np.stack([np.convolve(ext[:, i], kernel, mode="valid") for i in range(2)], axis=1)
    out[0], out[-1] = pts[0], pts[-1]
    return out


class Grid:
    """Free-floor occupancy of a kitchen for walking: cells closer than ``clearance`` to furniture are blocked."""

    def __init__(self, kitchen, resolution: float = 0.05, clearance: float = 0.25) -> None:
        x0, y0, x1, y1 = kitchen.room
        self.origin = np.array([x0, y0])
        self.res = resolution
        self.nx = int(math.ceil((x1 - x0) / resolution))
        self.ny = int(math.ceil((y1 - y0) / resolution))
        xs = x0 + (np.arange(self.nx) + 0.5) * resolution
        ys = y0 + (np.arange(self.ny) + 0.5) * resolution
        pts = np.stack(np.meshgrid(xs, ys, indexing="ij"), axis=-1)
        dist = np.full((self.nx, self.ny), np.inf)
        for f in kitchen.obstacles():
            uv = f.to_local(pts)
            d = np.hypot(np.maximum(np.abs(uv[..., 0]) - f.size[0] / 2, 0), np.maximum(np.abs(uv[..., 1]) - f.size[1] / 2, 0))
            dist = np.minimum(dist, d)
        self.clearance_map = dist
        self.blocked = dist < clearance

    def cell(self, xy) -> tuple[int, int]:
        """The grid cell of a point (clipped to the grid)."""
        i, j = ((np.asarray(xy) - self.origin) / self.res).astype(int)
        return int(min(max(i, 0), self.nx - 1)), int(min(max(j, 0), self.ny - 1))

    def free(self, xy) -> bool:
        """Whether a point lies on free floor."""
        return not self.blocked[self.cell(xy)]

    def line_free(self, a, b) -> bool:
        """Whether the straight segment a-b stays on free floor."""
        a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
        n = max(2, int(np.linalg.norm(b - a) / (self.res / 2)) + 1)
        for s in np.linspace(0, 1, n):
            if self.blocked[self.cell(a + s * (b - a))]:
                return False
        return True

    def path(self, a, b) -> np.ndarray:
        """A short collision-free polyline from a to b, shape (k, 2); the end cells may be blocked."""
        a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
        if self.line_free(a, b) or np.linalg.norm(b - a) < 0.1:
            return np.array([a, b])
        start, goal = self.cell(a), self.cell(b)
        blocked = self.blocked.copy()
        blocked[start] = blocked[goal] = False
        best = {start: 0.0}
        parent: dict = {start: None}
        heap = [(0.0, start)]
        steps = [(1, 0, 1.0), (-1, 0, 1.0), (0, 1, 1.0), (0, -1, 1.0),
                 (1, 1, 1.4142), (1, -1, 1.4142), (-1, 1, 1.4142), (-1, -1, 1.4142)]
        while heap:
            _, c = heapq.heappop(heap)
            if c == goal:
                break
            g = best[c]
            for di, dj, w in steps:
                nb = (c[0] + di, c[1] + dj)
                if not (0 <= nb[0] < self.nx and 0 <= nb[1] < self.ny) or blocked[nb]:
                    continue
                ng = g + w
                if ng < best.get(nb, np.inf):
                    best[nb] = ng
                    parent[nb] = c
                    heapq.heappush(heap, (ng + math.hypot(goal[0] - nb[0], goal[1] - nb[1]), nb))
        if goal not in parent:
            raise RuntimeError(f"expected a walkable path from {a.round(2).tolist()} to {b.round(2).tolist()}, found none")
        cells = []
        c = goal
        while c is not None:
            cells.append(c)
            c = parent[c]
        pts = [a] + [self.origin + (np.array(c) + 0.5) * self.res for c in reversed(cells[1:-1])] + [b]
        # Keep only the corners needed for line of sight.
        out = [pts[0]]
        i = 0
        while i < len(pts) - 1:
            j = len(pts) - 1
            while j > i + 1 and not self.line_free(pts[i], pts[j]):
                j -= 1
            out.append(pts[j])
            i = j
        return np.array(out)


@lru_cache(maxsize=16)
def grid_for(kitchen_name: str) -> Grid:
    """The walking grid of a kitchen of :data:`sim.kitchens.KITCHENS` (geometry does not change with renaming)."""
    from sim.kitchens import kitchen

    return Grid(kitchen(kitchen_name))
