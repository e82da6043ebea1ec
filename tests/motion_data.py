"""A tiny synthetic grasp demonstration for the motion model's tests (hand-made, no simulator).

The 20 parts stand still at distinct positions but the left wrist and fingers, which move in a
straight line from 0.2 m behind-above the box to the box in ``frames - 1`` equal steps; the box
stands at (x, y, 0.76). All orientations are the identity.
"""
from __future__ import annotations

import numpy as np

from learners.motion.dataset import BONES, Demonstration

LEFT_HAND = [BONES.index(b) for b in ("wrist_l", "thumb_l", "index_l", "middle_l", "ring_l", "pinky_l")]


def tiny_demo(tag: str = "Teleop_P1_above_0", approach: str = "above", box_xy: tuple[float, float] = (0.3, 0.1),
              frames: int = 12) -> Demonstration:
    """The demonstration described in the module docstring."""
    box = np.array([box_xy[0], box_xy[1], 0.76, 0.0, 0.0, 0.0, 1.0])
    parts = np.zeros((frames, len(BONES), 7))
    parts[:, :, 6] = 1.0
    parts[:, :, 0] = np.arange(len(BONES)) * 0.01
    parts[:, :, 2] = 1.0
    s = np.linspace(0.0, 1.0, frames)
    start = box[:3] + np.array([-0.2, 0.0, 0.2])
    for k in LEFT_HAND:
        parts[:, k, :3] = start + (box[:3] - start) * s[:, None] + np.array([0.0, 0.002 * k, 0.0])
    return Demonstration(tag, approach, tag.split("_")[1], np.arange(frames) / 20.0, parts,
                         np.repeat(box[None], frames, 0))
