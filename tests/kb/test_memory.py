"""The memory: persistence, idempotent re-ingest, atomicity under kill, both pose backends."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path
from typing import IO

import mongomock
import numpy as np
import pytest
import rdflib

from kb.errors import EpisodeNotFound, InvalidLog, StoreError
from kb.memory import Memory
from kb.model import Episode, PoseTable
from kb.posestore import MongoPoseStore
from kb.readers import discover, read_episode
from kb.settings import Settings
from tests.conftest import ROBCOG_2016, ROBCOG_RVYS, ingest_paths
from tests.mongo_server import stop_process

ROOT = Path(__file__).resolve().parents[2]


def test_ingest_reports_counts(memory: Memory) -> None:
    infos = {i.id: i for i in ingest_paths(memory, ROBCOG_2016, ROBCOG_RVYS)}
    assert {k: (v.events, v.event_types) for k, v in infos.items()} == {
        "u_0": (68, {"GraspingSomething": 4, "TouchingSituation": 64}),
        "u_1": (14, {"GraspingSomething": 3, "TouchingSituation": 11}),
        "RvYS": (133, {"FurnitureStateClosed": 17, "TouchingSituation": 116}),
    }
    assert (infos["u_0"].start, infos["u_0"].end) == (0.0, 75.816933)
    assert (infos["u_1"].start, infos["u_1"].end) == (0.0, 38.666645)
    assert infos["RvYS"].end == 5.742653
    # head excerpt: 225+3+13+69+29+14 actor entries plus 17 bones per hand entry; tail: 2 hands.
    assert infos["RvYS"].samples == len(memory.poses("RvYS"))
    assert infos["u_0"].samples == 0 and infos["u_0"].convention is None


def test_restart_brings_everything_back(settings: Settings) -> None:
    m1 = Memory(settings)
    ingest_paths(m1, ROBCOG_2016, ROBCOG_RVYS)
    triples = {i.id: len(m1.graph(i.id)) for i in m1.episodes()}
    pose = m1.poses("RvYS").pose_at("RightHand_uNGy", 0.0)
    m2 = Memory(settings)
    assert [i.id for i in m2.episodes()] == ["RvYS", "u_0", "u_1"]
    assert {i.id: len(m2.graph(i.id)) for i in m2.episodes()} == triples
    assert m2.poses("RvYS").pose_at("RightHand_uNGy", 0.0) == pose
    ds = m2.dataset()
    assert len(list(ds.graphs())) >= 3
    assert sum(triples.values()) == sum(len(g) for g in ds.graphs() if str(g.identifier).startswith("urn:episodic-kb"))


def test_reingest_replaces(memory: Memory) -> None:
    (src,) = discover([ROBCOG_2016 / "u_1_EventData.owl"])
    first = memory.ingest(read_episode(src))
    second = memory.ingest(read_episode(src))
    assert [i.id for i in memory.episodes()] == ["u_1"]
    assert first.version != second.version
    assert second.triples == first.triples
    dirs = sorted(p.name for p in (memory.root / "episodes").iterdir())
    assert dirs == [second.dirname]


def test_bad_input_changes_nothing(memory: Memory, tmp_path: Path) -> None:
    ingest_paths(memory, ROBCOG_2016)
    before = (memory.root / "catalog.json").read_bytes()
    bad = tmp_path / "EventData_u_1.owl"
    bad.write_text((ROBCOG_2016 / "u_1_EventData.owl").read_text()[:5000])
    with pytest.raises(InvalidLog, match=r"EventData_u_1\.owl: line \d+, column \d+"):
        ingest_paths(memory, bad)
    assert (memory.root / "catalog.json").read_bytes() == before
    assert len(memory.graph("u_1")) == 205


def test_delete(memory: Memory) -> None:
    ingest_paths(memory, ROBCOG_2016)
    memory.delete("u_0")
    assert [i.id for i in memory.episodes()] == ["u_1"]
    with pytest.raises(EpisodeNotFound, match=r"no episode 'u_0' is stored"):
        memory.delete("u_0")
    assert "u_0" not in memory and "u_1" in memory


def _kill_target_script(data_dir: Path) -> str:
    """A process that reads a large episode once, then per ``go`` line forks a child that re-ingests
    it forever (printing its pid first) and reports ``reaped`` once the child is killed."""
    return textwrap.dedent(f"""
        import os, sys, numpy as np
        sys.path.insert(0, {str(ROOT)!r})
        from kb.memory import Memory
        from kb.model import PoseTable
        from kb.readers import discover, read_episode
        from kb.settings import Settings
        (src,) = discover([{str(ROBCOG_2016 / 'u_0_EventData.owl')!r}])
        ep = read_episode(src)
        n = 3_000_000
        t = np.arange(n, dtype=float) / 60.0
        poses = np.tile(np.array([0, 0, 0, 0, 0, 0, 1], np.float32), (n, 1))
        ep.poses = PoseTable(["Bowl_10xN6"], [0, n], t, poses)
        for line in sys.stdin:
            pid = os.fork()
            if pid == 0:
                m = Memory(Settings(data_dir={str(data_dir)!r}, _env_file=None))
                print(os.getpid(), flush=True)
                while True:
                    m.ingest(ep)
            os.waitpid(pid, 0)
            print("reaped", flush=True)
    """)


def test_kill_mid_ingest_leaves_episode_absent_or_complete(tmp_path: Path) -> None:
    data_dir = tmp_path / "kb-data"
    rng = np.random.default_rng(7)
    outcomes = []
    with subprocess.Popen([sys.executable, "-c", _kill_target_script(data_dir)],
                          stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True) as target:
        assert target.stdin is not None and target.stdout is not None
        try:
            _kill_at(target.stdin, target.stdout, rng.uniform(0.0, 0.8, size=20), data_dir, outcomes)
        finally:
            target.kill()
    assert len(outcomes) == 20  # each kill ended in one of the two allowed states
    assert sorted(p.name for p in (data_dir / "staging").iterdir()) == [".lock"]


def _kill_at(stdin: IO[str], stdout: IO[str], moments: np.ndarray, data_dir: Path, outcomes: list[str]) -> None:
    """Kill a fresh ingesting child at each moment (seconds after it started), then check the memory."""
    from kb.verify import verify_data_dir

    for moment in moments:
        stdin.write("go\n")
        stdin.flush()
        child = int(stdout.readline())
        time.sleep(float(moment))
        os.kill(child, signal.SIGKILL)
        assert stdout.readline() == "reaped\n"
        m = Memory(Settings(data_dir=data_dir, _env_file=None))
        infos = m.episodes()
        if not infos:
            outcomes.append("absent")
            continue
        (info,) = infos
        assert info.id == "u_0" and info.samples == 3_000_000 and info.events == 68
        assert len(m.graph("u_0")) == info.triples
        assert len(m.poses("u_0")) == 3_000_000
        assert sorted(p.name for p in (data_dir / "episodes").iterdir()) == [info.dirname]
        assert [f.level for f in verify_data_dir(data_dir)] == ["ok"]
        outcomes.append("complete")


def _tiny_episode() -> Episode:
    g = rdflib.Graph()
    ex = rdflib.Namespace("http://knowrob.org/kb/unreal_log.owl#")
    kr = rdflib.Namespace("http://knowrob.org/kb/knowrob.owl#")
    g.add((ex.UnrealExperiment_T1, rdflib.RDF.type, kr.UnrealExperiment))
    g.add((ex.UnrealExperiment_T1, kr.experiment, rdflib.Literal("T1")))
    names = ["Cup_1"] * 2500 + ["Cup_1/palm"] * 10
    times = list(np.arange(2500) * 0.01) + list(np.arange(10) * 0.5)
    poses = [[float(i), 0, 0, 0, 0, 0, 1] for i in range(2510)]
    return Episode("T1", str(ex.UnrealExperiment_T1), "robot", g, PoseTable.from_samples(names, times, poses), "ros")


def test_mongo_backend_round_trip(settings: Settings) -> None:
    coll = mongomock.MongoClient()["kb"]["poses"]
    m = Memory(settings, pose_store=MongoPoseStore(coll))
    ep = _tiny_episode()
    info = m.ingest(ep)
    assert coll.count_documents({"episode": "T1", "version": info.version}) == 3 + 1  # 2500 → 3 buckets, bones 1
    table = m.poses("T1")
    assert table.tracks == ["Cup_1", "Cup_1/palm"]
    assert table.pose_at("Cup_1", 12.345) == ep.poses.pose_at("Cup_1", 12.345)
    assert [ix["key"] for ix in coll.list_indexes() if ix["name"] == "episode_actor_time"] == [
        {"episode": 1, "actor": 1, "t0": 1}] or "episode_actor_time" in coll.index_information()
    info2 = m.ingest(ep)
    assert coll.count_documents({"episode": "T1"}) == 4
    assert coll.count_documents({"version": info.version}) == 0
    # garbage of an uncommitted version is removed on open
    MongoPoseStore(coll).write("T1", "deadbeef0000", ep.poses, Path(settings.data_dir))
    Memory(settings, pose_store=MongoPoseStore(coll))
    assert coll.count_documents({"version": "deadbeef0000"}) == 0
    assert coll.count_documents({"version": info2.version}) == 4


@pytest.mark.mongo
def test_mongo_backend_over_the_wire(settings: Settings, tmp_path: Path) -> None:
    import socket

    import pymongo

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    exe = Path(sys.executable).with_name("nx-27017")
    proc = subprocess.Popen([str(exe), "--host", "127.0.0.1", "-p", str(port), "--db", str(tmp_path / "nx.db"),
                             "--log-file", str(tmp_path / "nx.log"), "--pid-file", str(tmp_path / "nx.pid")],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        client = pymongo.MongoClient(f"mongodb://127.0.0.1:{port}", serverSelectionTimeoutMS=2000)
        deadline = time.monotonic() + 60
        while True:  # the server takes a few seconds to start on a loaded machine
            try:
                client.admin.command("ping")
                break
            except pymongo.errors.PyMongoError:
                assert proc.poll() is None, (tmp_path / "nx.log").read_text()[-2000:]
                assert time.monotonic() < deadline, "nx-27017 did not answer within 60 s"
                time.sleep(0.2)
        s2 = Settings(data_dir=settings.data_dir, mongo_uri=f"mongodb://127.0.0.1:{port}", _env_file=None)
        m = Memory(s2)
        assert m.pose_store.name == "mongo"
        ep = _tiny_episode()
        m.ingest(ep)
        again = Memory(s2)
        assert again.poses("T1").pose_at("Cup_1", 7.0) == ep.poses.pose_at("Cup_1", 7.0)
        assert again.poses("T1").pose_at("Cup_1/palm", 0.2) == [0.0 + 2500, 0, 0, 0, 0, 0, 1]
        m.close()
        again.close()
        client.close()
    finally:
        stop_process(proc)


def test_missing_catalog_keeps_the_data(settings: Settings) -> None:
    m = Memory(settings)
    ingest_paths(m, ROBCOG_2016)
    (m.root / "catalog.json").unlink()
    with pytest.raises(StoreError, match=r"catalog.json' beside 2 episode directories, got none"):
        Memory(settings)
    assert len(list((m.root / "episodes").iterdir())) == 2
