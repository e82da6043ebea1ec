"""Pose math: the one place that states and converts the pose convention.

Convention (used by every module of episodic-kb):

* a pose is ``[x, y, z, qx, qy, qz, qw]``;
* ``x, y, z`` are metres in the map frame, which is right-handed, Z up,
  X forward, Y left (ROS);
* the rotation is a unit quaternion in the order x-y-z-w;
* a pose named ``a2b`` maps coordinates in frame ``a`` to frame ``b``
  (``cup2map`` is the cup's pose in the map), so
  ``cup2map = pose_compose(table2map, cup2table)``.

Trajectories (whole arrays of poses) are a position array ``p`` (shape (..., 3),
metres) and a quaternion array ``q`` (shape (..., 4), x-y-z-w); the functions
``quaternion_*`` and ``poses_*`` broadcast over the leading axes.

Every other order or unit goes through one named converter here:
Unreal Engine (centimetres, left-handed, Y right) via :func:`pose_from_unreal`,
w-first quaternions via :func:`quaternion_xyzw_from_wxyz`.

The faces of an object's bounding box are named in the object's frame (:data:`FACES`):
+z ``top``, -z ``bottom``, -x ``front``, +x ``back``, +y ``left-side``, -y ``right-side``.
A direction in that frame points through the face of its component largest in magnitude,
on the side of that component's sign; an exact tie of magnitudes goes to the first axis in
x, y, z order (numpy's ``argmax``). ``face_of_vector/2`` in ``queries/transform.pl`` is the
same rule in Prolog.
"""
from __future__ import annotations

import math
from typing import Sequence

import numpy as np
from numpy.typing import ArrayLike

__all__ = [
    "quaternion_normalise",
    "quaternion_xyzw_from_wxyz",
    "matrix_from_pose",
    "pose_from_matrix",
    "pose_compose",
    "pose_invert",
    "position_from_unreal",
    "quaternion_from_unreal",
    "pose_from_unreal",
    "unreal_from_pose",
    "yaw_from_quaternion",
    "quaternion_multiply",
    "quaternion_conjugate",
    "quaternion_rotate",
    "quaternion_from_yaw",
    "quaternion_from_pitch",
    "quaternion_slerp",
    "quaternion_from_axes",
    "poses_compose",
    "poses_relative",
    "FACES",
    "FACE_NORMALS",
    "face_of_vector",
    "faces_of_vectors",
]

#: Quaternions with a smaller norm carry no rotation and are rejected.
MIN_QUATERNION_NORM = 1e-6


def quaternion_normalise(q: ArrayLike) -> np.ndarray:
    """Scale quaternions to unit length.

    Parameters
    ----------
    q : array-like, shape (4,) or (n, 4), x-y-z-w

    Returns
    -------
    ndarray, same shape, float64, unit norm.

    Raises
    ------
    ValueError
        If a quaternion's norm is below ``MIN_QUATERNION_NORM``.
    """
    a = np.asarray(q, dtype=np.float64)
    if a.shape[-1:] != (4,):
        raise ValueError(f"expected quaternions of shape (..., 4), got shape {a.shape!r}")
    norm = np.linalg.norm(a, axis=-1, keepdims=True)
    if np.any(~(norm >= MIN_QUATERNION_NORM)):
        raise ValueError(f"expected a non-zero quaternion, got {a.tolist()!r}")
    return a / norm


def quaternion_xyzw_from_wxyz(q: ArrayLike) -> np.ndarray:
    """Reorder w-first quaternions (KnowRob map strings, Eigen) to x-y-z-w.

    Parameters
    ----------
    q : array-like, shape (4,) or (n, 4), w-x-y-z

    Returns
    -------
    ndarray, same shape, float64, x-y-z-w.
    """
    a = np.asarray(q, dtype=np.float64)
    return a[..., [1, 2, 3, 0]]


def _rotation_matrix(q: np.ndarray) -> np.ndarray:
    x, y, z, w = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def matrix_from_pose(pose: ArrayLike) -> np.ndarray:
    """Homogeneous transform of a pose.

    Parameters
    ----------
    pose : array-like, shape (7,), ``[x, y, z, qx, qy, qz, qw]``, metres

    Returns
    -------
    ndarray, shape (4, 4), float64; the quaternion is normalised first.
    """
    p = np.asarray(pose, dtype=np.float64)
    if p.shape != (7,):
        raise ValueError(f"expected a pose of shape (7,), got shape {p.shape!r}")
    m = np.eye(4)
    m[:3, :3] = _rotation_matrix(quaternion_normalise(p[3:]))
    m[:3, 3] = p[:3]
    return m


