"""The robot bodies' constants, read from their data files ``ontology/robots/<name>.json``.

The files are read as data, by path (:data:`ROBOTS_DIR`): ``sim`` does not import
``ontology``. Their README gives each key's unit and meaning; the knowledge base turns the
same files into its ``robot_body/2`` facts.
"""
from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

__all__ = ["ARMS", "ARM_JOINTS", "ROBOTS_DIR", "InvalidRobotFile", "RobotSpec", "load_robot", "load_robots"]

#: The arm names, left first.
ARMS = ("left", "right")
#: The arm joints of both robots, shoulder to wrist (prefixed ``l_``/``r_`` in the URDFs).
ARM_JOINTS = ("shoulder_pan", "shoulder_lift", "upper_arm_roll", "elbow_flex", "forearm_roll", "wrist_flex",
              "wrist_roll")
#: The robot bodies' data files, ``<name>.json`` (read as data: ``sim`` does not import ``ontology``).
ROBOTS_DIR = Path(__file__).resolve().parents[2] / "ontology" / "robots"


def _mirror(q: Sequence[float]) -> tuple[float, ...]:
    """The right arm's configuration mirroring a left arm's (pan and rolls change sign)."""
    return tuple(-v if i in (0, 2, 4, 6) else v for i, v in enumerate(q))


@dataclass(frozen=True)
class RobotSpec:
    """A robot body and the constants the knowledge base reasons with, from its data file.

    The fields are the keys of ``ontology/robots/<name>.json`` (their README gives each
    one's meaning); all lengths are metres, floor distances horizontal from the base's
    footprint centre.

    Attributes
    ----------
    name : ``"pr2"`` or ``"boxy"``.
    urdf : the body's URDF file in ``sim/models/``.
    footprint : (length, width) of the base, full sizes, metres, along its x and y.
    vr_base_offset : how far the base is moved back from a person's head pose
        projected on the floor, metres.
    reach : (min, max) heuristic reach ring, metres, base centre to a target.
    grasp_distance : (min, max) base-to-target distances at which the arms grasp and
        place over a counter, metres (measured by bench/bench_reach.py).
    arm_length : distance from the shoulder (lift joint) to the tool frame with the arm
        straight, metres.
    arm_shift : how far aside of the target a base for one given arm stands, metres.
    camera_height : camera height above the floor at the default torso height, metres.
    max_perception_distance : farthest an object is seen from the camera, metres.
    field_of_view : (horizontal, vertical) opening angles of the camera, radians (the
        file has degrees).
    torso_default : torso lift the robot works at, metres (0 for a fixed torso).
    park : left arm's parking configuration (the right arm's mirrors it), radians.
    rest : left arm's IK rest configuration (preferred posture), radians.
    arms : the arms, ``("left", "right")``.
    grasps : the grasps the body's grippers can do.
    """

    name: str
    urdf: str
    footprint: tuple[float, float]
    vr_base_offset: float
    reach: tuple[float, float]
    grasp_distance: tuple[float, float]
    arm_length: float
    arm_shift: float
    camera_height: float
    max_perception_distance: float
    field_of_view: tuple[float, float]
    torso_default: float
    park: tuple[float, ...]
    rest: tuple[float, ...]
    arms: tuple[str, ...]
    grasps: tuple[str, ...]

    @property
    def footprint_radius(self) -> float:
        """Radius of the footprint's circumscribed circle, metres."""
        return math.hypot(self.footprint[0] / 2, self.footprint[1] / 2)

    def arm_configuration(self, arm: str, left: Sequence[float]) -> tuple[float, ...]:
        """A left-arm configuration as the configuration of ``arm``."""
        return tuple(left) if arm == "left" else _mirror(left)


class InvalidRobotFile(ValueError):
    """A robot body's data file lacks a key or has a value of the wrong kind.

    Attributes
    ----------
    path : the file.
    key : the offending key (``""`` for the file as a whole).
    value : the value that came.
    """

    def __init__(self, path: Path, key: str, expected: str, value: object) -> None:
        self.path = path
        self.key = key
        self.value = value
        where = f"{key} in {path}" if key else str(path)
        super().__init__(f"expected {where} to be {expected}, got {value!r}")


class _Missing:
    """The value of a key a file lacks."""

    def __repr__(self) -> str:
        return "no such key"


def _numbers(value: object, n: int) -> tuple[float, ...] | None:
    """``value`` as a tuple of ``n`` floats, or None if it is not a list of ``n`` numbers."""
    if not isinstance(value, list) or len(value) != n:
        return None
    if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
        return None
    return tuple(float(v) for v in value)


#: The keys of a robot body's file, in the files' order, and the kind of each one's value.
_KINDS = {"name": "string", "urdf": "string", "footprint": "pair", "vr_base_offset": "number", "reach": "pair",
          "grasp_distance": "pair", "arm_length": "number", "arm_shift": "number", "camera_height": "number",
          "max_perception_distance": "number", "field_of_view": "pair", "torso_default": "number",
          "park": "joints", "rest": "joints", "arms": "strings", "grasps": "strings"}
_EXPECTED = {"string": "a string", "number": "a number", "pair": "two numbers", "joints": "7 numbers (radians)",
             "strings": "a list of strings"}


def _value(kind: str, value: object) -> object:
    """``value`` read as a value of ``kind`` (numbers as floats, lists as tuples), or None if it is not one."""
    if kind == "string":
        return value if isinstance(value, str) else None
    if kind == "strings":
        if isinstance(value, list) and all(isinstance(v, str) for v in value):
            return tuple(value)
        return None
    if kind == "number":
        one = _numbers([value], 1)
        return one[0] if one else None
    return _numbers(value, 2 if kind == "pair" else len(ARM_JOINTS))


def load_robot(path: Path) -> RobotSpec:
    """The :class:`RobotSpec` of one robot body's data file (``<name>.json``).

    Raises
    ------
    InvalidRobotFile
        If the file is no JSON object, has an unknown key or lacks one, a value is not of
        its key's kind, or ``name`` is not the file's name; the error names the file and key.
    """
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError) as e:
        raise InvalidRobotFile(path, "", "a readable JSON file", str(e)) from e
    if not isinstance(data, dict):
        raise InvalidRobotFile(path, "", "a JSON object", data)
    for key in data:
        if key not in _KINDS:
            raise InvalidRobotFile(path, "", f"an object of the keys {list(_KINDS)!r}", key)
    fields: dict[str, Any] = {}
    for key, kind in _KINDS.items():
        given = data.get(key, _Missing())
        fields[key] = _value(kind, given)
        if fields[key] is None:
            raise InvalidRobotFile(path, key, _EXPECTED[kind], given)
    if fields["name"] != path.stem:
        raise InvalidRobotFile(path, "name", f"the file's name {path.stem!r}", fields["name"])
    fields["field_of_view"] = tuple(math.radians(d) for d in fields["field_of_view"])
    return RobotSpec(**fields)


def _is_hand(path: Path) -> bool:
    """True for a hand's data file (a ``joints`` key, as the grasp lab's hand16.json): not a robot body."""
    try:
        return "joints" in json.loads(path.read_text())
    except (OSError, ValueError, TypeError):
        return False


def load_robots(directory: Path = ROBOTS_DIR) -> dict[str, RobotSpec]:
    """The robot bodies of the data files in ``directory`` by name, in name order (hand files left out)."""
    paths = sorted(p for p in directory.glob("*.json") if not _is_hand(p))
    if not paths:
        raise InvalidRobotFile(directory, "", "a directory of robot files <name>.json", [])
    return {p.stem: load_robot(p) for p in paths}


