"""Tests of kb.readers.rawdata on the real RvYS excerpts and small hand-written logs."""
from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from kb.errors import InvalidLog
from kb.model import PoseTable
from kb.readers.rawdata import detect_raw_format, read_raw_log

DATA = Path(__file__).resolve().parents[1] / "data" / "robcog-rvys"
HEAD = DATA / "RawData_RvYS.head.json"
TAIL = DATA / "RawData_RvYS.tail.json"

# Values as written in RawData_RvYS.head.json, lines 757-770 (tick 0).
RIGHT_HAND_T0 = [
    -2.7699999809265137, -1.7099999189376831, 0.96999996900558472,
    -0.68300950527191162, 0.18301047384738922, -0.68301308155059814, 0.18302497267723083,
]
# Values as written in RawData_RvYS.tail.json, lines 5-18 (the last tick).
RIGHT_HAND_LAST = [
    -2.927236795425415, -1.4468293190002441, 1.0626922845840454,
    -0.33865183591842651, -0.51783204078674316, -0.097288712859153748, 0.77955102920532227,
]
HEAD_TICKS = [
    (0.0, 225),
    (0.022319085896015167, 3),
    (0.049124967306852341, 13),
    (0.080088213086128235, 69),
    (0.091874778270721436, 29),
    (0.11328042298555374, 14),
]


def _actor(name: str, pos: tuple[float, float, float], rot: tuple[float, float, float, float] = (1, 0, 0, 0), bones: Any = None) -> dict:
    """A legacy actor entry; ``rot`` is w, x, y, z."""
    entry: dict[str, Any] = {"name": name, "pos": dict(zip("xyz", pos)), "rot": dict(zip("wxyz", rot))}
    if bones is not None:
        entry["bones"] = bones
    return entry


def _ticks() -> list[dict]:
    return [
        {"timestamp": 0, "actors": [_actor("Cup_1", (1, 2, 3)), _actor("Hand_2", (0, 0, 1), bones=[
            {"name": "palm_r", "pos": {"x": 0, "y": 0, "z": 1.1}, "rot": {"w": 0, "x": 0, "y": 0, "z": 1}}])]},
        {"timestamp": 0.5, "actors": [_actor("Cup_1", (1.5, 2, 3), (0, 0, 0, 1))]},
    ]


def _write(tmp_path: Path, text: str, name: str = "log.json") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def _line_of(text: str, needle: str) -> int:
    return text[: text.index(needle)].count("\n") + 1


# --- the real excerpts -----------------------------------------------------------------------


def test_detects_legacy_layout_of_real_excerpts() -> None:
    assert detect_raw_format(HEAD) == "legacy"
    assert detect_raw_format(TAIL) == "legacy"


def test_head_has_six_ticks_with_their_actor_counts() -> None:
    table = read_raw_log(HEAD)
    assert sorted(set(table.times.tolist())) == [t for t, _ in HEAD_TICKS]
    for t, count in HEAD_TICKS:
        present = [n for n in table.actors() if t in table.samples(n)[0]]
        assert len(present) == count, t
    assert len(table.actors()) == 225
    assert len(table) == 557


def test_right_hand_at_t0_is_the_value_written() -> None:
    table = read_raw_log(HEAD)
    pose = table.pose_at("RightHand_uNGy", 0.0)
    assert pose is not None
    np.testing.assert_allclose(pose, RIGHT_HAND_T0, atol=1e-6)
    # Float32 values of the file are stored bit for bit (their norm is within 1e-5 of 1).
    assert pose == [float(np.float32(v)) for v in RIGHT_HAND_T0]


def test_hands_carry_17_bones_each() -> None:
    table = read_raw_log(HEAD)
    for hand, side in (("RightHand_uNGy", "r"), ("LeftHand_xyrY", "l")):
        bones = [n.split("/", 1)[1] for n in table.tracks if n.startswith(hand + "/")]
        assert len(bones) == 17
        assert f"armature_{side}" in bones and f"thumb_03_{side}" in bones
        assert len(table.samples(f"{hand}/palm_{side}")[0]) == 6  # hands appear in every tick
    # The armature bone coincides with its hand.
    np.testing.assert_allclose(
        table.pose_at("RightHand_uNGy/armature_r", 0.0), table.pose_at("RightHand_uNGy", 0.0), atol=1e-7
    )


