"""EventData readers of every generation, on the real logs and hand-made fixtures."""
from __future__ import annotations

import re
from pathlib import Path

import pytest

from kb.errors import InvalidLog
from kb.readers import discover, read_episode, read_event_log
from tests.conftest import DATA, ROBCOG_2016, ROBCOG_RVYS

GEN = DATA / "generations"


def _subactions(path: Path) -> int:
    return len(re.findall(r"<knowrob:subAction ", path.read_text()))


@pytest.mark.parametrize(
    ("path", "tag", "generation", "events"),
    [
        (ROBCOG_2016 / "u_0_EventData.owl", "u_0", "2016", 68),
        (ROBCOG_2016 / "u_1_EventData.owl", "u_1", "2016", 14),
        (ROBCOG_RVYS / "EventData_RvYS.owl", "RvYS", "2017", 133),
        (GEN / "Gx7Q_ED.owl", "Gx7Q", "2020", 5),
        (GEN / "ameva_ep1_ED.owl", "Ep_0dQ5x2LmRa-8Zb3kYtVwEw", "2021", 3),
    ],
)
def test_generations_are_recognised(path: Path, tag: str, generation: str, events: int) -> None:
    log = read_event_log(path)
    assert (log.episode_id, log.generation, len(log.events)) == (tag, generation, events)
    if generation != "2021":
        assert len(log.events) == _subactions(path)


def test_bad_xml_names_file_and_line(tmp_path: Path) -> None:
    bad = tmp_path / "EventData_bad.owl"
    text = (ROBCOG_2016 / "u_1_EventData.owl").read_text().splitlines(keepends=True)
    text[40] = "<broken attr=>\n"
    bad.write_text("".join(text))
    with pytest.raises(InvalidLog, match=r"EventData_bad\.owl: line 41, column \d+: expected well-formed RDF/XML"):
        read_event_log(bad)


def test_empty_file(tmp_path: Path) -> None:
    f = tmp_path / "EventData_x.owl"
    f.write_text("  \n")
    with pytest.raises(InvalidLog, match=r"EventData_x\.owl: byte 0: expected an RDF/XML document, got an empty file"):
        read_event_log(f)


def test_no_experiment_is_unknown_layout(tmp_path: Path) -> None:
    f = tmp_path / "EventData_y.owl"
    f.write_text((ROBCOG_2016 / "u_1_EventData.owl").read_text().replace("knowrob;UnrealExperiment", "knowrob;Thing"))
    with pytest.raises(InvalidLog, match=r"expected exactly one episode individual typed UnrealExperiment/AmevaExperiment/RobotExperiment, found none"):
        read_event_log(f)


def test_event_without_start_time(tmp_path: Path) -> None:
    f = tmp_path / "Gx7Q_ED.owl"
    text = (GEN / "Gx7Q_ED.owl").read_text()
    f.write_text(text.replace('<knowrob:startTime rdf:resource="&log;timepoint_1.2"/>', "", 1))
    with pytest.raises(InvalidLog, match=r"individual <http://knowrob.org/kb/unreal_log.owl#GraspingSomething_g1>: expected a knowrob:startTime"):
        read_event_log(f)


def test_discover_pairs_raw_parts_and_map() -> None:
    (src,) = discover([ROBCOG_RVYS])
    assert src.event_file.name == "EventData_RvYS.owl"
    assert [f.name for f in src.raw_files] == ["RawData_RvYS.head.json", "RawData_RvYS.tail.json"]
    assert src.map_file is not None and src.map_file.name == "SemanticMap.owl"
    ep = read_episode(src)
    assert ep.convention == "ros"
    # 225 actors at tick 0 plus 17 bones on each of the two hands.
    assert len(ep.poses.tracks) == 225 + 2 * 17


def test_discover_does_not_borrow_a_map_from_another_folder() -> None:
    sources = discover([ROBCOG_2016, ROBCOG_RVYS])
    by_name = {s.event_file.name: s for s in sources}
    assert by_name["u_0_EventData.owl"].map_file is None
    assert by_name["u_0_EventData.owl"].raw_files == []


def test_discover_missing_path(tmp_path: Path) -> None:
    with pytest.raises(InvalidLog, match=r"expected an existing file or directory"):
        discover([tmp_path / "nope"])


def test_discover_no_event_file(tmp_path: Path) -> None:
    (tmp_path / "notes.txt").write_text("x")
    with pytest.raises(InvalidLog, match=r"expected at least one EventData or SemanticMap \.owl file"):
        discover([tmp_path])
