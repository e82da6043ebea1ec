"""Object models of the breakfast items the demonstrator (and the robot) handle.

Conventions (shared with :mod:`sim.vr.kitchens` and the KB's queries):

* an object's pose is the centre of its bounding box; ``size`` is
  ``(depth, width, height)`` in metres along the object's own x, y, z
  (``knowrob:depthOfObject``/``widthOfObject``/``heightOfObject``);
* object faces, in the object's frame (:data:`kb.pose.FACES`): +z ``top``, -z ``bottom``,
  -x ``front``, +x ``back``, +y ``left-side``, -y ``right-side``. A person puts an object
  down with its +x pointing roughly away from where they stand, so ``front`` faces them;
* a grasp named after a face puts the wrist on that face's side: the
  largest-magnitude component of the wrist position expressed in the object
  frame identifies the face (:func:`kb.pose.face_of_vector`). The cup's ``handle``
  grasp puts the wrist on the handle's face (``right-side``, -y).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from kb.pose import FACE_NORMALS, FACES

__all__ = ["FACES", "ObjectModel", "OBJECTS", "object_model"]


@dataclass(frozen=True)
class ObjectModel:
    """A graspable object class.

    Attributes
    ----------
    cls : KnowRob class local name (``"Bowl"``).
    size : (depth, width, height), metres, bounding box; the frame origin is its centre.
    handle_face : the face a handle sticks out of, or None.
    grasps : grasp name -> probability a human uses it (sums to 1). Grasp names are
        faces, plus ``"handle"`` for objects with a handle.
    """

    cls: str
    size: tuple[float, float, float]
    handle_face: str | None
    grasps: dict[str, float] = field(default_factory=dict)

    def grasp_face(self, grasp: str) -> str:
        """The face a grasp puts the wrist on (``"handle"`` -> :attr:`handle_face`)."""
        if grasp == "handle":
            if self.handle_face is None:
                raise ValueError(f"expected a grasp of {sorted(self.grasps)!r} for {self.cls}, got 'handle'")
            return self.handle_face
        if grasp not in FACE_NORMALS:
            raise ValueError(f"expected a grasp among {sorted(self.grasps)!r}, got {grasp!r}")
        return grasp

    def face_normal(self, face: str) -> np.ndarray:
        """Outward unit normal of ``face`` in the object frame, shape (3,)."""
        return np.array(FACE_NORMALS[face])

    @property
    def radius(self) -> float:
        """Radius of the footprint's circumscribed circle, metres."""
        return float(np.hypot(self.size[0], self.size[1]) / 2)


#: The objects of the breakfast table-setting task (plus a fork).
OBJECTS: dict[str, ObjectModel] = {
    "Bowl": ObjectModel("Bowl", (0.16, 0.16, 0.07), None,
                        {"top": 0.8, "front": 0.1, "left-side": 0.05, "right-side": 0.05}),
    # Width includes the handle on the -y face.
    "Cup": ObjectModel("Cup", (0.085, 0.115, 0.095), "right-side",
                       {"handle": 0.45, "top": 0.3, "front": 0.15, "left-side": 0.1}),
    "Spoon": ObjectModel("Spoon", (0.16, 0.035, 0.02), None, {"top": 0.85, "front": 0.15}),
    "Fork": ObjectModel("Fork", (0.18, 0.03, 0.02), None, {"top": 0.9, "front": 0.1}),
}


def object_model(cls: str) -> ObjectModel:
    """The model of an object class; ValueError listing the classes for an unknown one."""
    try:
        return OBJECTS[cls]
    except KeyError:
        raise ValueError(f"expected an object class among {sorted(OBJECTS)!r}, got {cls!r}") from None
