"""Tests of kb.pose: conversions, composition and the Unreal convention."""
from __future__ import annotations

import math

import numpy as np
import pytest

from kb.pose import (
    matrix_from_pose,
    pose_compose,
    pose_from_matrix,
    pose_from_unreal,
    pose_invert,
    position_from_unreal,
    quaternion_from_unreal,
    quaternion_normalise,
    quaternion_xyzw_from_wxyz,
    unreal_from_pose,
    yaw_from_quaternion,
)

S45 = math.sqrt(0.5)
YAW90 = [0.0, 0.0, S45, S45]  # x-y-z-w, +90 degrees about map Z


def test_quaternion_normalise_scales_to_unit_length() -> None:
    assert quaternion_normalise([0, 0, 0, 2]).tolist() == [0.0, 0.0, 0.0, 1.0]
    q = quaternion_normalise([[1, 1, 1, 1], [0, 3, 0, 4]])
    np.testing.assert_allclose(q, [[0.5, 0.5, 0.5, 0.5], [0, 0.6, 0, 0.8]])


def test_quaternion_normalise_rejects_zero() -> None:
    with pytest.raises(ValueError, match="non-zero quaternion"):
        quaternion_normalise([0, 0, 0, 1e-9])


def test_quaternion_xyzw_from_wxyz_reorders() -> None:
    # The semantic map's string for RightHand_uNGy, w first.
    q = quaternion_xyzw_from_wxyz([0.183025, -0.68301, 0.18301, -0.683013])
    assert q.tolist() == [-0.68301, 0.18301, -0.683013, 0.183025]


def test_matrix_from_pose_of_yaw_turns_x_into_y() -> None:
    m = matrix_from_pose([1, 2, 3] + YAW90)
    np.testing.assert_allclose(m @ [1, 0, 0, 1], [1, 3, 3, 1], atol=1e-12)
    np.testing.assert_allclose(m[3], [0, 0, 0, 1])


def test_pose_from_matrix_round_trips_with_qw_non_negative() -> None:
    pose = [0.5, -1.0, 2.0, -0.1, 0.7, 0.2, -0.6]
    q = np.array(pose[3:]) / np.linalg.norm(pose[3:])
    back = pose_from_matrix(matrix_from_pose(pose))
    np.testing.assert_allclose(back[:3], pose[:3])
    np.testing.assert_allclose(back[3:], -q, atol=1e-12)  # the same rotation, qw >= 0
    assert back[6] >= 0


@pytest.mark.parametrize("q", [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [S45, S45, 0, 0]])
def test_pose_from_matrix_handles_half_turns(q: list[float]) -> None:
    back = pose_from_matrix(matrix_from_pose([0, 0, 0] + q))
    np.testing.assert_allclose(np.abs(back[3:]), np.abs(q), atol=1e-12)


def test_pose_compose_places_child_in_parent() -> None:
    table2map = [1.0, 2.0, 0.0] + YAW90
    cup2table = [1.0, 0.0, 0.5, 0.0, 0.0, 0.0, 1.0]
    cup2map = pose_compose(table2map, cup2table)
    np.testing.assert_allclose(cup2map, [1.0, 3.0, 0.5] + YAW90, atol=1e-12)


def test_pose_invert_undoes_pose() -> None:
    a2b = [0.3, -0.2, 1.1, 0.1, -0.3, 0.5, 0.8]
    identity = pose_compose(a2b, pose_invert(a2b))
    np.testing.assert_allclose(identity, [0, 0, 0, 0, 0, 0, 1], atol=1e-12)
    np.testing.assert_allclose(pose_invert([1, 2, 3] + YAW90), [-2, 1, -3, 0, 0, -S45, S45], atol=1e-12)


def test_position_and_quaternion_from_unreal() -> None:
    assert position_from_unreal(100.0, 250.0, -30.0) == (1.0, -2.5, -0.3)
    assert quaternion_from_unreal(0.1, 0.2, 0.3, 0.9) == (-0.1, 0.2, -0.3, 0.9)


def test_unreal_yaw_turns_the_other_way_in_the_map() -> None:
    # Unreal yaw +90 degrees turns X toward Unreal's +Y, which is the map's -Y (right).
    pose = pose_from_unreal([100.0, 200.0, 50.0, 0.0, 0.0, S45, S45])
    np.testing.assert_allclose(pose, [1.0, -2.0, 0.5, 0.0, 0.0, -S45, S45])
    assert yaw_from_quaternion(pose[3:]) == pytest.approx(-math.pi / 2)
    np.testing.assert_allclose(matrix_from_pose(pose)[:3, :3] @ [1, 0, 0], [0, -1, 0], atol=1e-12)


def test_unreal_conversion_mirrors_y_and_round_trips() -> None:
    unreal = np.array([-277.0, 171.0, 97.0, 0.68301, 0.18301, 0.683013, 0.183025])
    pose = pose_from_unreal(unreal)
    # Converting is the mirror S = diag(1, -1, 1) applied on both sides: R' = S R S.
    mirror = np.diag([1.0, -1.0, 1.0, 1.0])
    m_unreal = matrix_from_pose(np.concatenate([unreal[:3] * 0.01, unreal[3:]]))
    np.testing.assert_allclose(matrix_from_pose(pose), mirror @ m_unreal @ mirror, atol=1e-12)
    np.testing.assert_allclose(pose, [-2.77, -1.71, 0.97, -0.68301, 0.18301, -0.683013, 0.183025])
    np.testing.assert_allclose(unreal_from_pose(pose), unreal)
    batch = pose_from_unreal(np.stack([unreal, unreal]))
    assert batch.shape == (2, 7)


def test_yaw_from_quaternion() -> None:
    assert yaw_from_quaternion([0, 0, 0, 1]) == 0.0
    assert yaw_from_quaternion(YAW90) == pytest.approx(math.pi / 2)
    assert yaw_from_quaternion([0, 0, 1, 0]) == pytest.approx(math.pi)
