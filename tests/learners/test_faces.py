"""Tests of learners.faces and learners.records: faces and relative positions from known poses."""
from __future__ import annotations

import math

import numpy as np
import pytest

from learners.errors import InvalidRecord
from learners.faces import (
    canonical_face,
    map_xy_from_object,
    object_heading,
    object_xy_from_map,
    robot_facing_face,
    supporting_face,
)
from learners.records import Attempt, ComboKey

S45 = math.sqrt(0.5)
IDENTITY = [0.0, 0.0, 0.0, 1.0]
YAW90 = [0.0, 0.0, S45, S45]  # +90 degrees about map Z
YAW180 = [0.0, 0.0, 1.0, 0.0]
ROLL90 = [S45, 0.0, 0.0, S45]  # +90 degrees about the object's X: +y goes up, +z goes to map -y
PITCH_M90 = [0.0, -S45, 0.0, S45]  # -90 degrees about Y: +x goes up, +z goes to map -x

# The robot 0.7 m on the map's -x side of the object, facing +x (toward it).
BASE = [0.3, 0.0, 0.0, *IDENTITY]


def obj(q: list[float]) -> list[float]:
    return [1.0, 0.0, 0.8, *q]


def test_upright_object_with_robot_in_front_shows_its_front_and_stands_on_its_bottom() -> None:
    assert robot_facing_face(obj(IDENTITY), BASE) == "front"
    assert supporting_face(obj(IDENTITY)) == "bottom"
    assert supporting_face(obj(IDENTITY), BASE) == "bottom"


def test_object_turned_90_degrees_shows_its_left_side() -> None:
    # The object's +y (left) points to map -x, toward the robot.
    assert robot_facing_face(obj(YAW90), BASE) == "left-side"
    assert supporting_face(obj(YAW90)) == "bottom"


def test_object_turned_180_degrees_shows_its_back() -> None:
    assert robot_facing_face(obj(YAW180), BASE) == "back"


def test_robot_turned_away_sees_the_back_face() -> None:
    # Robot faces map -x: the face pointing against that is the object's +x (back).
    assert robot_facing_face(obj(IDENTITY), [2.0, 0.0, 0.0, *YAW180]) == "back"


def test_object_lying_on_its_side_rests_on_its_right_side() -> None:
    # After the roll the object's +y points up, so its -y (right) face is down.
    assert supporting_face(obj(ROLL90)) == "right-side"
    assert robot_facing_face(obj(ROLL90), BASE) == "front"


def test_object_lying_on_its_front_rests_on_it_and_shows_its_top() -> None:
    # After the pitch the object's +x points up (front face down) and +z points to map -x.
    assert supporting_face(obj(PITCH_M90)) == "front"
    assert robot_facing_face(obj(PITCH_M90), BASE) == "top"
    # Its +x is vertical, so the horizontal frame follows its +z: heading pi.
    assert object_heading(obj(PITCH_M90)) == pytest.approx(math.pi)


def test_canonical_face_accepts_the_earlier_spellings() -> None:
    assert canonical_face("left") == "left-side"
    assert canonical_face("right") == "right-side"
    assert canonical_face("left-side") == "left-side"
    assert canonical_face("top") == "top"
    with pytest.raises(InvalidRecord, match="got 'handle'"):
        canonical_face("handle")


def test_object_horizontal_frame_of_a_turned_object() -> None:
    # Object at (1, 2) with its +x along map +y; a point 1 m toward map -y lies on its -x (front) side.
    pose = [1.0, 2.0, 0.8, *YAW90]
    assert object_heading(pose) == pytest.approx(math.pi / 2)
    np.testing.assert_allclose(object_xy_from_map(pose, [1.0, 1.0]), [-1.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(object_xy_from_map(pose, [[0.0, 2.0], [1.5, 2.0]]), [[0.0, 1.0], [0.0, -0.5]], atol=1e-12)
    back = map_xy_from_object(pose, [[-1.0, 0.0], [0.3, -0.2]])
    np.testing.assert_allclose(back, [[1.0, 1.0], [1.2, 2.3]], atol=1e-12)


def test_attempt_from_poses_computes_faces_and_the_relative_position() -> None:
    a = Attempt.from_poses("Cup", "left", "handle", [1.0, 2.0, 0.8, *YAW90], [1.0, 1.3, 0.0, *YAW90], True, "ep-1")
    assert (a.object_type, a.rff, a.sf) == ("cup", "front", "bottom")
    assert (a.x, a.y) == pytest.approx((-0.7, 0.0))
    assert a.distance == pytest.approx(0.7)
    assert a.key == ComboKey("cup", "handle", "front", "bottom", "left")
    assert Attempt.from_dict(a.to_dict()) == a


def test_attempt_rejects_bad_values() -> None:
    with pytest.raises(InvalidRecord, match="expected x to be a finite number"):
        Attempt("cup", "left", "top", "front", "bottom", float("nan"), 0.0, True)
    with pytest.raises(InvalidRecord, match="expected success to be a bool"):
        Attempt("cup", "left", "top", "front", "bottom", 0.0, 0.0, 1)  # type: ignore[arg-type]
    with pytest.raises(InvalidRecord, match="key 'sf'"):
        Attempt.from_dict({"object_type": "cup", "arm": "left", "grasp": "top", "rff": "front",
                           "x": 0.0, "y": 0.0, "success": True})
    with pytest.raises(InvalidRecord, match="type/grasp/rff/sf/arm"):
        ComboKey.parse("cup/top")
