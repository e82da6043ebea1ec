"""The KnowRob-2 NEEM reader: composed tf poses, triples and annotations, discovery, errors, queries."""
from __future__ import annotations

import math
import shutil
from pathlib import Path
from typing import Iterator

import bson
import pytest
from rdflib import RDFS, XSD, Literal, URIRef
from typer.testing import CliRunner

from kb.errors import InvalidLog
from kb.memory import Memory
from kb.readers import discover, read_episode, read_neem
from kb.readers.neem import read_triples
from kb.settings import Settings

NEEMS = Path(__file__).resolve().parents[1] / "data" / "neem"
FULL, TF_ONLY = NEEMS / "kitchen_full", NEEMS / "tf_only"
T0 = 1_700_000_000.0
SOMA = "http://www.ease-crc.org/ont/SOMA.owl#"
EX = "http://example.org/kitchen.owl#"
KR = "http://knowrob.org/kb/knowrob.owl#"
H = math.sqrt(0.5)

# Worked out by hand in tests/data/neem/kitchen_full/README.md: (seconds after T0, pose in map).
EXPECTED = {
    "odom": [(0, [1, 0, 0, 0, 0, H, H]), (1, [1, 1, 0, 0, 0, H, H])],
    "base_link": [(0, [1, 2, 0, 0, 0, H, H]), (1, [1, 3, 0, 0, 0, H, H]), (2, [1, 3, 0, 0, 0, 1, 0])],
    "gripper": [(0, [0.5, 2, 1, 0, 0, 0, 1]), (1, [0.5, 3, 1, 0, 0, 0, 1]), (2, [1, 2.5, 1, 0, 0, H, H])],
    "cup": [(0, [0.5, 0.25, 0.75, 0, 0, 0, 1])],
}


@pytest.mark.parametrize("neem", [FULL, TF_ONLY])
def test_composed_poses_are_the_hand_computed_ones(neem: Path) -> None:
    ep = read_neem(neem)
    assert ep.poses.tracks == sorted(EXPECTED)
    for track, samples in EXPECTED.items():
        times, poses = ep.poses.samples(track)
        assert (times - T0).tolist() == [t for t, _ in samples]
        assert poses.ravel().tolist() == pytest.approx([v for _, p in samples for v in p], abs=1e-6)


def test_triples_annotations_and_bridged_events() -> None:
    ep = read_neem(FULL)
    g = ep.graph
    assert (ep.id, ep.iri, ep.generation, ep.warnings) == ("kitchen_full", SOMA + "Episode_K7", "neem", [])
    act, sub, cup = URIRef(EX + "PickingUp_A1"), URIRef(EX + "Grasping_B2"), URIRef(EX + "Cup_C3")
    assert g.value(cup, RDFS.label) == Literal("the blue cup")
    assert g.value(act, RDFS.comment) == Literal("picks the cup from the table")
    assert g.value(act, URIRef(EX + "attempts")) == Literal(2, datatype=XSD.integer)
    assert g.value(act, URIRef(EX + "succeeded")) == Literal(True, datatype=XSD.boolean)
    assert g.value(act, URIRef(EX + "note")) == Literal("first try slipped")
    assert set(g.subjects(URIRef(KR + "inEpisode"), URIRef(ep.iri))) == {act, sub}
    assert g.value(act, URIRef(KR + "startTime")) == Literal(T0 + 0.5, datatype=XSD.double)
    assert g.value(act, URIRef(KR + "endTime")) == Literal(T0 + 2.5, datatype=XSD.double)
    assert g.value(sub, URIRef(KR + "endTime")) is None
    assert g.value(URIRef(ep.iri), URIRef(KR + "startTime")) == Literal(T0, datatype=XSD.double)


