"""Exports of stored episodes (RDF, poses) and the round trip through an exported directory."""
from __future__ import annotations

import csv
import io
import json
from pathlib import Path

import numpy as np
import pyoxigraph as ox
import pytest
import rdflib
from typer.testing import CliRunner

from kb.errors import InvalidLog
from kb.export import export_episode_dir, export_graph, export_poses
from kb.memory import Memory
from kb.readers import discover, read_episode
from kb.settings import Settings
from server.cli import app

runner = CliRunner()
U1 = rdflib.URIRef("urn:episodic-kb:episode:u_1")
# The questions asked of both memories: the literature's bowl query without poses, every
# event, and the RvYS right hand's pose at the start and at the last timepoint (Makefile demo).
QUESTIONS = [
    "subclass_of(Object, 'bowl'), episode(Episode), occurs(Episode, Event, GraspStart, GraspTime), "
    "type(Event, 'GraspingSomething'), property(Event, 'objectActedOn', Object), "
    "occurs(Episode, TouchEvent, TouchStart, TouchEnd), type(TouchEvent, 'TouchingSituation'), "
    "property(TouchEvent, 'inContact', Object), property(TouchEvent, 'inContact', Surface), "
    "not(Object==Surface), time_between(GraspStart, TouchStart, TouchEnd)",
    "occurs(Episode, Event, Start, End), type(Event, Class)",
    "member(T, [0.0, 'timepoint_5.742653']), actor_pose('RvYS', 'RightHand_uNGy', T, Pose)",
    "object_dimensions(O, D)",
]


def test_graph_formats_hold_the_episode(real_memory: Memory) -> None:
    n = real_memory.info("u_1").triples
    turtle = rdflib.Graph().parse(data=export_graph(real_memory, "u_1", "turtle"), format="turtle")
    assert len(turtle) == n
    for fmt, rdf in (("trig", ox.RdfFormat.TRIG), ("nquads", ox.RdfFormat.N_QUADS),
                     ("jsonld", ox.RdfFormat.JSON_LD)):
        quads = list(ox.parse(export_graph(real_memory, "u_1", fmt), format=rdf))
        assert len(quads) == n and {q.graph_name.value for q in quads} == {str(U1)}, fmt
    with pytest.raises(ValueError, match="expected a graph format"):
        export_graph(real_memory, "u_1", "xml")


def test_poses_csv_is_exact(real_memory: Memory) -> None:
    poses = real_memory.poses("RvYS")
    rows = list(csv.reader(io.StringIO(export_poses(real_memory, "RvYS", "csv").decode())))
    assert rows[0] == ["track", "t", "x", "y", "z", "qx", "qy", "qz", "qw"] and len(rows) == len(poses) + 1
    assert np.array_equal(np.array([[float(v) for v in r[2:]] for r in rows[1:]], np.float32), poses.poses)
    assert [float(r[1]) for r in rows[1:]] == poses.times.tolist()


def test_poses_parquet(real_memory: Memory) -> None:
    pq = pytest.importorskip("pyarrow.parquet")
    import pyarrow as pa

    table = pq.read_table(pa.BufferReader(export_poses(real_memory, "RvYS", "parquet")))
    poses = real_memory.poses("RvYS")
    assert table.num_rows == len(poses) and table.column_names[:2] == ["track", "t"]
    assert np.array_equal(table.column("qw").to_numpy(), poses.poses[:, 6])


@pytest.mark.prolog
@pytest.mark.parametrize("poses_format", ["csv", "parquet"])
def test_round_trip_gives_the_same_answers(real_memory: Memory, engine: object, tmp_path: Path,
                                           poses_format: str) -> None:
    if poses_format == "parquet":
        pytest.importorskip("pyarrow")
    from queries.engine import Engine

    for info in real_memory.episodes():
        export_episode_dir(real_memory, info.id, tmp_path / "out", poses_format)
    sources = discover([tmp_path / "out"])
    assert sorted(s.event_file.parent.name for s in sources) == ["RvYS", "u_0", "u_1"]
    copy = Memory(Settings(data_dir=tmp_path / "copy", _env_file=None))
    for src in sources:
        copy.ingest(read_episode(src))
    assert {(i.id, i.iri, i.triples, i.samples) for i in copy.episodes()} == \
        {(i.id, i.iri, i.triples, i.samples) for i in real_memory.episodes()}
    other = Engine(copy)
    try:
        for q in QUESTIONS:
            want = sorted(json.dumps(s, sort_keys=True) for s in engine.query(q))  # type: ignore[attr-defined]
            got = sorted(json.dumps(s, sort_keys=True) for s in other.query(q))
            assert got == want and want, q
    finally:
        other.close()