def test_tail_is_the_last_tick_with_both_hands() -> None:
    table = read_raw_log(TAIL)
    assert set(table.times.tolist()) == {5.7426533699035645}
    assert table.actors() == ["LeftHand_xyrY", "RightHand_uNGy"]
    assert len(table) == 2 * 18


def test_head_and_tail_concatenate() -> None:
    table = PoseTable.concat([read_raw_log(HEAD), read_raw_log(TAIL)])
    np.testing.assert_allclose(table.pose_at("RightHand_uNGy", 6.0), RIGHT_HAND_LAST, atol=1e-6)
    times, _ = table.samples("RightHand_uNGy")
    assert times[-1] == 5.7426533699035645 and len(times) == 7
    head = read_raw_log(HEAD)
    assert table.pose_at("RightHand_uNGy", 1.0) == head.pose_at("RightHand_uNGy", 1.0)


def test_truncated_real_file_reports_the_last_line(tmp_path: Path) -> None:
    text = HEAD.read_text()
    cut = text.index("\n", 100_000) + 1
    path = _write(tmp_path, text[:cut])
    expected_line = text[:cut].count("\n") + 1
    with pytest.raises(InvalidLog, match=rf"line {expected_line}, column 1: expected the rest of document 4 .*end of the file"):
        read_raw_log(path)


def test_truncated_inside_a_string_points_at_the_string(tmp_path: Path) -> None:
    text = HEAD.read_text()
    cut = text.index('"RightHand_uNGy"') + 6
    with pytest.raises(InvalidLog, match=r"line 757, column 12: "):
        read_raw_log(_write(tmp_path, text[:cut]))


def test_progress_reports_the_whole_file() -> None:
    calls: list[tuple[int, int]] = []
    read_raw_log(HEAD, progress=lambda done, total: calls.append((done, total)))
    assert calls[-1] == (HEAD.stat().st_size, HEAD.stat().st_size)


# --- stream shapes -----------------------------------------------------------------------------


@pytest.mark.parametrize(
    "render",
    [
        lambda docs: "".join(json.dumps(d, indent="\t") for d in docs),  # ...}{... as USemLog writes
        lambda docs: "\n".join(json.dumps(d) for d in docs) + "\n",  # one per line (jq -c)
        lambda docs: "  \n".join(json.dumps(d, indent=2) for d in docs),
        lambda docs: json.dumps(docs, indent=1),  # a JSON array
        lambda docs: "[" + ",".join(json.dumps(d) for d in docs) + "]",
    ],
    ids=["concatenated", "lines", "spaced", "array", "compact-array"],
)
def test_stream_shapes_read_alike(tmp_path: Path, render: Any) -> None:
    table = read_raw_log(_write(tmp_path, render(_ticks())))
    assert table.tracks == ["Cup_1", "Hand_2", "Hand_2/palm_r"]
    assert table.times.tolist() == [0.0, 0.5, 0.0, 0.0]
    assert table.pose_at("Cup_1", 0.7) == [1.5, 2.0, 3.0, 0.0, 0.0, 1.0, 0.0]
    assert table.pose_at("Hand_2/palm_r", 0.0) == [0.0, 0.0, pytest.approx(1.1), 0.0, 0.0, 1.0, 0.0]


def test_ticks_out_of_order_are_sorted(tmp_path: Path) -> None:
    docs = [{"timestamp": t, "actors": [_actor("Cup_1", (t, 0, 0))]} for t in (0.3, 0.1, 0.2)]
    table = read_raw_log(_write(tmp_path, "".join(json.dumps(d) for d in docs)))
    assert table.times.tolist() == [0.1, 0.2, 0.3]
    np.testing.assert_allclose(table.poses[:, 0], [0.1, 0.2, 0.3])


def test_non_unit_quaternions_are_normalised(tmp_path: Path) -> None:
    doc = {"timestamp": 0, "actors": [_actor("Cup_1", (0, 0, 0), (0, 0, 0, 2.5))]}
    table = read_raw_log(_write(tmp_path, json.dumps(doc)))
    assert table.pose_at("Cup_1", 0) == [0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0]