def test_discover_finds_neems_and_the_catalog_records_unix_times(memory: Memory) -> None:
    sources = discover([NEEMS])
    assert sorted(s.event_file.name for s in sources if s.neem) == ["kitchen_full", "tf_only"]
    infos = {i.id: i for i in (memory.ingest(read_episode(s)) for s in sources)}
    full = infos["kitchen_full"]
    assert (full.generation, full.start, full.end, full.events, full.tracks, full.samples) == \
        ("neem", T0, T0 + 2.5, 2, 4, 9)
    assert (infos["tf_only"].start, infos["tf_only"].end, infos["tf_only"].events) == (T0, T0 + 2, 0)
    assert [i.id for i in memory.episodes()] == ["kitchen_full", "tf_only"]


def test_neem_without_triples_ingests_and_warns(tmp_path: Path) -> None:
    ep = read_neem(TF_ONLY)
    assert len(ep.poses) == 9 and ep.warnings == [
        f"tf_only: no triples collection ({TF_ONLY / 'triples' / 'roslog' / 'triples.bson'}); the episode has poses only"]
    from server.cli import app

    result = CliRunner().invoke(app, ["--data-dir", str(tmp_path / "kb"), "ingest", str(TF_ONLY)],
                                env={"KB_PROGRESS": "false", "COLUMNS": "200"})
    assert result.exit_code == 0, result.output
    assert "Warning: tf_only: no triples collection" in result.output
    assert "tf_only" in result.stdout


def _copy(tmp_path: Path, neem: Path = FULL) -> Path:
    return Path(shutil.copytree(neem, tmp_path / neem.name))


def _rewrite(path: Path, docs: list[dict]) -> None:
    path.write_bytes(b"".join(bson.encode(d) for d in docs))


def _tf_docs(neem: Path) -> tuple[Path, list[dict]]:
    f = neem / "tf" / "roslog" / "tf.bson"
    return f, bson.decode_all(f.read_bytes())


def test_truncated_bson_names_the_document(tmp_path: Path) -> None:
    f, _ = _tf_docs(neem := _copy(tmp_path))
    f.write_bytes(f.read_bytes()[:-10])
    with pytest.raises(InvalidLog, match=r"tf\.bson: document 5, byte \d+: expected a document length within the file"):
        read_neem(neem)


@pytest.mark.parametrize("doc_index, change, position", [
    (3, lambda d: d["transform"].pop("rotation"), "document 3, field transform.rotation.x"),
    (2, lambda d: d["header"].update(stamp="noon"), "document 2, field header.stamp"),
    (4, lambda d: d.update(child_frame_id=7), "document 4, field child_frame_id"),
    (1, lambda d: d["transform"]["rotation"].update(x=0.0, y=0.0, z=0.0, w=0.0), "document 1, field transform.rotation"),
])
def test_bad_tf_field_names_document_and_field(tmp_path: Path, doc_index: int, change, position: str) -> None:
    f, docs = _tf_docs(neem := _copy(tmp_path))
    change(docs[doc_index])
    _rewrite(f, docs)
    with pytest.raises(InvalidLog, match=position) as e:
        read_neem(neem)
    assert e.value.path == str(f) and e.value.position == position


def test_frame_cycle_is_refused(tmp_path: Path) -> None:
    f, docs = _tf_docs(neem := _copy(tmp_path))
    docs[1]["header"]["frame_id"] = "gripper"  # base_link under gripper under base_link
    _rewrite(f, docs)
    with pytest.raises(InvalidLog, match="expected a tree of tf frames, got a cycle"):
        read_neem(neem)


def test_bad_triple_names_document_and_field(tmp_path: Path) -> None:
    f = _copy(tmp_path) / "triples" / "roslog" / "triples.bson"
    docs = bson.decode_all(f.read_bytes())
    docs[6].pop("o")
    _rewrite(f, docs)
    with pytest.raises(InvalidLog, match="document 6, field o: expected a field 'o'"):
        read_triples(f)
    docs[6]["o"], docs[2]["s"] = "x", "not an iri"
    _rewrite(f, docs)
    with pytest.raises(InvalidLog, match="document 2, field s: expected an IRI, got 'not an iri'"):
        read_triples(f)