def test_cli_export(real_settings: Settings, tmp_path: Path) -> None:
    base = ["--data-dir", str(real_settings.data_dir), "export", "u_1"]
    r = runner.invoke(app, [*base, "--format", "nquads", "--out", str(tmp_path / "u_1.nq")])
    assert r.exit_code == 0, r.output
    quads = list(ox.parse(path=tmp_path / "u_1.nq", format=ox.RdfFormat.N_QUADS))
    assert len(quads) == Memory(real_settings).info("u_1").triples
    r = runner.invoke(app, [*base, "--format", "rdfxml"])
    assert r.exit_code == 2 and "expected --format among turtle, trig, nquads, jsonld" in r.output
    r = runner.invoke(app, [*base, "--dir", str(tmp_path / "d")])
    assert r.exit_code == 0 and sorted(p.name for p in (tmp_path / "d" / "u_1").iterdir()) == \
        ["episode.json", "graph.trig", "poses.csv"]
    r = runner.invoke(app, ["--data-dir", str(real_settings.data_dir), "export", "nope"])
    assert r.exit_code == 1 and "no episode 'nope'" in r.output


# -- malformed exported directories (the fuzzer's findings) ---------------------------------------------


@pytest.fixture
def kitchen_dir(tmp_path: Path) -> Path:
    """The directory ``kb export --dir`` writes for the kitchen NEEM."""
    from kb.readers import read_neem

    memory = Memory(Settings(data_dir=tmp_path / "kb-data", _env_file=None))
    memory.ingest(read_neem(Path(__file__).resolve().parents[1] / "data" / "neem" / "kitchen_full"))
    return export_episode_dir(memory, "kitchen_full", tmp_path / "out")


def _read_dir(d: Path) -> None:
    for src in discover([d]):
        read_episode(src)


@pytest.mark.parametrize("file, edit, position, message", [
    ("episode.json", lambda t: t.replace('"id"', '"x"'), "field id",
     "expected an episode id of 1-128 letters, digits, '_', '.', '-', got none"),
    ("episode.json", lambda t: t.replace('"kitchen_full"', '"../../x"'), "field id",
     "expected an episode id of 1-128 letters, digits, '_', '.', '-', got '../../x'"),
    ("episode.json", lambda t: t.replace("Episode_K7", "Episode K7"), "field iri",
     "expected an absolute IRI N-Triples can hold, got 'http://www.ease-crc.org/ont/SOMA.owl#Episode K7'"),
    ("episode.json", lambda t: t.replace('"ros"', '"lefty"'), "field convention",
     "expected null or one of ('ros', 'unreal'), got 'lefty'"),
    ("episode.json", lambda t: "[" * 5000 + "]" * 5000, "line 1", "expected JSON, got: RecursionError"),
    ("episode.json", lambda t: "[]", "line 1", "expected a JSON object, got list"),
    ("episode.json", lambda t: t.replace(",", "", 1), "line 3, column 2", "expected JSON, got: Expecting ',' delimiter"),
    # a statement with no object before the export's first line: the position does not depend on how
    # many prefix lines the export's header has
    ("graph.trig", lambda t: "<http://example.org/a> <http://example.org/b> {\n" + t, "line 1",
     "expected TriG, got: objectList expected"),
    ("graph.trig", lambda t: t.replace("1700000000.5", "Infinity"), "individual <http://example.org/kitchen.owl#PickingUp_A1>",
     "expected a finite time in seconds as knowrob:startTime, got 'inf'"),
    ("graph.trig", lambda t: t.replace("}", "(" * 3000 + ")" * 3000 + "}", 1), "line 1",
     "expected TriG, got RecursionError: maximum recursion depth exceeded"),
    ("poses.csv", lambda t: t.replace("track", "name"), "line 1",
     "expected the header track,t,x,y,z,qx,qy,qz,qw, got 'name,t,x,y,z,qx,qy,qz,qw'"),
    ("poses.csv", lambda t: t.replace(",0.5,", ",1e400,", 1), "line 5, column 3",
     "expected a finite number of magnitude at most 3.403e+38, got '1e400'"),
    ("poses.csv", lambda t: t.replace(",0.5,", ",1.2.3,", 1), "line 5, column 3",
     "expected a finite number of magnitude at most 3.403e+38, got '1.2.3'"),
    ("poses.csv", lambda t: t.replace("1700000000.0", "nan", 1), "line 2, column 2",
     "expected a finite number of magnitude at most inf, got 'nan'"),
    ("poses.csv", lambda t: t.replace("base_link", "", 1), "line 2, column 1", "expected a track name, got ''"),
], ids=["json-no-id", "json-id-path", "json-iri-space", "json-convention", "json-deep", "json-list", "json-syntax",
        "trig-syntax", "trig-time-inf", "trig-deep", "csv-header", "csv-huge", "csv-not-a-number", "csv-time-nan",
        "csv-no-track"])
def test_malformed_exported_file_names_file_and_position(kitchen_dir: Path, file: str, edit, position: str,
                                                         message: str) -> None:
    f = kitchen_dir / file
    f.write_text(edit(f.read_text()))
    with pytest.raises(InvalidLog) as e:
        _read_dir(kitchen_dir)
    assert (e.value.path, e.value.position, e.value.detail[:len(message)]) == (str(f), position, message)


def test_poses_csv_of_other_bytes_than_utf8(kitchen_dir: Path) -> None:
    f = kitchen_dir / "poses.csv"
    f.write_bytes(f.read_bytes().replace(b"base_link", b"base\xfflink", 1))
    with pytest.raises(InvalidLog, match=r"poses\.csv: byte \d+: expected UTF-8 text, got byte b'\\xff'"):
        _read_dir(kitchen_dir)
