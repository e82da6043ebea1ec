"""Malformed logs: each gives one InvalidLog naming file and position, never another error or a hang.

The findings of a probe are pinned with exact expectations; hypothesis then mutates the real
files of every reader (EventData of each generation, the semantic map, raw JSON of each layout,
each collection of a NEEM, each file of an exported directory) under a fixed budget; bad input leaves the memory unchanged, and the upload answers 422 with JSON.
"""
from __future__ import annotations

import random
import time
from pathlib import Path
from typing import Callable

import pytest
import rdflib
from hypothesis import HealthCheck, given, settings, strategies as st

from kb.errors import InvalidLog
from kb.memory import Memory
from kb.readers import discover, read_episode, read_event_log, read_raw_log, read_semantic_map
from tests.conftest import DATA, ROBCOG_2016, ROBCOG_RVYS, ingest_paths
from tests.kb._fuzz import TARGETS as FILE_TARGETS, Target, mutate, run_one
from tests.kb._fuzz_dirs import DIR_TARGETS, case_root

#: Every reader: the single files, NEEM collections and the files of an exported directory.
TARGETS = FILE_TARGETS + DIR_TARGETS

U1 = ROBCOG_2016 / "u_1_EventData.owl"
GX7Q = DATA / "generations" / "Gx7Q_ED.owl"
MAP = ROBCOG_RVYS / "SemanticMap.owl"
TAIL = ROBCOG_RVYS / "RawData_RvYS.tail.json"

BILLION_LAUGHS = """<?xml version="1.0"?>
<!DOCTYPE rdf:RDF [
 <!ENTITY lol "lol">
 <!ENTITY lol1 "&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;">
 <!ENTITY lol2 "&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;">
 <!ENTITY lol3 "&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;">
]>
<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#">
 <rdf:Description rdf:about="http://x/a"><rdf:value>&lol3;</rdf:value></rdf:Description>
</rdf:RDF>
"""


def _edit(tmp_path: Path, source: Path, old: str, new: str, name: str = "", count: int = 1) -> Path:
    text = source.read_text()
    assert old in text, old
    out = tmp_path / (name or source.name)
    out.write_text(text.replace(old, new, count))
    return out


def _replace_text(tmp_path: Path, source: Path, element: str, new: str) -> tuple[Path, str]:
    """A copy of ``source`` with the text of its first ``<element>`` replaced; also the text before it."""
    text = source.read_text()
    i = text.index(f"<{element}")
    j = text.index(">", i) + 1
    out = tmp_path / source.name
    out.write_text(text[:j] + new + text[text.index("<", j):])
    return out, text[:i]


def _line_of(path: Path, needle: str) -> int:
    text = path.read_text()
    return text[: text.index(needle)].count("\n") + 1


def _quick(read: Callable[[Path], object], path: Path, match: str, seconds: float = 1.0) -> None:
    t0 = time.monotonic()
    with pytest.raises(InvalidLog, match=match):
        read(path)
    assert time.monotonic() - t0 < seconds


# -- the probe's findings -------------------------------------------------------------------------


@pytest.mark.parametrize("bad", ["&log;Bowl<1>", "&log;Bowl" + " " * 60 + "x"])
def test_iri_ntriples_cannot_hold_is_invalid(tmp_path: Path, bad: str) -> None:
    f = _edit(tmp_path, GX7Q, '<knowrob:objectActedOn rdf:resource="&log;Bowl_k2"/>',
              f'<knowrob:objectActedOn rdf:resource="{bad.replace("<", "&lt;").replace(">", "&gt;")}"/>')
    line = _line_of(f, "&log;Bowl&lt;1&gt;" if "<" in bad else "&log;Bowl ")
    with pytest.raises(InvalidLog, match=rf"Gx7Q_ED\.owl: line {line}, column \d+: expected an IRI without spaces, "
                                         r"control characters or any of .*, got '[< ]' in it"):
        read_event_log(f)


def test_non_numeric_dimension_in_semantic_map(tmp_path: Path) -> None:
    f, before = _replace_text(tmp_path, MAP, "knowrob:depthOfObject", "wide")
    name = before.rsplit('rdf:about="', 1)[1].split('"', 1)[0].rsplit(";", 1)[-1].rsplit("#", 1)[-1]
    with pytest.raises(InvalidLog, match=rf"SemanticMap\.owl: element <{name}>: expected a finite non-negative "
                                         r"number as knowrob:depthOfObject, got 'wide'"):
        read_semantic_map(f)