def _quaternion_from_rotation(r: np.ndarray) -> list[float]:
    """The (unnormalised) x-y-z-w quaternion of a 3x3 rotation matrix."""
    # Shepperd's method: branch on the largest diagonal term to avoid
    # dividing by a small number near 180-degree rotations.
    trace = r[0, 0] + r[1, 1] + r[2, 2]
    if trace > 0:
        s = 2.0 * math.sqrt(1.0 + trace)
        return [(r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s, 0.25 * s]
    if r[0, 0] > r[1, 1] and r[0, 0] > r[2, 2]:
        s = 2.0 * math.sqrt(1.0 + r[0, 0] - r[1, 1] - r[2, 2])
        return [0.25 * s, (r[0, 1] + r[1, 0]) / s, (r[0, 2] + r[2, 0]) / s, (r[2, 1] - r[1, 2]) / s]
    if r[1, 1] > r[2, 2]:
        s = 2.0 * math.sqrt(1.0 + r[1, 1] - r[0, 0] - r[2, 2])
        return [(r[0, 1] + r[1, 0]) / s, 0.25 * s, (r[1, 2] + r[2, 1]) / s, (r[0, 2] - r[2, 0]) / s]
    s = 2.0 * math.sqrt(1.0 + r[2, 2] - r[0, 0] - r[1, 1])
    return [(r[0, 2] + r[2, 0]) / s, (r[1, 2] + r[2, 1]) / s, 0.25 * s, (r[1, 0] - r[0, 1]) / s]


def pose_from_matrix(m: ArrayLike) -> list[float]:
    """Pose of a homogeneous transform.

    Parameters
    ----------
    m : array-like, shape (4, 4); the upper-left 3x3 block is a rotation

    Returns
    -------
    list of 7 floats ``[x, y, z, qx, qy, qz, qw]`` with ``qw >= 0``.
    """
    a = np.asarray(m, dtype=np.float64)
    if a.shape != (4, 4):
        raise ValueError(f"expected a matrix of shape (4, 4), got shape {a.shape!r}")
    q = _quaternion_from_rotation(a[:3, :3])
    qn = quaternion_normalise(q)
    if qn[3] < 0:
        qn = -qn
    return [float(v) for v in a[:3, 3]] + [float(v) for v in qn]


def pose_compose(b2c: ArrayLike, a2b: ArrayLike) -> list[float]:
    """The pose ``a2c = b2c · a2b`` (e.g. ``cup2map`` from ``table2map``, ``cup2table``).

    Parameters
    ----------
    b2c, a2b : array-like, shape (7,), metres, x-y-z-w

    Returns
    -------
    list of 7 floats, ``a2c``, with ``qw >= 0``.
    """
    return pose_from_matrix(matrix_from_pose(b2c) @ matrix_from_pose(a2b))


def pose_invert(a2b: ArrayLike) -> list[float]:
    """The inverse pose ``b2a``.

    Parameters
    ----------
    a2b : array-like, shape (7,), metres, x-y-z-w

    Returns
    -------
    list of 7 floats, ``b2a``, with ``qw >= 0``.
    """
    m = matrix_from_pose(a2b)
    inv = np.eye(4)
    inv[:3, :3] = m[:3, :3].T
    inv[:3, 3] = -m[:3, :3].T @ m[:3, 3]
    return pose_from_matrix(inv)


def position_from_unreal(x: float, y: float, z: float) -> tuple[float, float, float]:
    """Map-frame position (metres, right-handed) of an Unreal position (cm, left-handed)."""
    return (x * 0.01, -y * 0.01, z * 0.01)


def quaternion_from_unreal(qx: float, qy: float, qz: float, qw: float) -> tuple[float, float, float, float]:
    """Right-handed x-y-z-w quaternion of an Unreal (left-handed) x-y-z-w quaternion.

    Mirroring the Y axis keeps the angle and maps the rotation axis
    ``(ax, ay, az)`` to ``(-ax, ay, -az)``; this is UConversions' by-value
    FQuat overload.
    """
    return (-qx, qy, -qz, qw)


def pose_from_unreal(pose: ArrayLike) -> np.ndarray:
    """Map-frame poses of Unreal poses.

    Parameters
    ----------
    pose : array-like, shape (7,) or (n, 7), ``[x, y, z, qx, qy, qz, qw]``,
        centimetres, Unreal world frame (left-handed, Y right)

    Returns
    -------
    ndarray, same shape, float64, metres, map frame (right-handed), x-y-z-w.
    """
    out = np.array(pose, dtype=np.float64)
    if out.shape[-1:] != (7,):
        raise ValueError(f"expected poses of shape (..., 7), got shape {out.shape!r}")
    out[..., :3] *= 0.01
    # Negating y mirrors the position; negating qx and qz mirrors the rotation.
    out[..., [1, 3, 5]] *= -1.0
    return out


def unreal_from_pose(pose: ArrayLike) -> np.ndarray:
    """Unreal poses (centimetres, left-handed) of map-frame poses; inverse of :func:`pose_from_unreal`.

    Parameters
    ----------
    pose : array-like, shape (7,) or (n, 7), metres, map frame, x-y-z-w

    Returns
    -------
    ndarray, same shape, float64, centimetres, Unreal world frame, x-y-z-w.
    """
    out = np.array(pose, dtype=np.float64)
    if out.shape[-1:] != (7,):
        raise ValueError(f"expected poses of shape (..., 7), got shape {out.shape!r}")
    out[..., :3] *= 100.0
    out[..., [1, 3, 5]] *= -1.0
    return out


def yaw_from_quaternion(q: Sequence[float]) -> float:
    """Heading about the map's Z axis.

    Parameters
    ----------
    q : sequence of 4 floats, x-y-z-w

    Returns
    -------
    float, radians in ``(-pi, pi]``, counter-clockwise from the X axis.
    """
    x, y, z, w = (float(v) for v in quaternion_normalise(q))
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


# -- vectorised forms: quaternion and pose arrays over whole trajectories -------------------


def quaternion_multiply(a: ArrayLike, b: ArrayLike) -> np.ndarray:
    """Hamilton product ``a · b`` (first ``b``, then ``a``), broadcasting.

    Parameters
    ----------
    a, b : array-like, shape (..., 4), x-y-z-w

    Returns
    -------
    ndarray, shape (..., 4), x-y-z-w.
    """
    ax, ay, az, aw = np.moveaxis(np.asarray(a, dtype=float), -1, 0)
    bx, by, bz, bw = np.moveaxis(np.asarray(b, dtype=float), -1, 0)
    return np.stack([aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw,
                     aw * bw - ax * bx - ay * by - az * bz], axis=-1)


def quaternion_conjugate(q: ArrayLike) -> np.ndarray:
    """The inverse rotation of unit quaternions, shape (..., 4), x-y-z-w."""
    a = np.asarray(q, dtype=float)
    return np.concatenate([-a[..., :3], a[..., 3:]], axis=-1)


def quaternion_rotate(q: ArrayLike, v: ArrayLike) -> np.ndarray:
    """Vectors ``v`` (shape (..., 3)) rotated by unit quaternions ``q`` (shape (..., 4), x-y-z-w), broadcasting."""
    qa = np.asarray(q, dtype=float)
    va = np.asarray(v, dtype=float)
    u = qa[..., :3]
    w = qa[..., 3:]
    t = 2.0 * np.cross(u, va)
    return va + w * t + np.cross(u, t)


def quaternion_from_yaw(yaw: ArrayLike) -> np.ndarray:
    """Rotations about +Z by ``yaw`` (radians, scalar or shape (...)); shape (..., 4), x-y-z-w."""
    a = np.asarray(yaw, dtype=float)
    z = np.zeros_like(a)
    return np.stack([z, z, np.sin(a / 2), np.cos(a / 2)], axis=-1)


def quaternion_from_pitch(pitch: ArrayLike) -> np.ndarray:
    """Rotations about +Y by ``pitch`` (radians; positive tilts +X downwards); shape (..., 4), x-y-z-w."""
    a = np.asarray(pitch, dtype=float)
    z = np.zeros_like(a)
    return np.stack([z, np.sin(a / 2), z, np.cos(a / 2)], axis=-1)


def quaternion_slerp(q0: ArrayLike, q1: ArrayLike, s: ArrayLike) -> np.ndarray:
    """Spherical interpolation from ``q0`` to ``q1`` (shape (4,), x-y-z-w) at fractions ``s``
    (shape (n,), 0 gives ``q0``); shape (n, 4), unit norm. The shorter arc is taken."""
    a = np.asarray(q0, dtype=float)
    b = np.asarray(q1, dtype=float)
    d = float(np.dot(a, b))
    if d < 0:
        b, d = -b, -d
    f = np.asarray(s, dtype=float)[:, None]
    if d > 0.9995:
        q = a + f * (b - a)
    else:
        th = math.acos(min(d, 1.0))
        q = (np.sin((1 - f) * th) * a + np.sin(f * th) * b) / math.sin(th)
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def quaternion_from_axes(x: ArrayLike, hint: ArrayLike) -> np.ndarray:
    """The rotation whose X axis is ``x`` and whose Z axis is ``hint`` made orthogonal to it.

    Parameters
    ----------
    x, hint : array-like, shape (3,), any length (a ``hint`` along ``x`` picks +Z or +X instead)

    Returns
    -------
    ndarray, shape (4,), x-y-z-w, unit norm (the sign is not normalised).
    """
    xa = np.asarray(x, dtype=float)
    xa = xa / np.linalg.norm(xa)
    h = np.asarray(hint, dtype=float)
    z = h - np.dot(h, xa) * xa
    if np.linalg.norm(z) < 1e-6:
        z = np.array([0.0, 0.0, 1.0]) if abs(xa[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
        z = z - np.dot(z, xa) * xa
    z = z / np.linalg.norm(z)
    y = np.cross(z, xa)
    q = np.array(_quaternion_from_rotation(np.stack([xa, y, z], axis=1)))
    return q / np.linalg.norm(q)


def poses_compose(b2c_p: ArrayLike, b2c_q: ArrayLike, a2b_p: ArrayLike, a2b_q: ArrayLike
                  ) -> tuple[np.ndarray, np.ndarray]:
    """``a2c = b2c · a2b`` over arrays of poses, broadcasting.

    Parameters
    ----------
    b2c_p, a2b_p : array-like, shape (..., 3), metres; b2c_q, a2b_q : shape (..., 4), x-y-z-w

    Returns
    -------
    (position, quaternion) of ``a2c``, shapes (..., 3) and (..., 4).
    """
    return np.asarray(b2c_p) + quaternion_rotate(b2c_q, a2b_p), quaternion_multiply(b2c_q, a2b_q)


def poses_relative(a2c_p: ArrayLike, a2c_q: ArrayLike, b2c_p: ArrayLike, b2c_q: ArrayLike
                   ) -> tuple[np.ndarray, np.ndarray]:
    """``b2a = a2c⁻¹ · b2c``: poses ``b`` expressed in frame ``a``, both given in ``c``, broadcasting.

    Parameters
    ----------
    a2c_p, b2c_p : array-like, shape (..., 3), metres; a2c_q, b2c_q : shape (..., 4), x-y-z-w

    Returns
    -------
    (position, quaternion) of ``b2a``, shapes (..., 3) and (..., 4).
    """
    c2a_q = quaternion_conjugate(a2c_q)
    return (quaternion_rotate(c2a_q, np.asarray(b2c_p) - np.asarray(a2c_p)),
            quaternion_multiply(c2a_q, b2c_q))


#: The six faces of an object's bounding box, named in the object's frame.
FACES: tuple[str, ...] = ("top", "bottom", "front", "back", "left-side", "right-side")

#: Outward unit normal of each face, object frame.
FACE_NORMALS: dict[str, tuple[float, float, float]] = {
    "top": (0.0, 0.0, 1.0),
    "bottom": (0.0, 0.0, -1.0),
    "front": (-1.0, 0.0, 0.0),
    "back": (1.0, 0.0, 0.0),
    "left-side": (0.0, 1.0, 0.0),
    "right-side": (0.0, -1.0, 0.0),
}

# The face of each axis (x, y, z), on its negative and its positive side.
_FACE_BY_AXIS = (("front", "back"), ("right-side", "left-side"), ("bottom", "top"))


def faces_of_vectors(v: ArrayLike) -> list[str]:
    """:func:`face_of_vector` of many directions at once.

    Parameters
    ----------
    v : array-like, shape (n, 3), directions in the object frame (any length but zero)

    Returns
    -------
    list of n names of :data:`FACES`.

    Raises
    ------
    ValueError
        If ``v`` is not of shape (n, 3), or a direction is zero or not finite.
    """
    a = np.asarray(v, dtype=np.float64)
    if a.ndim != 2 or a.shape[1] != 3:
        raise ValueError(f"expected directions of shape (n, 3), got shape {a.shape!r}")
    mag = np.abs(a)
    if not np.all(np.isfinite(a)) or not np.all(mag.max(axis=1, initial=0.0) > 0.0):
        raise ValueError(f"expected non-zero and finite directions, got {a.tolist()!r}")
    # argmax takes the first of equal magnitudes: ties go to x, then y. The winning
    # component is non-zero, so its sign is never that of a (signed) zero.
    k = np.argmax(mag, axis=1)
    positive = a[np.arange(len(a)), k] > 0.0
    return [_FACE_BY_AXIS[i][p] for i, p in zip(k.tolist(), positive.tolist())]


def face_of_vector(v: ArrayLike) -> str:
    """The face of a box that a direction from its centre points through.

    Parameters
    ----------
    v : array-like, shape (3,), a direction in the object frame (any length but zero),
        e.g. the wrist's position in the object frame, metres

    Returns
    -------
    str, one of :data:`FACES`: the face of the component largest in magnitude, on the side of
    its sign; an exact tie of magnitudes goes to the first axis in x, y, z order.

    Raises
    ------
    ValueError
        If ``v`` is not of shape (3,), or is zero or not finite.
    """
    a = np.asarray(v, dtype=np.float64)
    if a.shape != (3,):
        raise ValueError(f"expected a direction of shape (3,), got shape {a.shape!r}")
    return faces_of_vectors(a[np.newaxis])[0]
