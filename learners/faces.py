"""Object faces and the object's horizontal frame: robot-object geometry the models key on.

Conventions (poses as in :mod:`kb.pose`: ``[x, y, z, qx, qy, qz, qw]``, metres, map frame):

* the six faces of an object are named in its own frame (:data:`kb.pose.FACES`): +z ``top``,
  -z ``bottom``, -x ``front``, +x ``back``, +y ``left-side``, -y ``right-side``;
  :func:`canonical_face` also accepts the spellings ``left`` and ``right`` of earlier records;
* the robot base frame has +x forward and +z up;
* the robot-facing face (RFF) is the face whose outward normal points most nearly toward the
  robot, i.e. against the robot's +x axis; the supporting face (SF) is the face whose outward
  normal points most nearly down, i.e. against the robot's (or the map's) +z axis. Both are
  computed, not learned: the axis is expressed in the object frame and the largest component
  wins (:func:`kb.pose.face_of_vector`, ties to the first axis in x, y, z order);
* the object's horizontal frame has its origin below the object's centre (z dropped), +z up,
  and +x along the horizontal part of the object's +x axis; when that axis is vertical
  (the object lies on its front or back), the horizontal part of its +z axis is used instead.
"""
from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from kb.pose import FACE_NORMALS, FACES, face_of_vector, faces_of_vectors, matrix_from_pose
from learners.errors import InvalidRecord

__all__ = [
    "FACES",
    "FACE_NORMALS",
    "canonical_face",
    "face_of_vector",
    "map_xy_from_object",
    "object_heading",
    "object_xy_from_map",
    "robot_facing_face",
    "robot_facing_faces",
    "supporting_face",
]

# Spellings of earlier records and keys.
_SPELLINGS = {"left": "left-side", "right": "right-side"}

#: Below this horizontal length (of a unit axis) the axis counts as vertical.
_VERTICAL = 1e-6


def canonical_face(name: str) -> str:
    """The face name of :data:`FACES` for ``name``; ``left``/``right`` become ``left-side``/``right-side``.

    Raises
    ------
    InvalidRecord
        If ``name`` names no face.
    """
    face = _SPELLINGS.get(name, name)
    if face not in FACE_NORMALS:
        raise InvalidRecord("a face", f"one of {list(FACES)!r}", name)
    return face


def _rotation(pose: ArrayLike) -> np.ndarray:
    return matrix_from_pose(pose)[:3, :3]


def robot_facing_face(object_pose: ArrayLike, base_pose: ArrayLike) -> str:
    """The face of the object that faces the robot: its normal points against the robot's +x.

    Parameters
    ----------
    object_pose : array-like, shape (7,), the object in the map, metres, x-y-z-w
    base_pose : array-like, shape (7,), the robot base in the map, metres, x-y-z-w

    Returns
    -------
    str, one of :data:`FACES`. An upright object whose +x points the way the robot looks
    shows the robot its ``front``.
    """
    forward = _rotation(base_pose)[:, 0]
    return face_of_vector(-(_rotation(object_pose).T @ forward))


def robot_facing_faces(object_pose: ArrayLike, forward: ArrayLike) -> list[str]:
    """:func:`robot_facing_face` for many robot headings at once.

    Parameters
    ----------
    object_pose : array-like, shape (7,), the object in the map, metres, x-y-z-w
    forward : array-like, shape (n, 3), the robots' +x axes in the map (unit length)

    Returns
    -------
    list of n face names (ties as in :func:`kb.pose.face_of_vector`).
    """
    return faces_of_vectors(-(np.atleast_2d(np.asarray(forward, dtype=np.float64)) @ _rotation(object_pose)))


def supporting_face(object_pose: ArrayLike, base_pose: ArrayLike | None = None) -> str:
    """The face the object rests on: its normal points against "up".

    Parameters
    ----------
    object_pose : array-like, shape (7,), the object in the map, metres, x-y-z-w
    base_pose : array-like, shape (7,), optional
        The robot base in the map; "up" is its +z axis. Without it, "up" is the map's +z.

    Returns
    -------
    str, one of :data:`FACES`; ``bottom`` for an upright object.
    """
    up = np.array([0.0, 0.0, 1.0]) if base_pose is None else _rotation(base_pose)[:, 2]
    return face_of_vector(-(_rotation(object_pose).T @ up))


def object_heading(object_pose: ArrayLike) -> float:
    """Heading of the object's horizontal frame about the map's +z.

    Parameters
    ----------
    object_pose : array-like, shape (7,), the object in the map, metres, x-y-z-w

    Returns
    -------
    float, radians in ``(-pi, pi]``, counter-clockwise from the map's +x: the heading of the
    object's +x axis, or of its +z axis when +x is vertical (see the module docstring).
    """
    r = _rotation(object_pose)
    axis = r[:, 0] if math.hypot(r[0, 0], r[1, 0]) >= _VERTICAL else r[:, 2]
    yaw = math.atan2(axis[1], axis[0])
    # atan2 gives -pi for a -0.0 y component; keep the documented half-open range.
    return math.pi if yaw <= -math.pi else yaw


def object_xy_from_map(object_pose: ArrayLike, points: ArrayLike) -> np.ndarray:
    """Positions in the object's horizontal frame of positions on the map's floor plane.

    Parameters
    ----------
    object_pose : array-like, shape (7,), the object in the map, metres, x-y-z-w
    points : array-like, shape (2,) or (n, 2), map x, y, metres

    Returns
    -------
    ndarray, same shape, float64, metres, the object's horizontal frame.
    """
    p = np.asarray(object_pose, dtype=np.float64)
    xy = np.asarray(points, dtype=np.float64)
    yaw = object_heading(p)
    c, s = math.cos(yaw), math.sin(yaw)
    d = xy - p[:2]
    # Rotate by -yaw: the transpose of the heading's rotation.
    return np.stack([c * d[..., 0] + s * d[..., 1], -s * d[..., 0] + c * d[..., 1]], axis=-1)


def map_xy_from_object(object_pose: ArrayLike, points: ArrayLike) -> np.ndarray:
    """Map floor-plane positions of positions in the object's horizontal frame.

    Parameters
    ----------
    object_pose : array-like, shape (7,), the object in the map, metres, x-y-z-w
    points : array-like, shape (2,) or (n, 2), x, y in the object's horizontal frame, metres

    Returns
    -------
    ndarray, same shape, float64, map x, y, metres; inverse of :func:`object_xy_from_map`.
    """
    p = np.asarray(object_pose, dtype=np.float64)
    uv = np.asarray(points, dtype=np.float64)
    yaw = object_heading(p)
    c, s = math.cos(yaw), math.sin(yaw)
    return np.stack([c * uv[..., 0] - s * uv[..., 1] + p[0], s * uv[..., 0] + c * uv[..., 1] + p[1]], axis=-1)