def test_integer_of_more_than_4300_digits_in_raw_json(tmp_path: Path) -> None:
    f = tmp_path / "RawData_x.json"
    f.write_text('{"timestamp": 0, "actors": [\n  {"name": "Cup_1", "pos": {"x": ' + "7" * 5000
                 + ', "y": 0, "z": 0}, "rot": {"w": 1, "x": 0, "y": 0, "z": 0}}]}')
    column = f.read_text().splitlines()[1].index("7777") + 1
    with pytest.raises(InvalidLog, match=rf"RawData_x\.json: line 2, column {column}: expected a number of at most 4300 "
                                         r"digits in document 1, got one of 5000 digits"):
        read_raw_log(f)


def test_billion_laughs_is_refused_at_once(tmp_path: Path) -> None:
    f = tmp_path / "EventData_lol.owl"
    f.write_text(BILLION_LAUGHS)
    _quick(read_event_log, f, r"EventData_lol\.owl: line 4, column \d+: expected entity 'lol1' to reference no "
                              r"other entity \(nested expansion\)")
    m = tmp_path / "SemanticMap.owl"
    m.write_text(BILLION_LAUGHS)
    _quick(read_semantic_map, m, r"SemanticMap\.owl: line 4, column \d+: expected entity 'lol1'")


def test_quadratic_blowup_is_refused_at_once(tmp_path: Path) -> None:
    f = tmp_path / "EventData_q.owl"
    head, tail = BILLION_LAUGHS.split("<!ENTITY lol ", 1)[0], BILLION_LAUGHS.split("]>", 1)[1]
    f.write_text(head + f'<!ENTITY big "{"x" * 500}">\n]>' + tail.replace("&lol3;", "&big;" * 20_000))
    _quick(read_event_log, f, rf"EventData_q\.owl: line {_line_of(f, '&big;')}, column \d+: expected entity expansion of at most "
                              r"8 characters per input byte, got more \(an entity bomb\)")


def test_millions_of_character_references_read_in_linear_time(tmp_path: Path) -> None:
    f = tmp_path / "EventData_refs.owl"
    f.write_text(BILLION_LAUGHS.split("<rdf:RDF", 1)[0].split("<!DOCTYPE", 1)[0] + "<rdf:RDF"
                 + BILLION_LAUGHS.split("<rdf:RDF", 1)[1].replace("&lol3;", "&#65;" * 2_000_000))
    _quick(read_event_log, f, r"EventData_refs\.owl: element <rdf:RDF>: expected exactly one episode individual",
           seconds=3.0)


def test_external_entity_is_refused(tmp_path: Path) -> None:
    f = tmp_path / "EventData_ext.owl"
    f.write_text(BILLION_LAUGHS.replace('<!ENTITY lol "lol">', '<!ENTITY lol SYSTEM "file:///etc/passwd">'))
    _quick(read_event_log, f, r"line 3, column \d+: expected only internal general entities, got an external entity 'lol'")


def test_nesting_200000_deep_is_refused_at_once(tmp_path: Path) -> None:
    f = tmp_path / "EventData_deep.owl"
    n = 200_000
    f.write_text('<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#">' + "<a>" * n + "</a>" * n + "</rdf:RDF>")
    _quick(read_event_log, f, r"EventData_deep\.owl: line 1, column 366: expected elements nested at most 100 deep")
    m = tmp_path / "SemanticMap.owl"
    m.write_bytes(f.read_bytes())
    _quick(read_semantic_map, m, r"SemanticMap\.owl: line 1, column 366: expected elements nested at most 100 deep")


_G1 = r"individual <http://knowrob.org/kb/unreal_log.owl#GraspingSomething_g1>: "
_END_4 = '<knowrob:endTime rdf:resource="&log;timepoint_4.0"/>'