def test_legacy_with_unreal_convention_converts(tmp_path: Path) -> None:
    doc = {"timestamp": 0, "actors": [_actor("Cup_1", (100, 200, 50), (0.6, 0.8, 0, 0))]}  # w, x, y, z
    table = read_raw_log(_write(tmp_path, json.dumps(doc)), convention="unreal")
    np.testing.assert_allclose(table.pose_at("Cup_1", 0), [1, -2, 0.5, -0.8, 0, 0, 0.6], atol=1e-7)


def test_unknown_convention_is_a_value_error() -> None:
    with pytest.raises(ValueError, match="expected a convention in .*got 'ue4'"):
        read_raw_log(HEAD, convention="ue4")


# --- 2020 and 2022 world-state layouts ---------------------------------------------------------

WS2020 = [
    {
        "timestamp": 0.0,
        "entities": [{"id": "Cup_1", "class": "Cup", "loc": {"x": 100, "y": 200, "z": 50}, "rot": {"x": 0, "y": 0, "z": 0.6, "w": 0.8}}],
        "skel_entities": [{"id": "Hand_2", "loc": {"x": 0, "y": 10, "z": 100}, "rot": {"x": 0, "y": 0, "z": 0, "w": 1},
                           "bones": [{"name": "palm_r", "id": "b1", "loc": {"x": 0, "y": 20, "z": 100}, "rot": {"x": 1, "y": 0, "z": 0, "w": 0}}]}],
        "gaze": {"entity_id": "Cup_1", "target": {"x": 1, "y": 2, "z": 3}, "origin": {"x": 0, "y": 0, "z": 0}},
    },
    {"timestamp": 0.25, "entities": [{"id": "Cup_1", "loc": {"x": 110, "y": 200, "z": 50}, "rot": {"x": 0, "y": 0, "z": 0.6, "w": 0.8}}]},
]

WS2022 = [
    {"type_id": "individuals", "individuals": [{"id": "Cup_1", "class": "Cup"}, {"id": "Hand_2", "class": "RightHand"}]},
    {
        "timestamp": 0.0,
        "individuals": [{"id": "Cup_1", "loc": {"x": 100, "y": 200, "z": 50}, "quat": {"x": 0, "y": 0, "z": 0.6, "w": 0.8},
                         "pose": [100, 200, 50, 0, 0, 0.6, 0.8]}],
        "skel_individuals": [{"id": "Hand_2", "loc": {"x": 0, "y": 10, "z": 100}, "quat": {"x": 0, "y": 0, "z": 0, "w": 1},
                              "bones": [{"idx": 3, "loc": {"x": 0, "y": 20, "z": 100}, "quat": {"x": 1, "y": 0, "z": 0, "w": 0}}]}],
        "robo_individuals": [],
    },
    {"timestamp": 0.25, "individuals": [{"id": "Cup_1", "loc": {"x": 110, "y": 200, "z": 50}, "quat": {"x": 0, "y": 0, "z": 0.6, "w": 0.8}}]},
]


@pytest.mark.parametrize(("docs", "layout", "bone"), [(WS2020, "ws2020", "palm_r"), (WS2022, "ws2022", "3")])
def test_world_state_layouts_in_both_conventions(tmp_path: Path, docs: list[dict], layout: str, bone: str) -> None:
    path = _write(tmp_path, "".join(json.dumps(d) for d in docs))
    assert detect_raw_format(path) == layout
    ros = read_raw_log(path)
    assert ros.tracks == ["Cup_1", "Hand_2", f"Hand_2/{bone}"]
    assert ros.pose_at("Cup_1", 0.1) == [100.0, 200.0, 50.0, 0.0, 0.0, pytest.approx(0.6), pytest.approx(0.8)]
    assert ros.pose_at("Cup_1", 0.3)[0] == 110.0  # type: ignore[index]
    unreal = read_raw_log(path, convention="unreal")
    np.testing.assert_allclose(unreal.pose_at("Cup_1", 0.0), [1.0, -2.0, 0.5, 0, 0, -0.6, 0.8], atol=1e-7)
    np.testing.assert_allclose(unreal.pose_at(f"Hand_2/{bone}", 0.0), [0, -0.2, 1.0, -1, 0, 0, 0], atol=1e-7)
    np.testing.assert_allclose(unreal.pose_at("Hand_2", 0.0), [0, -0.1, 1.0, 0, 0, 0, 1], atol=1e-7)


