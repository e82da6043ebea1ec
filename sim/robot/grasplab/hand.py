"""The 16-DoF hand as data: ``ontology/robots/hand16.json`` read by path (sim/ does not import ontology).

Angles are radians, lengths metres; joint order is the file's (index, middle, ring, thumb;
joints 0-3 each).
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

from kb.pose import pose_from_matrix

__all__ = ["HAND_FILE", "MODELS", "HandSpec", "Skin", "SQUEEZE", "squeeze_depths", "squeezed", "load_hand", "euler_matrix"]

ROOT = Path(__file__).resolve().parents[3]
#: The squeeze: how much further each flexion joint (1, 2, 3: proximal to distal) is driven than
#: the closure, rad; the motors' torque limit sets the force. The operator and the robot both squeeze.
SQUEEZE = {1: 1.0, 2: 0.5, 3: 0.3}
#: The hand's data file.
HAND_FILE = ROOT / "ontology" / "robots" / "hand16.json"
#: The generated URDFs and meshes.
MODELS = ROOT / "sim" / "models"


def euler_matrix(xyz: list[float], rpy: list[float]) -> list[list[float]]:
    """The 4x4 transform of a URDF origin (fixed-axis roll, pitch, yaw; then translation)."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    rot = [[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
           [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
           [-sp, cp * sr, cp * cr]]
    return [rot[0] + [xyz[0]], rot[1] + [xyz[1]], rot[2] + [xyz[2]], [0.0, 0.0, 0.0, 1.0]]


@dataclass(frozen=True)
class Skin:
    """The hand's contact model: spinning friction (m), contact stiffness (N/m) and damping (N s/m), anchors."""

    spinning_friction: float = 0.002
    contact_stiffness: float = 0.0
    contact_damping: float = 0.0
    friction_anchor: bool = False


@dataclass(frozen=True)
class HandSpec:
    """What the lab needs of the hand: joint and link names, limits, the palm→tool pose.

    Attributes
    ----------
    joints, links : the 16 joint names and their child links (the logged bones), file order.
    limits : (lower, upper) per joint, rad. open, preshape : 16 angles, rad.
    palm : the palm link's name. tool2palm : the tool frame in the palm frame, a pose.
    effort : the finger motors' largest torque limit, N m; efforts : per joint, N m. friction : the skin's lateral friction.
    skin : the skin's contact model (``hand16.json``'s ``skin``): spinning friction (m), contact
    stiffness (N/m) and damping (N s/m), friction anchors on or off.
    """

    joints: tuple[str, ...]
    links: tuple[str, ...]
    limits: tuple[tuple[float, float], ...]
    open: tuple[float, ...]
    preshape: tuple[float, ...]
    palm: str
    tool_link: str
    tool2palm: tuple[float, ...]
    effort: float
    efforts: tuple[float, ...]
    friction: float
    urdf: str
    skin: Skin = field(default_factory=lambda: Skin())


def load_hand(path: Path = HAND_FILE) -> HandSpec:
    """The hand of data file ``path``; ValueError naming the key if it is not 16 joints."""
    data: dict[str, Any] = json.loads(path.read_text(encoding="utf-8"))
    joints = data.get("joints")
    if not isinstance(joints, list) or len(joints) != 16:
        raise ValueError(f"expected 16 joints in {path}, got {len(joints) if isinstance(joints, list) else joints!r}")
    tool = data["tool_frame"]
    return HandSpec(
        joints=tuple(j["name"] for j in joints), links=tuple(j["child"] for j in joints),
        limits=tuple((float(j["limits"][0]), float(j["limits"][1])) for j in joints),
        open=tuple(float(v) for v in data["open"]), preshape=tuple(float(v) for v in data["preshape"]),
        palm=str(data["palm"]), tool_link=str(tool["name"]),
        tool2palm=tuple(pose_from_matrix(euler_matrix(tool["xyz"], tool["rpy"]))),
        effort=float(data["effort"]),
        efforts=tuple(float(v) for v in data.get("efforts", [data["effort"]] * 16)), friction=float(data["friction"]), urdf=str(data["urdf"]),
        skin=_skin(data.get("skin", {})))


def _skin(data: dict[str, Any]) -> Skin:
    """The ``skin`` block of the hand's file (defaults: PyBullet's rigid contact)."""
    return Skin(float(data.get("spinning_friction", 0.002)), float(data.get("contact_stiffness", 0.0)),
                float(data.get("contact_damping", 0.0)), bool(data.get("friction_anchor", False)))


def squeeze_depths(hand: HandSpec, scale: float = 1.0) -> list[float]:
    """The squeeze depth per joint (16, rad): ``scale`` times :data:`SQUEEZE` on the flexion joints, 0 elsewhere."""
    return [scale * SQUEEZE.get(int(name.rsplit("_", 1)[1]), 0.0) for name in hand.joints]


def squeezed(hand: HandSpec, closure: Sequence[float], depths: Sequence[float] | None = None) -> list[float]:
    """The squeeze's finger targets: ``closure`` (16, rad) with each flexion joint driven ``depths``
    (16, rad; only the flexion joints' count) further, within its limit; :data:`SQUEEZE` without ``depths``."""
    if depths is not None and len(depths) != len(hand.joints):
        raise ValueError(f"expected {len(hand.joints)} squeeze depths, got {len(depths)}")
    out = [float(v) for v in closure]
    for k, name in enumerate(hand.joints):
        joint = int(name.rsplit("_", 1)[1])
        if joint in SQUEEZE:
            out[k] = min(hand.limits[k][1], out[k] + (SQUEEZE[joint] if depths is None else float(depths[k])))
    return out
