"""The base-location heatmaps of the specialisation experiment (:mod:`sim.experiments.specialisation`).

:func:`base_distribution` asks the service where to put the PR2's base to grasp a cup from
the front with a fixed arm and returns the candidates in the cup's frame;
:func:`plot_base_distribution` draws them as a heatmap PNG with the cup and the SinkArea.
Poses are ``[x, y, z, qx, qy, qz, qw]``, metres, map frame.
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import httpx
import numpy as np

from sim.experiments._plots import pyplot, save_png
from sim.experiments.specialisation import KITCHEN, ROBOT, SpecialisationError, surface_pose
from sim.vr.kitchens import kitchen as kitchen_by_name
from sim.vr.objects import OBJECTS

__all__ = ["HEATMAP_CUP", "base_distribution", "heatmap_cup_pose", "plot_base_distribution"]


#: The heatmap's cup: on the SinkArea 0.15 m behind its front edge, in the middle, front facing the robot.
HEATMAP_CUP = ("SinkArea", 0.15, 0.0, math.pi)


def heatmap_cup_pose(kitchen: str = KITCHEN) -> list[float]:
    """The pose of the heatmap's cup (:data:`HEATMAP_CUP`), metres, map."""
    surface, back, v, yaw = HEATMAP_CUP
    piece = kitchen_by_name(kitchen).surface(surface)
    return surface_pose(piece, "Cup", piece.size[0] / 2 - back, v, yaw)


def _cup_frame(object_pose: Sequence[float], xy: np.ndarray) -> np.ndarray:
    """Map points (n, 2) in the object's horizontal frame (its yaw only)."""
    qz, qw = object_pose[5], object_pose[6]
    yaw = 2 * math.atan2(qz, qw)
    c, s = math.cos(yaw), math.sin(yaw)
    d = np.asarray(xy, dtype=float) - np.asarray(object_pose[:2], dtype=float)
    return np.stack([d[:, 0] * c + d[:, 1] * s, -d[:, 0] * s + d[:, 1] * c], axis=-1)


def base_distribution(client: Any, source: str, *, object_pose: Sequence[float] | None = None, arm: str = "right",
                      grasp: str = "front", samples: int = 1000, seeds: Sequence[int] = (0,),
                      base_pose: Sequence[float] | None = None, kitchen: str = KITCHEN) -> np.ndarray:
    """Base locations the service gives for grasping a cup, as rows ``(x, y, weight)`` in the
    cup's frame (metres; weight the candidate's score).

    Asks ``base_location_for_grasping`` with ``samples`` per seed, the cup at ``object_pose``
    (default :func:`heatmap_cup_pose`), the ``arm`` and ``grasp``, and the robot standing at
    ``base_pose`` (default 0.75 m in front of the cup, facing it). One request of one sample goes
    first, so that a freshly started service's first-query work does not count against the time
    limit of the large one. Raises :class:`SpecialisationError` when the service does not answer.
    """
    pose = list(object_pose) if object_pose is not None else heatmap_cup_pose(kitchen)
    if base_pose is None:
        yaw = 2 * math.atan2(pose[5], pose[6])  # the cup's front (-x) faces the robot
        bx, by = pose[0] - 0.75 * math.cos(yaw), pose[1] - 0.75 * math.sin(yaw)
        base_pose = [bx, by, 0.0, 0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)]
    points = []
    for i, seed in enumerate(seeds):
        query = {"object_type": "cup", "environment": kitchen, "robot": ROBOT, "source": source, "seed": seed,
                 "samples": samples, "arm": arm, "grasp": grasp,
                 "object_pose": ",".join(repr(float(v)) for v in pose),
                 "base_pose": ",".join(repr(float(v)) for v in base_pose)}
        try:
            if i == 0:  # a fresh service builds its indexes on the first ask: one sample first, answer unused
                client.get("/api/params/base_location_for_grasping", params={**query, "samples": 1})
            resp = client.get("/api/params/base_location_for_grasping", params=query)
        except httpx.HTTPError as e:
            raise SpecialisationError(f"expected the service to answer, got {type(e).__name__}: {e}") from None
        if resp.status_code != 200:
            try:
                why = str(resp.json()["error"]["message"])
            except (ValueError, KeyError, TypeError):
                why = resp.text
            raise SpecialisationError(f"expected base locations ({source}) for a cup grasped {grasp!r} with the "
                                      f"{arm} arm, got HTTP {resp.status_code}: {why.split(' (in goal')[0][:200]}")
        points += [(c["value"][0], c["value"][1], float(c["score"])) for c in resp.json()["candidates"]]
    if not points:
        return np.zeros((0, 3))
    arr = np.asarray(points, dtype=float)
    return np.column_stack([_cup_frame(pose, arr[:, :2]), arr[:, 2]])


def plot_base_distribution(points: np.ndarray, out: Path, title: str, *, object_pose: Sequence[float] | None = None,
                           kitchen: str = KITCHEN, extent: float = 1.2, cell: float = 0.05) -> Path:
    """A heatmap PNG of ``points`` (rows ``(x, y, weight)``, cup frame) on a ``cell``-metre grid
    over ``±extent`` metres, the weights normalised to 1, with the cup and the SinkArea drawn."""
    plt = pyplot()
    from matplotlib.patches import Rectangle

    edges = np.arange(-extent, extent + cell / 2, cell)
    w = points[:, 2] if len(points) else np.zeros(0)
    hist, _, _ = np.histogram2d(points[:, 0] if len(points) else [], points[:, 1] if len(points) else [],
                                bins=[edges, edges], weights=w)
    if hist.sum() > 0:
        hist = hist / hist.sum()
    fig, ax = plt.subplots(figsize=(5.4, 4.4), dpi=120)
    im = ax.imshow(hist.T, origin="lower", extent=(-extent, extent, -extent, extent), cmap="viridis",
                   interpolation="nearest")
    fig.colorbar(im, ax=ax, label="share of the score")
    pose = list(object_pose) if object_pose is not None else heatmap_cup_pose(kitchen)
    piece = kitchen_by_name(kitchen).surface(HEATMAP_CUP[0])
    corners = _cup_frame(pose, piece.footprint())
    ax.fill(corners[:, 0], corners[:, 1], facecolor="none", edgecolor="white", linewidth=1.2, label=piece.cls)
    d, wd = OBJECTS["Cup"].size[:2]
    ax.add_patch(Rectangle((-d / 2, -wd / 2), d, wd, facecolor="tab:red", edgecolor="white"))
    ax.annotate("front", (-d / 2, 0), (-0.35, 0.0), color="white", fontsize=7, va="center",
                arrowprops={"arrowstyle": "-", "color": "white"})
    ax.set_xlim(-extent, extent)
    ax.set_ylim(-extent, extent)
    ax.set_xlabel("x in the cup's frame (m)")
    ax.set_ylabel("y in the cup's frame (m)")
    ax.set_title(title, fontsize=9)
    ax.set_aspect("equal")
    fig.tight_layout()
    return save_png(fig, out)
