"""Shared fixtures: settings in a temporary data dir, memories, a session-scoped engine."""
from __future__ import annotations

import uuid
from pathlib import Path
from typing import Iterator

import pytest

from kb.memory import Memory
from kb.readers import discover, read_episode
from kb.settings import Settings

DATA = Path(__file__).resolve().parent / "data"
ROBCOG_2016 = DATA / "robcog-2016"
ROBCOG_RVYS = DATA / "robcog-rvys"


@pytest.fixture
def settings(tmp_path: Path) -> Settings:
    """Settings with an empty data dir of its own."""
    return Settings(data_dir=tmp_path / "kb-data", _env_file=None)


@pytest.fixture
def memory(settings: Settings) -> Memory:
    """An empty memory."""
    return Memory(settings)


def ingest_paths(memory: Memory, *paths: Path) -> list:
    """Ingest every episode found under ``paths``; returns the catalog entries."""
    return [memory.ingest(read_episode(src)) for src in discover(paths)]


@pytest.fixture(scope="session")
def real_settings(tmp_path_factory: pytest.TempPathFactory) -> Settings:
    """Settings of the session's memory holding the real RobCoG logs."""
    return Settings(data_dir=tmp_path_factory.mktemp("real") / "kb-data", _env_file=None)


@pytest.fixture(scope="session")
def real_memory(real_settings: Settings) -> Memory:
    """A memory with u_0, u_1 (2016) and RvYS (2018) ingested."""
    m = Memory(real_settings)
    ingest_paths(m, ROBCOG_2016, ROBCOG_RVYS)
    return m


@pytest.fixture(scope="session")
def engine(real_memory: Memory) -> Iterator["object"]:
    """The session's Prolog engine over :func:`real_memory`."""
    from queries.engine import Engine

    e = Engine(real_memory)
    yield e
    e.close()


@pytest.fixture(scope="session")
def mongo_uri(tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    """The URI of the session's MongoDB wire-protocol server (nx-27017, started here)."""
    from tests.mongo_server import NxServer

    server = NxServer(tmp_path_factory.mktemp("nx")).wait()
    yield server.uri
    server.stop()


@pytest.fixture
def mongo_settings(tmp_path: Path, mongo_uri: str) -> Settings:
    """Settings of an empty memory on the session's server, with an empty cache dir.

    nx-27017 keeps one set of collections whatever the database name, so the memory's
    collections are emptied here (a real MongoDB would keep the databases apart).
    """
    import pymongo

    s = Settings(data_dir=tmp_path / "kb-cache", mongo_uri=mongo_uri, mongo_db=f"t{uuid.uuid4().hex[:12]}",
                 _env_file=None)
    client: pymongo.MongoClient = pymongo.MongoClient(mongo_uri)
    for name in ("catalog", "triples", "poses", "files", "locks", "meta", "models"):
        client[s.mongo_db][name].delete_many({})
    client.close()
    return s
