"""The baselines of the predictive motion model, with the same knowledge (the training demonstrations).

* :func:`replay`: the training demonstration of the same approach whose box stood nearest to
  the new box, played as it was recorded.
* :func:`dmp`: that demonstration's left-wrist path as a Cartesian DMP (movement-primitives'
  ``CartesianDMP``, 20 weights per dimension), its goal moved by the box's displacement, so
  that the motion ends where the demonstration's would relative to the box; the other parts
  (fingers included) keep the demonstration's orientations and move rigidly with the wrist.

Frames are (T, 147): the 20 parts' poses then the box's, ``[x, y, z, qx, qy, qz, qw]``,
metres, map (:mod:`learners.motion.dataset`).
"""
from __future__ import annotations

from typing import Sequence

import numpy as np

from learners.errors import MissingDependency
from learners.motion.dataset import BONES, FRAME_HZ, Demonstration

__all__ = ["dmp", "nearest", "replay"]

_WRIST = BONES.index("wrist_l") * 7
_LEFT_HAND = [BONES.index(b) for b in ("wrist_l", "thumb_l", "index_l", "middle_l", "ring_l", "pinky_l")]
_BOX = len(BONES) * 7


def nearest(demos: Sequence[Demonstration], box_pose: Sequence[float], approach: str) -> Demonstration:
    """The demonstration of ``approach`` whose box started nearest (horizontally) to ``box_pose``."""
    same = [d for d in demos if d.approach == approach]
    if not same:
        raise ValueError(f"expected a training demonstration from {approach!r}, got none")
    target = np.asarray(box_pose[:2], dtype=float)
    return min(same, key=lambda d: (float(np.linalg.norm(d.box[0, :2] - target)), d.tag))


def replay(demos: Sequence[Demonstration], box_pose: Sequence[float], approach: str) -> np.ndarray:
    """The nearest demonstration's frames, unchanged but for the box's start pose."""
    frames = nearest(demos, box_pose, approach).frames.copy()
    frames[0, _BOX:] = np.asarray(box_pose, dtype=float)
    return frames


def dmp(demos: Sequence[Demonstration], box_pose: Sequence[float], approach: str, weights: int = 20) -> np.ndarray:
    """The nearest demonstration generalised to ``box_pose`` by a Cartesian DMP of its left wrist."""
    try:
        from movement_primitives.dmp import CartesianDMP
    except ImportError as e:  # pragma: no cover - the venv has it
        raise MissingDependency("movement-primitives", "the DMP baseline") from e
    demo = nearest(demos, box_pose, approach)
    frames = demo.frames.copy()
    n = len(frames)
    t = np.arange(n) / FRAME_HZ
    wrist = frames[:, _WRIST:_WRIST + 7]
    y = np.hstack([wrist[:, :3], wrist[:, 6:7], wrist[:, 3:6]])  # w-first quaternions for pytransform3d
    model = CartesianDMP(execution_time=float(t[-1]), dt=1.0 / FRAME_HZ, n_weights_per_dim=weights)
    model.imitate(t, y)
    shift = np.zeros(7)
    shift[:3] = np.asarray(box_pose[:3], dtype=float) - demo.box[0, :3]
    model.configure(start_y=y[0], goal_y=y[-1] + shift)
    _, out = model.open_loop()
    out = np.asarray(out)[:n]
    if len(out) < n:
        out = np.vstack([out, np.repeat(out[-1:], n - len(out), 0)])
    moved = out[:, :3] - wrist[:, :3]
    for k in _LEFT_HAND:
        frames[:, k * 7:k * 7 + 3] += moved
    frames[:, _WRIST + 3:_WRIST + 7] = np.hstack([out[:, 4:7], out[:, 3:4]])
    frames[0, _BOX:] = np.asarray(box_pose, dtype=float)
    return frames