def test_malformed_neem_stores_nothing(tmp_path: Path, memory: Memory) -> None:
    f, _ = _tf_docs(neem := _copy(tmp_path))
    f.write_bytes(b"\x05\x00\x00\x00\x01")  # a document without its terminator
    with pytest.raises(InvalidLog):
        for src in discover([neem]):
            memory.ingest(read_episode(src))
    assert memory.episodes() == []


@pytest.fixture(scope="module")
def neem_engine(tmp_path_factory: pytest.TempPathFactory) -> Iterator[object]:
    from queries.engine import Engine

    m = Memory(Settings(data_dir=tmp_path_factory.mktemp("neem") / "kb-data", _env_file=None))
    for src in discover([NEEMS]):
        m.ingest(read_episode(src))
    e = Engine(m)
    yield e
    e.close()


@pytest.mark.prolog
def test_queries_over_a_neem(neem_engine) -> None:
    rows = neem_engine.query("occurs(kitchen_full, E, S, End)")
    assert sorted((r["E"], r["S"], r["End"]) for r in rows) == sorted([
        (EX + "PickingUp_A1", T0 + 0.5, T0 + 2.5), (EX + "Grasping_B2", T0 + 1.0, "inf")])
    assert neem_engine.query(f"type('{EX}Grasping_B2', '{SOMA}Grasping')") == [{}]
    assert neem_engine.query(f"type('{EX}Cup_C3', 'http://www.ontologydesignpatterns.org/ont/dul/DUL.owl#PhysicalObject')") == [{}]
    [row] = neem_engine.query(f"actor_pose(kitchen_full, log:gripper, {T0 + 1.5}, P)")
    assert row["P"] == pytest.approx([0.5, 3, 1, 0, 0, 0, 1], abs=1e-6)
    [row] = neem_engine.query(f"actor_pose(tf_only, base_link, {T0 + 2}, P)")
    assert row["P"] == pytest.approx([1, 3, 0, 0, 0, 1, 0], abs=1e-6)
    assert neem_engine.query(f"actor_pose(tf_only, log:gripper, {T0 - 1}, P)") == []


@pytest.mark.parametrize("change", [
    lambda d: d.update(extra="another layout"),
    lambda d: d["transform"].update(translation={k: int(v) if v.is_integer() else v
                                                 for k, v in d["transform"]["translation"].items()}),
])
def test_documents_of_another_layout_read_the_same(tmp_path: Path, change) -> None:
    f, docs = _tf_docs(neem := _copy(tmp_path, TF_ONLY))
    for d in docs[::2]:
        change(d)
    _rewrite(f, docs)
    ep = read_neem(neem)
    for track, samples in EXPECTED.items():
        times, poses = ep.poses.samples(track)
        assert poses.ravel().tolist() == pytest.approx([v for _, p in samples for v in p], abs=1e-6)


# -- the fuzzer's findings -------------------------------------------------------------------------------


def _triples(neem: Path) -> tuple[Path, list[dict]]:
    f = neem / "triples" / "roslog" / "triples.bson"
    return f, bson.decode_all(f.read_bytes())


@pytest.mark.parametrize("doc_index, change, position, message", [
    (3, lambda d: d["transform"]["translation"].update(x={"a": 1.0}), "document 3, field transform.translation.x",
     "expected a number, got {'a': 1.0}"),
    (0, lambda d: d["header"].update(frame_id=b"\x00\xff"), "document 0, field header.frame_id",
     "expected a frame id, got b'\\x00\\xff'"),
    (0, lambda d: d["header"].update(stamp={"secs": "noon", "nsecs": 0}), "document 0, field header.stamp",
     "expected a BSON date or seconds, got {'secs': 'noon', 'nsecs': 0}"),
    (2, lambda d: d.update(child_frame_id="/"), "document 2, field child_frame_id", "expected a UTF-8 frame id, got b'/'"),
], ids=["sub-document-for-number", "binary-frame-id", "string-seconds", "empty-frame-id-in-columns"])
def test_mistyped_tf_field_in_the_common_layout(tmp_path: Path, doc_index: int, change, position: str,
                                                message: str) -> None:
    f, docs = _tf_docs(neem := _copy(tmp_path))
    change(docs[doc_index])
    _rewrite(f, docs)
    with pytest.raises(InvalidLog) as e:
        read_neem(neem)
    assert (e.value.path, e.value.position, e.value.detail) == (str(f), position, message)