@pytest.mark.parametrize(("old", "new", "match"), [
    (_END_4, _END_4.replace("4.0", "1e400"), _G1 + r"expected a finite time in seconds, got inf as knowrob:endTime"),
    (_END_4, _END_4.replace("4.0", "-5"), _G1 + r"expected a time from 0 to 1e\+07 s, got -5\.0 as knowrob:endTime"),
    (_END_4, _END_4.replace("4.0", "20000000"),
     _G1 + r"expected a time from 0 to 1e\+07 s, got 20000000\.0 as knowrob:endTime"),
    (_END_4, _END_4.replace("4.0", "NaN"), _G1 + r"expected a knowrob:endTime timepoint_<seconds>"),
    ('timepoint_4.5"/>\n\t\t<knowrob:subAction', 'timepoint_1e400"/>\n\t\t<knowrob:subAction',
     r"individual <http://knowrob.org/kb/unreal_log.owl#UnrealExperiment_Gx7Q>: expected a finite time in seconds, got inf"),
    (">Gx7Q<", ">Gx 7Q<", r"individual <[^>]+>: expected an episode id of 1-128 letters, digits, '_', '\.', '-', got 'Gx 7Q'"),
    ('xmlns:knowrob="http://knowrob.org/kb/knowrob.owl#"', 'xmlns:knowrob="http://knowrob.org/kb/knowrob.owl#{x}"',
     r"line 10, column \d+: expected an IRI without spaces, control characters or any of .*, got '\{' in it"),
], ids=["time-inf", "time-negative", "time-beyond-bound", "time-nan", "episode-bound-inf", "episode-id", "predicate-iri"])
def test_edited_event_log_is_invalid(tmp_path: Path, old: str, new: str, match: str) -> None:
    with pytest.raises(InvalidLog, match=r"Gx7Q_ED\.owl: " + match):
        read_event_log(_edit(tmp_path, GX7Q, old, new))


@pytest.mark.parametrize(("stamp", "message"), [
    ("-0.5", r"expected a time from 0 to 1e\+07 s, got -0\.5 as 'timestamp'"),
    ("1e400", r"expected a finite time in seconds, got inf as 'timestamp'"),
    ("1e8", r"expected a time from 0 to 1e\+07 s, got 100000000\.0 as 'timestamp'"),
])
def test_absurd_raw_timestamp_is_invalid(tmp_path: Path, stamp: str, message: str) -> None:
    f = tmp_path / "RawData_t.json"
    f.write_text('{"timestamp": 0, "actors": []}\n{"timestamp": ' + stamp + ', "actors": []}')
    with pytest.raises(InvalidLog, match=rf"RawData_t\.json: line 2, column 1: {message}"):
        read_raw_log(f)


def test_pose_value_beyond_float32_is_invalid(tmp_path: Path) -> None:
    f = tmp_path / "RawData_big.json"
    f.write_text('{"timestamp": 0, "actors": [{"name": "Cup_1", "pos": {"x": 1e300, "y": 0, "z": 0}, '
                 '"rot": {"w": 1, "x": 0, "y": 0, "z": 0}}]}')
    with pytest.raises(InvalidLog, match=r"RawData_big\.json: line 1, column \d+: expected finite numbers, got pose "
                                         r"\[1e\+300, .*\(a pose value must be at most 3\.403e\+38 in magnitude\) "
                                         r"for 'Cup_1' at t=0\.0"):
        read_raw_log(f)
    m, _ = _replace_text(tmp_path, MAP, "knowrob:translation", "1e300 0 0")
    with pytest.raises(InvalidLog, match=r"SemanticMap\.owl: element <Transformation_\w+>: expected 3 finite "
                                         r"numbers as knowrob:translation, got '1e300 0 0'"):
        read_semantic_map(m)


# -- hypothesis over every reader -------------------------------------------------------------------

BUDGET = {"eventdata-2016-u_0": 50, "eventdata-2017-RvYS": 30}


