"""Depth images to points: a synthetic depth buffer whose points are worked out by hand."""
from __future__ import annotations

import struct

import numpy as np
import pytest

from sim.robot.grasplab.camera import crop_resized, deproject, ply_bytes

pytestmark = pytest.mark.sim

# A camera at the origin looking down -z (view = identity), 90 degree field of view, square
# image, near 1, far 3: projection P (row-major) = [[1,0,0,0], [0,1,0,0], [0,0,-2,-3], [0,0,-1,0]].
# A point 2 m ahead (eye z = -2) has clip (., ., 1, 2): NDC z = 0.5, depth buffer (0.5 + 1) / 2 = 0.75.
IDENTITY = np.eye(4).T.ravel().tolist()
PROJECTION = np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, -2, -3], [0, 0, -1, 0]], float).T.ravel().tolist()


def test_a_two_by_two_depth_image_gives_the_four_points_2_m_ahead() -> None:
    # Pixel centres are at NDC x, y = +-0.5; at 2 m that is +-0.5 * 2 / P[0][0] = +-1 m; row 0 is the top (+y).
    points = deproject(np.full((2, 2), 0.75), IDENTITY, PROJECTION)
    np.testing.assert_allclose(points, [[-1, 1, -2], [1, 1, -2], [-1, -1, -2], [1, -1, -2]], atol=1e-12)


def test_the_mask_and_the_far_plane_leave_pixels_out() -> None:
    depth = np.array([[0.75, 1.0], [0.75, 0.75]])
    mask = np.array([[True, True], [False, True]])
    # Pixel (0, 1) is at the far plane, (1, 0) is masked out; (1, 1) at depth 0.75 is (1, -1, -2).
    np.testing.assert_allclose(deproject(depth, IDENTITY, PROJECTION, mask), [[-1, 1, -2], [1, -1, -2]], atol=1e-12)


def test_a_pybullet_camera_above_the_table_sees_the_table_plane() -> None:
    import pybullet as p

    # Camera 2 m above the origin looking down, image up = +y: the 2 x 2 image's pixel centres
    # hit the plane z = 0 at x, y = +-1 (as above, the eye's -z being the map's -z).
    view = p.computeViewMatrix([0, 0, 2], [0, 0, 0], [0, 1, 0])
    proj = p.computeProjectionMatrixFOV(90, 1.0, 1.0, 3.0)
    points = deproject(np.full((2, 2), 0.75), view, proj)
    np.testing.assert_allclose(points, [[-1, 1, 0], [1, 1, 0], [-1, -1, 0], [1, -1, 0]], atol=1e-6)


def test_a_depth_image_of_the_wrong_shape_is_refused() -> None:
    with pytest.raises(ValueError, match=r"expected a depth image of shape \(H, W\), got shape \(4,\)"):
        deproject(np.zeros(4), IDENTITY, PROJECTION)


def test_the_crop_is_the_mask_bounding_box_resized() -> None:
    rgb = np.zeros((10, 10, 3), np.uint8)
    rgb[2:5, 3:7] = (200, 10, 10)
    mask = np.zeros((10, 10), bool)
    mask[2:5, 3:7] = True
    crop = crop_resized(rgb, mask, size=8)
    assert crop.shape == (8, 8, 3)
    assert (crop == (200, 10, 10)).all()
    with pytest.raises(ValueError, match="expected a mask with at least one pixel"):
        crop_resized(rgb, np.zeros((10, 10), bool))


def test_the_ply_is_binary_little_endian_float_xyz() -> None:
    data = ply_bytes(np.array([[1.0, 2.0, 3.0], [-0.5, 0.25, 0.0]]))
    header, body = data.split(b"end_header\n")
    assert b"format binary_little_endian 1.0" in header and b"element vertex 2" in header
    assert [l for l in header.decode().splitlines() if l.startswith("property")] == \
        ["property float x", "property float y", "property float z"]
    assert struct.unpack("<6f", body) == (1.0, 2.0, 3.0, -0.5, 0.25, 0.0)
