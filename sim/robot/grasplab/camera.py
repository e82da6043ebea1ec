"""Depth images to point clouds, image crops, PLY and PNG output.

A depth image is PyBullet's depth buffer (values in [0, 1], non-linear, shape (H, W)) with the
view and projection matrices it was rendered with (16 floats each, column-major, as
``computeViewMatrix``/``computeProjectionMatrixFOV`` return them). Points are metres, map frame.
"""
from __future__ import annotations

import io
from pathlib import Path
from typing import Sequence

import numpy as np

__all__ = ["deproject", "crop_resized", "ply_bytes", "write_ply", "png_bytes", "look_at", "VIEWPOINTS"]

#: The three capture viewpoints relative to the object's position (metres, map axes): above the
#: robot's side of the object, above its left and above its right.
VIEWPOINTS = ((-0.30, 0.0, 0.42), (-0.12, 0.30, 0.36), (-0.12, -0.30, 0.36))


def deproject(depth: np.ndarray, view: Sequence[float], projection: Sequence[float],
              mask: np.ndarray | None = None) -> np.ndarray:
    """The map-frame points (N, 3) of the pixels of ``depth`` (H, W) selected by ``mask`` (H, W, bool).

    Each pixel centre (u + 0.5, v + 0.5) becomes normalised device coordinates (x right, y up,
    z = 2 depth - 1), which the inverse of projection @ view takes back to the map. Pixels at
    the far plane (depth 1) are left out.
    """
    depth = np.asarray(depth, dtype=np.float64)
    if depth.ndim != 2:
        raise ValueError(f"expected a depth image of shape (H, W), got shape {depth.shape!r}")
    h, w = depth.shape
    keep = depth < 1.0
    if mask is not None:
        keep &= np.asarray(mask, dtype=bool)
    rows, cols = np.nonzero(keep)
    ndc = np.stack([(2.0 * (cols + 0.5) / w) - 1.0, 1.0 - (2.0 * (rows + 0.5) / h),
                    2.0 * depth[rows, cols] - 1.0, np.ones(len(rows))])
    clip2map = np.linalg.inv(np.asarray(projection, float).reshape(4, 4).T @ np.asarray(view, float).reshape(4, 4).T)
    out = clip2map @ ndc
    return (out[:3] / out[3]).T


def crop_resized(rgb: np.ndarray, mask: np.ndarray, size: int = 64) -> np.ndarray:
    """The RGB image (H, W, 3, uint8) cropped to ``mask``'s bounding box and resized to (size, size, 3)."""
    from PIL import Image

    rows, cols = np.nonzero(mask)
    if len(rows) == 0:
        raise ValueError("expected a mask with at least one pixel, got an empty mask")
    crop = np.ascontiguousarray(rgb[rows.min():rows.max() + 1, cols.min():cols.max() + 1, :3], dtype=np.uint8)
    return np.asarray(Image.fromarray(crop).resize((size, size), Image.Resampling.BILINEAR))


def png_bytes(rgb: np.ndarray) -> bytes:
    """PNG file bytes of an RGB image (H, W, 3, uint8)."""
    from PIL import Image

    buf = io.BytesIO()
    Image.fromarray(np.asarray(rgb, dtype=np.uint8)).save(buf, format="PNG")
    return buf.getvalue()


def ply_bytes(points: np.ndarray) -> bytes:
    """A binary little-endian PLY of ``points`` (N, 3), float32 x/y/z."""
    pts = np.ascontiguousarray(np.asarray(points, dtype="<f4").reshape(-1, 3))
    header = (f"ply\nformat binary_little_endian 1.0\ncomment episodic-kb grasp lab, metres, map frame\n"
              f"element vertex {len(pts)}\nproperty float x\nproperty float y\nproperty float z\nend_header\n")
    return header.encode("ascii") + pts.tobytes()


def write_ply(path: Path, points: np.ndarray) -> None:
    """Write ``points`` (N, 3) to ``path`` as :func:`ply_bytes`."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(ply_bytes(points))


def look_at(eye: Sequence[float], target: Sequence[float]) -> list[float]:
    """The camera pose at ``eye`` whose +z looks at ``target`` and whose -x is as close to map +z as
    possible (image up); a pose ``[x, y, z, qx, qy, qz, qw]``."""
    from kb.pose import pose_from_matrix

    z = np.asarray(target, float) - np.asarray(eye, float)
    z /= np.linalg.norm(z)
    up = np.array([0.0, 0.0, 1.0])
    x = -(up - np.dot(up, z) * z)
    x /= np.linalg.norm(x)
    m = np.eye(4)
    m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = x, np.cross(z, x), z, eye
    return pose_from_matrix(m)
