"""Tests of kb.pose: conversions, composition and the Unreal convention."""
from __future__ import annotations

import math

import numpy as np
import pytest

from kb.pose import (
    FACE_NORMALS,
    FACES,
    face_of_vector,
    faces_of_vectors,
    matrix_from_pose,
    pose_compose,
    pose_from_matrix,
    pose_from_unreal,
    pose_invert,
    poses_compose,
    poses_relative,
    position_from_unreal,
    quaternion_conjugate,
    quaternion_from_axes,
    quaternion_from_pitch,
    quaternion_from_unreal,
    quaternion_from_yaw,
    quaternion_multiply,
    quaternion_normalise,
    quaternion_rotate,
    quaternion_slerp,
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


# -- vectorised forms ------------------------------------------------------------------------

ROLL90 = [S45, 0.0, 0.0, S45]  # +90 degrees about X


def test_quaternion_multiply_applies_the_right_factor_first() -> None:
    # yaw90 · roll90: first roll about X, then yaw about Z; by hand
    # w = s*s, x = s*s, y = s*s, z = s*s with s = sqrt(1/2): all 0.5.
    np.testing.assert_allclose(quaternion_multiply(YAW90, ROLL90), [0.5, 0.5, 0.5, 0.5], atol=1e-12)
    # roll90 · yaw90 = (0.5, -0.5, 0.5, 0.5): the order matters.
    np.testing.assert_allclose(quaternion_multiply(ROLL90, YAW90), [0.5, -0.5, 0.5, 0.5], atol=1e-12)


def test_quaternion_multiply_broadcasts_over_trajectories() -> None:
    q = quaternion_multiply([[0, 0, 0, 1], YAW90], YAW90)
    np.testing.assert_allclose(q, [YAW90, [0, 0, 1, 0]], atol=1e-12)  # 90 then 180 degrees


def test_quaternion_conjugate_negates_the_vector_part() -> None:
    assert quaternion_conjugate([[0.1, -0.2, 0.3, 0.9]]).tolist() == [[-0.1, 0.2, -0.3, 0.9]]
    np.testing.assert_allclose(quaternion_multiply(YAW90, quaternion_conjugate(YAW90)), [0, 0, 0, 1], atol=1e-12)


def test_quaternion_rotate_turns_vectors() -> None:
    # +90 about Z: x -> y, y -> -x; +90 about X: y -> z.
    np.testing.assert_allclose(quaternion_rotate(YAW90, [[1, 0, 0], [0, 2, 0]]), [[0, 1, 0], [-2, 0, 0]], atol=1e-12)
    np.testing.assert_allclose(quaternion_rotate(ROLL90, [0, 1, 0]), [0, 0, 1], atol=1e-12)


def test_quaternion_from_yaw_and_pitch() -> None:
    np.testing.assert_allclose(quaternion_from_yaw(math.pi / 2), YAW90, atol=1e-12)
    np.testing.assert_allclose(quaternion_from_yaw([0.0, math.pi]), [[0, 0, 0, 1], [0, 0, 1, 0]], atol=1e-12)
    # +90 pitch about Y tilts +X down to -Z.
    np.testing.assert_allclose(quaternion_from_pitch(math.pi / 2), [0, S45, 0, S45], atol=1e-12)
    np.testing.assert_allclose(quaternion_rotate(quaternion_from_pitch(math.pi / 2), [1, 0, 0]), [0, 0, -1], atol=1e-12)


def test_quaternion_slerp_interpolates_the_angle() -> None:
    q = quaternion_slerp([0, 0, 0, 1], [0, 0, 1, 0], [0.0, 0.5, 1.0])  # 0 -> 180 degrees about Z
    np.testing.assert_allclose(q, [[0, 0, 0, 1], YAW90, [0, 0, 1, 0]], atol=1e-12)
    # The shorter arc: -q1 is the same rotation, the midpoint stays at +90 degrees.
    np.testing.assert_allclose(quaternion_slerp([0, 0, 0, 1], [0, 0, -S45, -S45], [0.5]),
                               [[0, 0, math.sin(math.pi / 8), math.cos(math.pi / 8)]], atol=1e-12)


def test_quaternion_from_axes_points_x_and_keeps_z_near_the_hint() -> None:
    # X along +Y, Z up: a yaw of +90 degrees.
    np.testing.assert_allclose(quaternion_from_axes([0, 2, 0], [0, 0, 1]), YAW90, atol=1e-12)
    # X straight down with the hint +X: the hint becomes Z; +90 pitch.
    np.testing.assert_allclose(quaternion_from_axes([0, 0, -1], [1, 0, 0]), [0, S45, 0, S45], atol=1e-12)
    # A hint along X falls back to +Z: the identity.
    np.testing.assert_allclose(quaternion_from_axes([1, 0, 0], [3, 0, 0]), [0, 0, 0, 1], atol=1e-12)


def test_poses_compose_places_children_in_the_parent() -> None:
    # table2map: (2, 1, 0.7) turned +90 about Z; cup2table: (0.3, 0, 0.05) and (0, 0.1, 0) unturned.
    p, q = poses_compose([2, 1, 0.7], YAW90, [[0.3, 0, 0.05], [0, 0.1, 0]], [[0, 0, 0, 1], [0, 0, 0, 1]])
    np.testing.assert_allclose(p, [[2.0, 1.3, 0.75], [1.9, 1.0, 0.7]], atol=1e-12)
    np.testing.assert_allclose(q, [YAW90, YAW90], atol=1e-12)


def test_poses_relative_expresses_poses_in_a_frame() -> None:
    # cup2map (2, 1.3, 0.75) turned 180 degrees, table2map as above: cup2table (0.3, 0, 0.05) turned +90.
    p, q = poses_relative([2, 1, 0.7], YAW90, [2, 1.3, 0.75], [0, 0, 1, 0])
    np.testing.assert_allclose(p, [0.3, 0, 0.05], atol=1e-12)
    np.testing.assert_allclose(q, YAW90, atol=1e-12)
    # relative undoes compose
    pc, qc = poses_compose([2, 1, 0.7], YAW90, p, q)
    np.testing.assert_allclose(pc, [2, 1.3, 0.75], atol=1e-12)
    np.testing.assert_allclose(qc, [0, 0, 1, 0], atol=1e-12)


def test_faces_and_their_normals_in_the_object_frame() -> None:
    assert FACES == ("top", "bottom", "front", "back", "left-side", "right-side")
    assert list(FACE_NORMALS) == list(FACES)
    # Each face's own normal points through it.
    assert [face_of_vector(FACE_NORMALS[f]) for f in FACES] == list(FACES)


def test_face_of_vector_picks_the_largest_component_and_breaks_ties_by_axis_order() -> None:
    assert face_of_vector([0.1, -0.9, 0.3]) == "right-side"
    assert face_of_vector([0.0, 0.0, -2.0]) == "bottom"
    # Ties: x before y before z; a signed zero never decides the side.
    assert face_of_vector([1.0, 1.0, 0.0]) == "back"
    assert face_of_vector([-0.5, 0.0, 0.5]) == "front"
    assert face_of_vector([-0.0, -1.0, 1.0]) == "right-side"
    assert face_of_vector([-0.0, 0.0, 1.0]) == "top"
    with pytest.raises(ValueError, match="non-zero and finite"):
        face_of_vector([0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="non-zero and finite"):
        face_of_vector([float("nan"), 1.0, 0.0])
    with pytest.raises(ValueError, match=r"of shape \(3,\)"):
        face_of_vector([1.0, 0.0])


def test_faces_of_vectors_is_face_of_vector_row_by_row() -> None:
    rows = [[0.3, -0.3, 0.1], [0.0, 0.2, -0.2], [-0.1, 0.05, 0.4]]
    assert faces_of_vectors(rows) == [face_of_vector(r) for r in rows] == ["back", "left-side", "top"]
    assert faces_of_vectors(np.zeros((0, 3))) == []
    with pytest.raises(ValueError, match=r"of shape \(n, 3\)"):
        faces_of_vectors([1.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="non-zero and finite"):
        faces_of_vectors([[1.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