def test_ws2022_with_only_the_meta_document_is_empty(tmp_path: Path) -> None:
    path = _write(tmp_path, json.dumps(WS2022[0]))
    assert detect_raw_format(path) == "ws2022"
    assert len(read_raw_log(path)) == 0


# --- malformed logs ----------------------------------------------------------------------------


@pytest.mark.parametrize("text", ["", "  \n\t\n"])
def test_empty_file(tmp_path: Path, text: str) -> None:
    path = _write(tmp_path, text)
    with pytest.raises(InvalidLog, match=r"line 1, column 1: expected at least one JSON document, got an empty file"):
        read_raw_log(path)
    with pytest.raises(InvalidLog, match="empty file"):
        detect_raw_format(path)


def test_garbage_between_documents(tmp_path: Path) -> None:
    text = json.dumps(_ticks()[0]) + "\nx" + json.dumps(_ticks()[1])
    with pytest.raises(InvalidLog, match=r"line 2, column 1: expected well-formed JSON in document 2, got expecting value at 'x\{"):
        read_raw_log(_write(tmp_path, text))


def test_unclosed_array(tmp_path: Path) -> None:
    text = "[" + json.dumps(_ticks()[0]) + ","
    with pytest.raises(InvalidLog, match=r"expected '\]' closing the array of documents, got the end of the file"):
        read_raw_log(_write(tmp_path, text))
    with pytest.raises(InvalidLog, match=r"expected ',' or '\]' after document 1"):
        read_raw_log(_write(tmp_path, "[" + json.dumps(_ticks()[0]) + " {}]"))


@pytest.mark.parametrize("token", ["NaN", "Infinity", "-Infinity"])
def test_nan_and_infinity_are_rejected(tmp_path: Path, token: str) -> None:
    text = json.dumps(_ticks()[0], indent="\t").replace('"z": 3', f'"z": {token}')
    line = _line_of(text, token)
    with pytest.raises(InvalidLog, match=rf"line {line}, column \d+: expected a finite number in document 1, got '{token}'"):
        read_raw_log(_write(tmp_path, text))


def test_overflowing_number_is_rejected(tmp_path: Path) -> None:
    text = "".join(json.dumps(d, indent="\t") for d in _ticks()).replace('"x": 1.5', '"x": 1e999')
    line = text[: text.rindex('"Cup_1"')].count("\n") + 1
    with pytest.raises(InvalidLog, match=rf"line {line}, .*expected finite numbers, got pose \[inf, .* for 'Cup_1' at t=0.5"):
        read_raw_log(_write(tmp_path, text))


def test_missing_field_points_at_the_actor(tmp_path: Path) -> None:
    doc = _ticks()[0]
    del doc["actors"][1]["rot"]["w"]
    text = json.dumps(doc, indent="\t")
    line = _line_of(text, '"Hand_2"')
    with pytest.raises(InvalidLog, match=rf"line {line}, column \d+: expected a field 'w' in actors\[1\]\.rot, got keys \['x', 'y', 'z'\] \(tick at t=0\)"):
        read_raw_log(_write(tmp_path, text))


def test_missing_bone_field_points_at_the_bone(tmp_path: Path) -> None:
    doc = _ticks()[0]
    del doc["actors"][1]["bones"][0]["pos"]
    text = json.dumps(doc, indent="\t")
    line = _line_of(text, '"palm_r"')
    with pytest.raises(InvalidLog, match=rf"line {line}, .*expected a field 'pos' in actors\[1\]\.bones\[0\] of 'Hand_2'"):
        read_raw_log(_write(tmp_path, text))


