"""Training records: one fetching or delivering attempt of the robot, as plain data.

A record holds what the feature extractor derives from a robot episode for one action: the
object type, the arm, the grasp, the robot-facing and supporting faces, the robot base
position relative to the object and whether the action succeeded. Delivering is recorded as
reverse fetching: the faces and the relative position are those of the placing pose.

Positions are metres in the object's horizontal frame (:mod:`learners.faces`); object types
are lower-case class names (``"bowl"`` for ``knowrob:Bowl``).
"""
from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import asdict, dataclass
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from learners.errors import InvalidRecord
from learners.faces import (
    canonical_face,
    object_xy_from_map,
    robot_facing_face,
    supporting_face,
)

__all__ = ["Attempt", "ComboKey", "unique_records"]


class ComboKey(NamedTuple):
    """The combination a base-location model is trained for: object type x grasp x RFF x SF x arm."""

    object_type: str
    grasp: str
    rff: str
    sf: str
    arm: str

    def __str__(self) -> str:
        return "/".join(self)

    @classmethod
    def parse(cls, text: str) -> ComboKey:
        """The key of its text form ``type/grasp/rff/sf/arm`` (``"cup/front/front/bottom/left"``)."""
        parts = text.split("/")
        if len(parts) != 5:
            raise InvalidRecord("a combination key", "of the form type/grasp/rff/sf/arm", text)
        return cls.of(*parts)

    @classmethod
    def of(cls, object_type: str, grasp: str, rff: str, sf: str, arm: str) -> ComboKey:
        """The key with its names normalised (lower-case type, canonical faces)."""
        return cls(_name("object_type", object_type).lower(), _name("grasp", grasp),
                   canonical_face(rff), canonical_face(sf), _name("arm", arm))


def _name(field: str, value: object) -> str:
    if not isinstance(value, str) or not value or "/" in value:
        raise InvalidRecord(field, "a non-empty name without '/'", value)
    return value


@dataclass(frozen=True)
class Attempt:
    """One attempt of the robot to fetch (or deliver) an object.

    Attributes
    ----------
    object_type : lower-case class name, e.g. ``"cup"``
    arm : ``"left"`` or ``"right"`` (any name is accepted)
    grasp : ``"top"``, ``"front"``, ``"back"``, ``"left-side"``, ``"right-side"``, ``"handle"``
    rff, sf : robot-facing and supporting face, one of :data:`learners.faces.FACES`
    x, y : float, metres, the robot base position in the object's horizontal frame
    success : whether the action succeeded
    episode : id of the episode the attempt comes from (``""`` if unknown)
    """

    object_type: str
    arm: str
    grasp: str
    rff: str
    sf: str
    x: float
    y: float
    success: bool
    episode: str = ""

    def __post_init__(self) -> None:
        key = ComboKey.of(self.object_type, self.grasp, self.rff, self.sf, self.arm)
        object.__setattr__(self, "object_type", key.object_type)
        object.__setattr__(self, "rff", key.rff)
        object.__setattr__(self, "sf", key.sf)
        for field in ("x", "y"):
            value = getattr(self, field)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise InvalidRecord(field, "a finite number of metres", value)
            object.__setattr__(self, field, float(value))
        if not isinstance(self.success, bool):
            raise InvalidRecord("success", "a bool", self.success)
        if not isinstance(self.episode, str):
            raise InvalidRecord("episode", "a string", self.episode)

    @property
    def key(self) -> ComboKey:
        """The combination this attempt belongs to."""
        return ComboKey(self.object_type, self.grasp, self.rff, self.sf, self.arm)

    @property
    def distance(self) -> float:
        """Horizontal distance between the robot base and the object, metres."""
        return math.hypot(self.x, self.y)

    @classmethod
    def from_poses(
        cls,
        object_type: str,
        arm: str,
        grasp: str,
        object_pose: ArrayLike,
        base_pose: ArrayLike,
        success: bool,
        episode: str = "",
    ) -> Attempt:
        """The attempt with faces and relative position computed from two map poses.

        Parameters
        ----------
        object_pose, base_pose : array-like, shape (7,), map, metres, x-y-z-w; the object and
            the robot base at the start of the action
        """
        x, y = object_xy_from_map(object_pose, np.asarray(base_pose, dtype=np.float64)[:2])
        return cls(object_type, arm, grasp, robot_facing_face(object_pose, base_pose),
                   supporting_face(object_pose, base_pose), float(x), float(y), bool(success), episode)

    def to_dict(self) -> dict[str, Any]:
        """The attempt as a JSON-ready dict."""
        return asdict(self)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Attempt:
        """The attempt of a dict with the field names as keys (``episode`` optional)."""
        try:
            return cls(data["object_type"], data["arm"], data["grasp"], data["rff"], data["sf"],
                       data["x"], data["y"], data["success"], data.get("episode", ""))
        except KeyError as exc:
            raise InvalidRecord("a record", f"a mapping with the key {exc.args[0]!r}", dict(data)) from None


def unique_records(*groups: Iterable[Attempt]) -> list[Attempt]:
    """The records of all groups in order, each exactly equal record kept once."""
    seen: set[Attempt] = set()
    out: list[Attempt] = []
    for group in groups:
        for record in group:
            if record not in seen:
                seen.add(record)
                out.append(record)
    return out
