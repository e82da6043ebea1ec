"""The approach motion: a DMP learned on the demonstration, generalised to a new start and goal.

``dmp``: a discrete DMP of the tool frame's position (movement-primitives ``DMP``, 3
dimensions, :data:`WEIGHTS` basis functions per dimension) imitates the demonstrated approach
(resampled to :data:`DT` steps over its duration), is configured with the new start and goal
and integrated open loop over the demonstration's duration. ``line`` (the ablation): the
straight line from start to goal over the same duration, uniform in time.

Orientation is not part of the primitive: as in the literature, the hand is turned to the
goal orientation (and its fingers to the pre-shape) first, so every row carries the goal
quaternion. A trajectory is an array of rows ``[t, x, y, z, qx, qy, qz, qw]`` (seconds from the
motion's start; metres, map frame; the tool frame's pose).
"""
from __future__ import annotations

from typing import Sequence, Union

import numpy as np

from learners.shape_grasp._libs import need

Vector = Union[Sequence[float], np.ndarray]

__all__ = ["WEIGHTS", "DT", "MOTIONS", "dmp_positions", "line_positions", "trajectory"]

#: Basis functions per dimension of the DMP.
WEIGHTS = 30
#: Integration and resampling step, seconds.
DT = 0.01
#: The motion generators by name.
MOTIONS = ("dmp", "line")


def _uniform(times: np.ndarray, positions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    t = np.asarray(times, dtype=float) - float(times[0])
    n = max(2, int(round(t[-1] / DT)) + 1)
    grid = np.linspace(0.0, t[-1], n)
    return grid, np.column_stack([np.interp(grid, t, positions[:, k]) for k in range(3)])


def dmp_positions(times: np.ndarray, positions: np.ndarray, start: Vector, goal: Vector
                  ) -> tuple[np.ndarray, np.ndarray]:
    """The DMP of the demonstration (times (M,) s, positions (M, 3) m) from ``start`` to ``goal``.

    Returns times (K,) from 0 and positions (K, 3).

    Raises
    ------
    ValueError
        The demonstration lasts no time or has fewer than two samples.
    """
    if len(times) < 2 or float(times[-1] - times[0]) <= 0:
        raise ValueError(f"expected a demonstrated approach of at least two samples over some time, got {len(times)} "
                         f"samples over {float(times[-1] - times[0]) if len(times) else 0.0} s")
    grid, ys = _uniform(times, np.asarray(positions, dtype=float))
    dmp = need("movement_primitives.dmp", "generalising the demonstrated approach")
    prim = dmp.DMP(n_dims=3, execution_time=float(grid[-1]), dt=DT, n_weights_per_dim=WEIGHTS)
    prim.imitate(grid, ys)
    prim.configure(start_y=np.asarray(start, dtype=float), goal_y=np.asarray(goal, dtype=float))
    t, y = prim.open_loop()
    return np.asarray(t, dtype=float), np.asarray(y, dtype=float)


def line_positions(duration: float, start: Vector, goal: Vector) -> tuple[np.ndarray, np.ndarray]:
    """The straight line from ``start`` to ``goal`` over ``duration`` seconds, uniform in time."""
    n = max(2, int(round(duration / DT)) + 1)
    s = np.linspace(0.0, 1.0, n)[:, None]
    a, b = np.asarray(start, dtype=float), np.asarray(goal, dtype=float)
    return s[:, 0] * duration, a + s * (b - a)


def trajectory(motion: str, times: np.ndarray, positions: np.ndarray, start: Sequence[float],
               goal_pose: Sequence[float], steps: int) -> np.ndarray:
    """``steps`` rows ``[t, x, y, z, qx, qy, qz, qw]`` from ``start`` (3,) to ``goal_pose`` (7,).

    ``times``, ``positions``: the demonstrated approach (already moved into the current map).
    """
    if motion not in MOTIONS:
        raise ValueError(f"expected a motion among {MOTIONS!r}, got {motion!r}")
    goal = np.asarray(goal_pose, dtype=float)
    if motion == "dmp":
        t, y = dmp_positions(times, positions, start, goal[:3])
    else:
        t, y = line_positions(float(times[-1] - times[0]) if len(times) > 1 else 1.0, start, goal[:3])
    out_t = np.linspace(0.0, float(t[-1]), max(2, steps))
    pos = np.column_stack([np.interp(out_t, t, y[:, k]) for k in range(3)])
    quat = np.tile(goal[3:] / np.linalg.norm(goal[3:]), (len(out_t), 1))
    return np.column_stack([out_t, pos, quat])