@pytest.mark.parametrize(("value", "shown"), [('"1.0"', "'1.0'"), ("null", "None"), ("true", "True"), ("[1]", "list '\\[1\\]'")])
def test_non_numeric_field(tmp_path: Path, value: str, shown: str) -> None:
    text = json.dumps(_ticks()[0]).replace('"y": 2', f'"y": {value}')
    with pytest.raises(InvalidLog, match=rf"expected a number at actors\[0\]\.pos\.y, got {shown}"):
        read_raw_log(_write(tmp_path, text))


def test_missing_actors_and_timestamp(tmp_path: Path) -> None:
    docs = _ticks()
    del docs[1]["timestamp"]
    text = json.dumps(docs[0]) + "\n" + json.dumps(docs[1])
    with pytest.raises(InvalidLog, match=r"line 2, column 1: expected a field 'timestamp' in the tick"):
        read_raw_log(_write(tmp_path, text))
    text = json.dumps(_ticks()[0]) + "\n" + json.dumps({"timestamp": 1.0})
    with pytest.raises(InvalidLog, match=r"line 2, column 1: expected a field 'actors' in the tick, got keys \['timestamp'\]"):
        read_raw_log(_write(tmp_path, text))
    text = json.dumps({"timestamp": "0", "actors": []})
    with pytest.raises(InvalidLog, match=r"expected a number as 'timestamp', got '0'"):
        read_raw_log(_write(tmp_path, text))


def test_non_string_name(tmp_path: Path) -> None:
    text = json.dumps({"timestamp": 0, "actors": [_actor(7, (0, 0, 0))]})  # type: ignore[arg-type]
    with pytest.raises(InvalidLog, match=r"expected str at actors\[0\]\.name, got 7"):
        read_raw_log(_write(tmp_path, text))


def test_zero_quaternion(tmp_path: Path) -> None:
    docs = _ticks()
    docs[1]["actors"][0]["rot"] = {"w": 0, "x": 0, "y": 1e-7, "z": 0}
    text = "".join(json.dumps(d, indent="\t") for d in docs)
    line = text[: text.rindex('"Cup_1"')].count("\n") + 1
    with pytest.raises(InvalidLog, match=rf"line {line}, .*expected a non-zero quaternion, got \[0\.0, 1e-07, 0\.0, 0\.0\] for 'Cup_1' at t=0\.5"):
        read_raw_log(_write(tmp_path, text))


def test_zero_bone_quaternion_names_the_bone(tmp_path: Path) -> None:
    docs = _ticks()
    docs[0]["actors"][1]["bones"][0]["rot"] = {"w": 0, "x": 0, "y": 0, "z": 0}
    text = json.dumps(docs[0], indent="\t")
    with pytest.raises(InvalidLog, match=rf"line {_line_of(text, 'palm_r')}, .*non-zero quaternion.* for 'Hand_2/palm_r'"):
        read_raw_log(_write(tmp_path, text))


@pytest.mark.parametrize(("doc", "column"), [({"timestamp": 0, "things": []}, 1), ([1, 2], 2), (42, 1)])
def test_unknown_layout(tmp_path: Path, doc: Any, column: int) -> None:
    path = _write(tmp_path, json.dumps(doc))
    with pytest.raises(InvalidLog, match=f"line 1, column {column}: unknown raw log layout"):
        detect_raw_format(path)
    with pytest.raises(InvalidLog, match="unknown raw log layout"):
        read_raw_log(path)


def test_document_that_is_not_an_object_after_the_first(tmp_path: Path) -> None:
    text = json.dumps(_ticks()[0]) + "\n[1]"
    with pytest.raises(InvalidLog, match=r"line 2, column 1: expected a JSON object per tick, got list '\[1\]'"):
        read_raw_log(_write(tmp_path, text))


def test_detect_reads_a_first_document_larger_than_its_first_chunk(tmp_path: Path) -> None:
    doc = {"timestamp": 0, "actors": [_actor(f"Cup_{i}", (i, 0, 0)) for i in range(2000)]}
    path = _write(tmp_path, json.dumps(doc, indent="\t") + "{")
    assert path.stat().st_size > 1 << 18
    assert detect_raw_format(path) == "legacy"