@pytest.mark.parametrize("target", TARGETS, ids=[t.name for t in TARGETS])
def test_mutated_logs_read_cleanly_or_raise_invalid_log(target: Target, tmp_path: Path) -> None:
    @settings(max_examples=BUDGET.get(target.name, 200), deadline=None, derandomize=True, database=None,
              suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
    @given(rng=st.randoms(use_true_random=False), steps=st.integers(1, 3))
    def check(rng: random.Random, steps: int) -> None:
        outcome = run_one(target, mutate(target, rng, steps), tmp_path, limit=5.0)
        assert outcome.kind in ("ok", "invalid"), outcome.detail

    check()


def test_the_real_files_read_cleanly(tmp_path: Path) -> None:
    for target in TARGETS:
        assert run_one(target, target.base, tmp_path).kind == "ok", target.name


# -- the memory and the edges ------------------------------------------------------------------------


def _bad_inputs(tmp_path: Path) -> list[Path]:
    """One folder per malformed episode, each a finding above or a mutation that the readers refuse."""
    cases: list[tuple[str, bytes]] = [
        ("EventData_lol.owl", BILLION_LAUGHS.encode()),
        (GX7Q.name, GX7Q.read_bytes().replace(b'"&log;Bowl_k2"/>', b'"&log;Bowl&lt;k2"/>', 1)),
        (GX7Q.name, GX7Q.read_bytes().replace(b"timepoint_4.0", b"timepoint_1e400", 1)),
        (GX7Q.name, GX7Q.read_bytes().replace(b">Gx7Q<", b">Gx 7Q<", 1)),
    ]
    tmp_path.mkdir()
    rng = random.Random(7)
    for target in TARGETS[:5]:
        while True:
            data = mutate(target, rng, 2)
            if run_one(target, data, tmp_path).kind == "invalid":
                cases.append((target.file_name, data))
                break
    dirs = []
    for k, (name, data) in enumerate(cases):
        d = tmp_path / f"case{k}"
        d.mkdir()
        (d / name).write_bytes(data)
        dirs.append(d)
    return dirs


def test_bad_directories_leave_the_memory_unchanged(memory: Memory, tmp_path: Path) -> None:
    ingest_paths(memory, ROBCOG_2016 / "u_1_EventData.owl")
    before = _snapshot(memory)
    rng = random.Random(11)
    for k, target in enumerate(DIR_TARGETS):
        refused = 0
        while refused < 3:
            case = tmp_path / f"{k}-{refused}"
            if run_one(target, mutate(target, rng, 2), case).kind != "invalid":
                continue
            refused += 1
            with pytest.raises(InvalidLog, match=rf"^{case}/"):
                for src in discover([case_root(target, case)]):
                    memory.ingest(read_episode(src))
            assert _snapshot(memory) == before, (target.name, case)
    assert [i.id for i in Memory(memory.settings).episodes()] == ["u_1"]


def _snapshot(memory: Memory) -> tuple[bytes, list[str]]:
    return memory.catalog_path.read_bytes(), sorted(p.name for p in (memory.root / "episodes").iterdir())


def test_bad_input_leaves_the_memory_unchanged(memory: Memory, tmp_path: Path) -> None:
    ingest_paths(memory, ROBCOG_2016)
    before = _snapshot(memory)
    for d in _bad_inputs(tmp_path / "bad"):
        with pytest.raises(InvalidLog, match=rf"^{d}/"):
            for src in discover([d]):
                memory.ingest(read_episode(src))
        assert _snapshot(memory) == before, d
    reopened = Memory(memory.settings)
    assert [i.id for i in reopened.episodes()] == ["u_0", "u_1"]


def test_memory_refuses_non_finite_times(memory: Memory) -> None:
    (src,) = discover([GX7Q])
    episode = read_episode(src)
    episode.graph.set((rdflib.URIRef(episode.iri), rdflib.URIRef("http://knowrob.org/kb/knowrob.owl#endTime"),
                       rdflib.Literal(float("inf"))))
    with pytest.raises(ValueError, match=r"expected finite episode times, got start 0\.0 and end inf"):
        memory.ingest(episode)
    assert memory.episodes() == []


def test_cli_ingest_prints_one_line_and_exits_1(tmp_path: Path) -> None:
    from typer.testing import CliRunner

    from server.cli import app

    runner = CliRunner()
    for d in _bad_inputs(tmp_path / "bad")[:4]:
        r = runner.invoke(app, ["--data-dir", str(tmp_path / "kb-data"), "ingest", str(d)])
        assert r.exit_code == 1, r.output
        lines = [line for line in r.output.splitlines() if line.strip()]
        assert len(lines) == 1 and lines[0].startswith(f"Error: {d}/"), r.output


@pytest.mark.prolog
def test_upload_of_bad_logs_is_422_json(engine: object, real_settings: object, tmp_path: Path) -> None:
    from fastapi.testclient import TestClient

    from server.app import create_app

    settings = real_settings.model_copy(update={"api_token": "fuzz-token"})  # type: ignore[attr-defined]
    headers = {"Authorization": "Bearer fuzz-token"}
    with TestClient(create_app(settings, engine=engine), raise_server_exceptions=False) as client:
        before = client.get("/api/episodes").json()
        for d in _bad_inputs(tmp_path / "bad"):
            (f,) = d.iterdir()
            r = client.post("/api/episodes", files=[("files", (f.name, f.read_bytes()))], headers=headers)
            assert r.status_code == 422, r.text
            body = r.json()
            assert body["error"]["kind"] == "invalid_log" and f"{f.name}: " in body["error"]["message"], body
        assert client.get("/api/episodes").json() == before
