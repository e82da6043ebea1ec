"""Motion profiles and walking paths of the demonstrator (numpy only; the pose maths is :mod:`kb.pose`).

Paths are polylines of floor points, shape (k, 2), metres, map frame; angles are radians.
"""
from __future__ import annotations

import heapq
import math
from functools import lru_cache

import numpy as np

from sim.vr.kitchens import Kitchen, kitchen as kitchen_by_name

__all__ = ["min_jerk", "wrap", "smoothstep", "resample", "smooth", "Grid", "grid_for"]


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

    def __init__(self, kitchen: Kitchen, resolution: float = 0.05, clearance: float = 0.25) -> None:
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
    """The walking grid of a kitchen of :data:`sim.vr.kitchens.KITCHENS` (geometry does not change with renaming)."""
    return Grid(kitchen_by_name(kitchen_name))
