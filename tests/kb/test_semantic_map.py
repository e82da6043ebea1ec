"""Tests of kb.readers.semantic_map on the real RvYS semantic map."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from kb.errors import InvalidLog
from kb.readers.rawdata import read_raw_log
from kb.readers.semantic_map import SemanticMap, read_semantic_map

DATA = Path(__file__).resolve().parents[1] / "data" / "robcog-rvys"
MAP = DATA / "SemanticMap.owl"
KNOWROB = "http://knowrob.org/kb/knowrob.owl#"


@pytest.fixture(scope="module")
def semantic_map() -> SemanticMap:
    return read_semantic_map(MAP)


def test_objects_and_map(semantic_map: SemanticMap) -> None:
    assert len(semantic_map.objects) == 225
    assert semantic_map.map_iri == "http://knowrob.org/kb/u_map.owl#SemanticEnvironmentMap_3uR7"
    assert semantic_map.objects["RightHand_uNGy"] == KNOWROB + "RightHand"
    assert semantic_map.objects["IslandArea_nhwy"].startswith(KNOWROB)
    assert len(semantic_map.graph) == 3934
    assert sum(semantic_map.dynamic.values()) == 178
    assert len(semantic_map.dynamic) == 225


def test_dimensions_are_depth_width_height(semantic_map: SemanticMap) -> None:
    # SemanticMap.owl lines 62-64 and 85-87.
    assert semantic_map.dimensions["RightHand_uNGy"] == (0.219557, 0.22109, 0.238417)
    assert semantic_map.dimensions["LeftHand_xyrY"] == (0.226841, 0.19135, 0.232204)


def test_initial_pose_reorders_the_w_first_quaternion(semantic_map: SemanticMap) -> None:
    poses = semantic_map.initial_poses
    assert len(poses) == 225 and set(poses.times.tolist()) == {0.0}
    # Transformation_S0sd: translation "-2.77 -1.71 0.97", quaternion "0.183025 -0.68301 0.18301 -0.683013".
    np.testing.assert_allclose(
        poses.pose_at("RightHand_uNGy", 0.0), [-2.77, -1.71, 0.97, -0.68301, 0.18301, -0.683013, 0.183025], atol=1e-7
    )


def test_initial_poses_equal_raw_tick_zero(semantic_map: SemanticMap) -> None:
    raw = read_raw_log(DATA / "RawData_RvYS.head.json")
    assert set(raw.actors()) == set(semantic_map.objects)
    # The raw rot {w 0.18302, x -0.68301, y 0.18301, z -0.68301} is the map's string, both already converted.
    np.testing.assert_allclose(
        raw.pose_at("RightHand_uNGy", 0.0), semantic_map.initial_poses.pose_at("RightHand_uNGy", 0.0), atol=1e-6
    )
    for name in semantic_map.objects:
        np.testing.assert_allclose(raw.pose_at(name, 0.0), semantic_map.initial_poses.pose_at(name, 0.0), atol=1e-6)


def test_truncated_map_reports_the_line(tmp_path: Path) -> None:
    text = MAP.read_text()
    cut = text.index("\n", 5000) + 1
    path = tmp_path / "map.owl"
    path.write_text(text[:cut])
    line = text[:cut].count("\n") + 1
    with pytest.raises(InvalidLog, match=rf"line {line}, column 1: expected well-formed XML, got no element found"):
        read_semantic_map(path)


def test_mismatched_tag_reports_its_line(tmp_path: Path) -> None:
    text = MAP.read_text().replace("</knowrob:translation>", "</knowrob:translatio>", 1)
    path = tmp_path / "map.owl"
    path.write_text(text)
    with pytest.raises(InvalidLog, match=r"line 79, column \d+: expected well-formed XML, got mismatched tag"):
        read_semantic_map(path)


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ("0.183025 -0.68301 0.18301 -0.683013", "0.183025 -0.68301 0.18301", "expected 4 finite numbers as knowrob:quaternion, got '0.183025 -0.68301 0.18301'"),
        ("0.183025 -0.68301 0.18301 -0.683013", "0 0 0 0", "expected a non-zero knowrob:quaternion, got '0 0 0 0'"),
        ("-2.77 -1.71 0.97", "-2.77 -1.71 nan", "expected 3 finite numbers as knowrob:translation, got '-2.77 -1.71 nan'"),
    ],
)
def test_bad_transformation(tmp_path: Path, old: str, new: str, message: str) -> None:
    path = tmp_path / "map.owl"
    path.write_text(MAP.read_text().replace(old, new, 1))
    with pytest.raises(InvalidLog, match=rf"element <Transformation_S0sd>: {message}"):
        read_semantic_map(path)
