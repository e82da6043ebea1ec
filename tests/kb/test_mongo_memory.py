"""The memory with MongoDB as its system of record, over the wire protocol (nx-27017)."""
from __future__ import annotations

import shutil
import threading

import numpy as np
import pytest
import rdflib

from kb._mongo_poses import BucketCache, LazyPoseTable
from kb.errors import EpisodeBusy, EpisodeNotFound
from kb.memory import Memory
from kb.model import Episode, PoseTable
from kb.mongo import MongoMemory
from kb.readers import discover, read_episode
from kb.settings import Settings
from kb.watch import Watcher
from server.errors import status_of
from tests.conftest import ROBCOG_RVYS
from tests.mongo_server import hold_pose_writes

pytestmark = pytest.mark.mongo

EX = rdflib.Namespace("http://knowrob.org/kb/unreal_log.owl#")
KR = rdflib.Namespace("http://knowrob.org/kb/knowrob.owl#")


def _episode(tag: str = "T1") -> Episode:
    """2,500 samples of Cup_1 every 10 ms (x = sample number), 10 of its bone every 0.5 s; a cloud and a view."""
    g = rdflib.Graph()
    ep = EX[f"UnrealExperiment_{tag}"]
    g.add((ep, rdflib.RDF.type, KR.UnrealExperiment))
    g.add((ep, KR.experiment, rdflib.Literal(tag)))
    g.add((EX.Cup_1, KR.depthOfObject, rdflib.Literal(0.08, datatype=rdflib.XSD.double)))
    g.add((EX.Cup_1, rdflib.RDFS.label, rdflib.Literal("Tasse", lang="de")))
    g.add((EX.Cup_1, KR.partOf, rdflib.BNode("b0")))
    names = ["Cup_1"] * 2500 + ["Cup_1/palm"] * 10
    times = list(np.arange(2500) * 0.01) + list(np.arange(10) * 0.5)
    poses = [[float(i), 0, 0, 0, 0, 0, 1] for i in range(2510)]
    cloud = np.array([[0.0, 0.0, 0.0], [0.01, 0.02, 0.03]], dtype=np.float32)
    return Episode(tag, str(ep), "robot", g, PoseTable.from_samples(names, times, poses), "ros",
                   clouds={"Cup_1": cloud}, images={"Cup_1_0": b"\x89PNG fake view"})


def test_round_trip_without_the_data_dir(mongo_settings: Settings) -> None:
    m = Memory(mongo_settings)
    assert isinstance(m, MongoMemory)
    ep = _episode()
    info = m.ingest(ep)
    shutil.rmtree(mongo_settings.data_dir)  # the data dir is a cache: a new process rebuilds it
    again = Memory(mongo_settings)
    assert [i.id for i in again.episodes()] == ["T1"]
    assert again.info("T1").version == info.version
    assert set(again.graph("T1")) == set(ep.graph)
    table = again.poses("T1")
    assert isinstance(table, LazyPoseTable)
    assert table.tracks == ["Cup_1", "Cup_1/palm"] and len(table) == 2510
    # 12.345 s is after sample 1234 (12.34 s): x = 1234; bucket 1 of 3 is the one read.
    assert table.pose_at("Cup_1", 12.345) == [1234.0, 0, 0, 0, 0, 0, 1]
    assert table.pose_at("Cup_1", 9.995) == [999.0, 0, 0, 0, 0, 0, 1]  # the last sample of bucket 0
    assert table.pose_at("Cup_1", 10.0) == [1000.0, 0, 0, 0, 0, 0, 1]  # the first of bucket 1
    assert table.pose_at("Cup_1", -1.0) is None
    assert table.pose_at("Cup_1", 1e6) == [2499.0, 0, 0, 0, 0, 0, 1]
    assert table.pose_at("Cup_1/palm", 0.2) == [2500.0, 0, 0, 0, 0, 0, 1]
    times, poses = table.samples("Cup_1")
    assert np.array_equal(times, ep.poses.times[:2500]) and np.array_equal(poses, ep.poses.poses[:2500])
    np.testing.assert_array_equal(again.point_cloud("T1", "Cup_1"), ep.clouds["Cup_1"])
    assert again.images("T1") == {"Cup_1_0": b"\x89PNG fake view"}
    assert (again.episode_dir("T1") / "graph.nt").exists()
    again.delete("T1")
    assert again.episodes() == [] and not (again.root / "episodes" / info.dirname).exists()
    with pytest.raises(EpisodeNotFound):
        again.info("T1")
    for name in ("triples", "files", "poses"):
        assert again.db[name].count_documents({}) == 0
    m.close()
    again.close()


def test_pose_lookups_as_the_prolog_bridge_takes_them(mongo_settings: Settings) -> None:
    """The spans that ``kb_pose_at/4`` and ``kb_pose_range/5`` index answer as the embedded arrays do."""
    m = Memory(mongo_settings)
    ep = _episode()
    m.ingest(ep)
    table = m.poses("T1")
    a, b = int(table.offsets[0]), int(table.offsets[1])
    times, poses = table.times[a:b], table.poses[a:b]
    ref_t = ep.poses.times[:2500]
    for t in (0.0, 0.005, 9.99, 10.0, 10.001, 19.995, 24.99, 30.0):
        for side in ("left", "right"):
            assert times.searchsorted(t, side=side) == int(ref_t.searchsorted(t, side=side)), (t, side)
    lo, hi = times.searchsorted(9.98, side="left"), times.searchsorted(10.02, side="right")
    assert (lo, hi) == (998, 1003)
    assert np.asarray(times[lo:hi]).tolist() == pytest.approx([9.98, 9.99, 10.0, 10.01, 10.02])
    assert np.asarray(poses[lo:hi], dtype=np.float64)[:, 0].tolist() == [998, 999, 1000, 1001, 1002]
    assert poses[1500].tolist() == [1500.0, 0, 0, 0, 0, 0, 1]
    m.close()