@pytest.mark.parametrize("doc_index, field, value, message", [
    (2, "s", "http://x/a b", "expected an IRI without spaces, control characters or any of <>\"{}|^`\\, got ' ' in it: "
     "'http://x/a b'"),
    (5, "p", "http://x/`p", "expected an IRI without spaces, control characters or any of <>\"{}|^`\\, got '`' in it: "
     "'http://x/`p'"),
    (3, "o", "_:a b", "expected a blank node label of letters, digits, '_', '-', '.': '_:a b'"),
    (5, "o", float("nan"), "expected a finite time in seconds, got nan"),
    (9, "o", float("inf"), "expected a finite time in seconds, got inf"),
], ids=["s-space", "p-backtick", "o-blank-node", "interval-begin-nan", "interval-begin-inf"])
def test_triple_the_memory_cannot_store_names_document_and_field(tmp_path: Path, doc_index: int, field: str,
                                                                 value: object, message: str) -> None:
    f, docs = _triples(neem := _copy(tmp_path))
    docs[doc_index][field] = value
    _rewrite(f, docs)
    with pytest.raises(InvalidLog) as e:
        read_neem(neem)
    assert (e.value.path, e.value.position, e.value.detail) == (str(f), f"document {doc_index}, field {field}", message)


def test_second_episode_names_its_document(tmp_path: Path) -> None:
    f, docs = _triples(neem := _copy(tmp_path))
    docs.append({**docs[0], "s": EX + "Episode_2"})
    _rewrite(f, docs)
    with pytest.raises(InvalidLog) as e:
        read_neem(neem)
    assert (e.value.path, e.value.position, e.value.detail) == (
        str(f), f"document {len(docs) - 1}, field s",
        f"expected at most one soma:Episode individual, got '{SOMA}Episode_K7' and '{EX}Episode_2'")


def test_annotation_iri_the_memory_cannot_store(tmp_path: Path) -> None:
    f = (neem := _copy(tmp_path)) / "annotations" / "roslog" / "annotations.bson"
    docs = bson.decode_all(f.read_bytes())
    docs[1]["s"] = "http://x/a b"
    _rewrite(f, docs)
    with pytest.raises(InvalidLog, match=r"annotations\.bson: document 1, field s: expected an IRI without spaces"):
        read_neem(neem)


def test_translation_beyond_float32_is_refused(tmp_path: Path) -> None:
    f, docs = _tf_docs(neem := _copy(tmp_path))
    docs[0]["transform"]["translation"]["z"] = -1e308
    _rewrite(f, docs)
    with pytest.raises(InvalidLog) as e:
        read_neem(neem)
    assert (e.value.path, e.value.position) == (str(f), "document 0, field transform.translation")
    assert e.value.detail == "expected metres of magnitude at most 3.403e+38, got [1.0, 0.0, -1e+308]"
    for d in docs[:2]:  # each within float32, their sum not
        d["transform"]["translation"]["z"], d["transform"]["rotation"] = 3e38, {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}
    _rewrite(f, docs)
    with pytest.raises(InvalidLog, match=r"tf\.bson: frame 'base_link': expected map positions of magnitude at most "
                                         r"3\.403e\+38 metres, got 6e\+38 composed up the tf tree"):
        read_neem(neem)
