"""The 16-DoF hand as the learner reads it: ``ontology/robots/hand16.json``, joint angles from bone poses.

The file is the one source for the hand (the grasp lab builds its URDF from it). A joint's
frame is its parent link's frame moved by the joint's ``origin`` (xyz metres, URDF fixed-axis
roll-pitch-yaw radians); its angle θ is the rotation of the child link's frame relative to
that joint frame about ``axis``: ``R_child = R_parent · R_origin · Rot(axis, θ)``. Bone poses
are the links' frames in the map (``[x, y, z, qx, qy, qz, qw]``, metres, quaternion x-y-z-w).
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from kb.pose import matrix_from_pose, pose_compose, pose_from_matrix, pose_invert
from learners.errors import InvalidModel

__all__ = ["HAND_PATH", "Joint", "Hand", "load_hand", "matrix_from_rpy", "rotvec_from_matrix"]

#: The hand's data file (written by the grasp lab).
HAND_PATH = Path(__file__).resolve().parents[2] / "ontology" / "robots" / "hand16.json"


def matrix_from_rpy(rpy: Sequence[float]) -> np.ndarray:
    """Rotation matrix (3, 3) of URDF roll-pitch-yaw (radians): ``Rz(yaw) · Ry(pitch) · Rx(roll)``."""
    r, p, y = (float(v) for v in rpy)
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def rotvec_from_matrix(r: np.ndarray) -> np.ndarray:
    """Rotation vector (axis · angle, radians, shape (3,)) of a rotation matrix (3, 3)."""
    from scipy.spatial.transform import Rotation

    return np.asarray(Rotation.from_matrix(r).as_rotvec(), dtype=float)


@dataclass(frozen=True)
class Joint:
    """One revolute joint: its links, axis (unit, joint frame), origin (xyz metres, rotation (3, 3)), limits."""

    name: str
    parent: str
    child: str
    axis: tuple[float, float, float]
    origin_rotation: np.ndarray
    limits: tuple[float, float]
    origin_xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def child2parent(self, angle: float) -> np.ndarray:
        """The child link's frame in the parent's (4, 4) at ``angle`` radians."""
        from scipy.spatial.transform import Rotation

        m = np.eye(4)
        m[:3, :3] = self.origin_rotation @ Rotation.from_rotvec(np.asarray(self.axis) * angle).as_matrix()
        m[:3, 3] = self.origin_xyz
        return m


@dataclass(frozen=True)
class Hand:
    """The hand's joints in file order, its palm link, and palm → tool frame (pose, 7)."""

    joints: tuple[Joint, ...]
    palm: str
    tool2palm: tuple[float, ...]
    open: tuple[float, ...]
    preshape: tuple[float, ...]

    @property
    def links(self) -> list[str]:
        """The palm and every joint's child link (the bones a demonstration logs)."""
        return [self.palm] + [j.child for j in self.joints]

    def tool_from_palm(self, palm2map: Sequence[float]) -> list[float]:
        """The tool frame's map pose of a palm map pose (both ``[x, y, z, qx, qy, qz, qw]``)."""
        return pose_compose(palm2map, self.tool2palm)

    def palm_from_tool(self, tool2map: Sequence[float]) -> list[float]:
        """The palm's map pose of a tool frame map pose."""

        return pose_compose(tool2map, pose_invert(self.tool2palm))

    def bone_poses(self, palm2map: Sequence[float], angles: Sequence[float]) -> dict[str, list[float]]:
        """Map poses of the palm and every link at the joint ``angles`` (16, radians) — forward kinematics."""
        frames = {self.palm: matrix_from_pose(palm2map)}
        for j, a in zip(self.joints, angles):
            frames[j.child] = frames[j.parent] @ j.child2parent(float(a))
        return {k: pose_from_matrix(m) for k, m in frames.items()}

    def joint_angles(self, bones: Mapping[str, Sequence[float]]) -> np.ndarray:
        """The 16 joint angles (radians, file order) of the bones' map poses (link name -> pose).

        Raises
        ------
        KeyError
            A joint's parent or child link has no pose in ``bones``.
        """
        out = np.zeros(len(self.joints))
        for k, j in enumerate(self.joints):
            missing = [n for n in (j.parent, j.child) if n not in bones]
            if missing:
                raise KeyError(f"expected poses of the links of joint {j.name!r}, got none for {missing!r}")
            rp = matrix_from_pose(bones[j.parent])[:3, :3]
            rc = matrix_from_pose(bones[j.child])[:3, :3]
            rel = j.origin_rotation.T @ rp.T @ rc
            out[k] = float(rotvec_from_matrix(rel) @ np.asarray(j.axis))
        return out


def _joint(d: Mapping[str, Any]) -> Joint:
    axis = np.asarray(d["axis"], dtype=float)
    axis = axis / np.linalg.norm(axis)
    lo, hi = (float(v) for v in d["limits"])
    x, y, z = (float(v) for v in d["origin"]["xyz"])
    return Joint(str(d["name"]), str(d["parent"]), str(d["child"]), (float(axis[0]), float(axis[1]), float(axis[2])),
                 matrix_from_rpy(d["origin"]["rpy"]), (lo, hi), (x, y, z))


def load_hand(path: str | Path = HAND_PATH) -> Hand:
    """The hand of ``hand16.json``; :class:`InvalidModel` naming the file if a key is missing or wrong."""
    p = Path(path)
    try:
        doc = json.loads(p.read_text())
        joints = tuple(_joint(j) for j in doc["joints"])
        tf = doc["tool_frame"]
        rot = np.eye(4)
        rot[:3, :3] = matrix_from_rpy(tf["rpy"])
        rot[:3, 3] = [float(v) for v in tf["xyz"]]
        tool2palm = tuple(pose_from_matrix(rot))
        hand = Hand(joints, str(doc["palm"]), tool2palm, tuple(float(v) for v in doc["open"]),
                    tuple(float(v) for v in doc["preshape"]))
    except (OSError, ValueError, KeyError, TypeError, ZeroDivisionError) as e:
        raise InvalidModel(str(p), f"expected the hand's joints, palm, tool_frame, open and preshape, got: {e!r}") from None
    if len(hand.open) != len(joints) or len(hand.preshape) != len(joints):
        raise InvalidModel(str(p), f"expected open and preshape of {len(joints)} angles, "
                                   f"got {len(hand.open)} and {len(hand.preshape)}")
    return hand