def test_cache_stays_within_its_budget() -> None:
    cache = BucketCache(max_bytes=100_000)  # two buckets of 1,000 samples (36 kB each) fit, not three
    from kb._mongo_poses import _Bucket

    for k in range(5):
        cache.put(("e", "v", "a"), _Bucket(k, float(k), float(k + 1), np.zeros(1000), np.zeros((1000, 7), np.float32)))
    assert len(cache) == 2 and cache.bytes <= 100_000
    assert cache.find(("e", "v", "a"), 3.5, strict=False) is not None
    assert cache.find(("e", "v", "a"), 1.5, strict=False) is None  # evicted
    cache.forget("e", "v")
    assert len(cache) == 0 and cache.bytes == 0


def test_two_concurrent_ingests_one_wins(mongo_settings: Settings) -> None:
    a, b = Memory(mongo_settings), Memory(mongo_settings)
    inside, release = hold_pose_writes(a)
    results: list[object] = []
    t = threading.Thread(target=lambda: results.append(a.ingest(_episode())))
    t.start()
    assert inside.wait(30)
    with pytest.raises(EpisodeBusy, match="expected no other write of episode 'T1' under way") as busy:
        b.ingest(_episode())
    assert status_of(busy.value) == (409, "episode_busy")  # what the HTTP edge answers
    with pytest.raises(EpisodeNotFound):
        b.delete("T1")  # not committed yet: invisible
    Memory(mongo_settings).close()  # an open collects garbage, but not the version being written
    assert b.db["triples"].count_documents({}) == 5
    release.set()
    t.join(30)
    assert len(results) == 1
    b.refresh(force=True)
    assert [i.version for i in b.episodes()] == [results[0].version]  # type: ignore[attr-defined]
    assert b.db["locks"].count_documents({}) == 0
    a.close()
    b.close()


def test_a_crashed_ingest_is_collected(mongo_settings: Settings) -> None:
    m = Memory(mongo_settings)
    m.pose_store.write("T1", "deadbeef0000", _episode().poses, m.root)  # a writer that died mid-ingest
    m.db["triples"].insert_one({"s": "x", "p": "y", "o": "z", "episode": "T1", "version": "deadbeef0000"})
    assert m.episodes() == []
    Memory(mongo_settings).close()  # the next open collects what no catalog entry names
    assert m.db["poses"].count_documents({}) == 0 and m.db["triples"].count_documents({}) == 0
    m.close()


def test_watcher_sees_another_process_commit(mongo_settings: Settings) -> None:
    a, b = Memory(mongo_settings), Memory(mongo_settings)
    seen: list[list[str]] = []
    w = Watcher(b, lambda: (b.refresh(), seen.append([i.id for i in b.episodes()])), interval=60)  # polled by hand
    w.start()
    try:
        assert not w.poll()
        a.ingest(_episode())
        assert w.poll() and seen[-1] == ["T1"]
        a.delete("T1")
        assert w.poll() and seen[-1] == []
    finally:
        w.stop()
    a.close()
    b.close()


def test_real_episode_graph_matches_the_embedded_one(mongo_settings: Settings, memory: Memory) -> None:
    ep = read_episode(discover([ROBCOG_RVYS])[0])
    m = Memory(mongo_settings)
    info = m.ingest(ep)
    ref = memory.ingest(ep)
    assert (info.triples, info.samples, info.tracks) == (ref.triples, ref.samples, ref.tracks)
    fresh = Memory(mongo_settings)
    assert set(fresh.graph(ep.id)) == set(memory.graph(ep.id))
    for track in ep.poses.tracks[:5]:
        t = float(ep.poses.samples(track)[0][-1])
        assert fresh.poses(ep.id).pose_at(track, t) == memory.poses(ep.id).pose_at(track, t)
    m.close()
    fresh.close()


def test_export_reads_every_sample(mongo_settings: Settings, memory: Memory) -> None:
    from kb.export import export_poses

    ep = _episode()
    m = Memory(mongo_settings)
    m.ingest(ep)
    memory.ingest(ep)
    assert export_poses(m, "T1") == export_poses(memory, "T1")
    m.close()


@pytest.mark.prolog
def test_prolog_answers_poses_and_trajectories_from_buckets(mongo_settings: Settings) -> None:
    from queries.engine import Engine

    m = Memory(mongo_settings)
    m.ingest(_episode())
    engine = Engine(m, mongo_settings)
    try:
        r = engine.query("actor_pose('T1', 'Cup_1', 12.345, P)")
        assert list(r) == [{"P": [1234.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]}]
        # 9.98 s to 10.02 s: samples 998 to 1002, across the first two buckets.
        r = engine.query("actor_trajectory('T1', 'Cup_1', 9.98, 10.02, Tr), findall(X, member(_-[X|_], Tr), Xs)")
        assert r[0]["Xs"] == [998.0, 999.0, 1000.0, 1001.0, 1002.0]
        assert list(engine.query("actor_pose('T1', 'Cup_1', -1.0, P)")) == []
    finally:
        engine.close()
        m.close()
