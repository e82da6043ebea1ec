"""Uploads of directories over HTTP: a NEEM (relative paths keep its layout), an exported episode directory.

A good NEEM ingests with the poses worked out by hand in tests/data/neem/kitchen_full/README.md;
a malformed exported directory is one 422 ``invalid_log`` naming the file and the line, and
leaves the catalog as it was; names that climb out of the staging directory are 422.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any, Iterator

import pytest
from fastapi.testclient import TestClient

from kb.settings import Settings
from server.app import create_app

pytestmark = pytest.mark.prolog

TOKEN = "upload-dirs-token"
NEEM = Path(__file__).resolve().parents[1] / "data" / "neem" / "kitchen_full"


@pytest.fixture(scope="module")
def client(engine: object, real_settings: Settings) -> Iterator[TestClient]:
    settings = real_settings.model_copy(update={"api_token": TOKEN})
    with TestClient(create_app(settings, engine=engine)) as c:
        yield c


def _auth() -> dict[str, str]:
    return {"Authorization": f"Bearer {TOKEN}"}


def _files(root: Path, prefix: str) -> list[tuple[str, tuple[str, bytes]]]:
    return [("files", (f"{prefix}/{f.relative_to(root).as_posix()}", f.read_bytes()))
            for f in sorted(root.rglob("*")) if f.is_file() and f.suffix != ".md"]


def _catalog(client: TestClient) -> list[Any]:
    return sorted(e["id"] for e in client.get("/api/episodes").json())


def test_neem_upload_keeps_its_layout_and_ingests(client: TestClient) -> None:
    before = _catalog(client)
    r = client.post("/api/episodes", files=_files(NEEM, "kitchen_full"), headers=_auth())
    assert r.status_code == 201, r.text
    assert [e["id"] for e in r.json()["ingested"]] == ["kitchen_full"]
    try:
        # README: log:gripper at T0 + 1.5 s is (0.5, 3, 1), yaw 0 (after doc 3 at T0 + 1 moved odom).
        r = client.post("/api/query", json={"query": "actor_pose(kitchen_full, 'http://knowrob.org/kb/unreal_log.owl#gripper', 1700000001.5, P)"})
        (sol,) = r.json()["solutions"]
        assert sol["P"] == pytest.approx([0.5, 3.0, 1.0, 0.0, 0.0, 0.0, 1.0], abs=1e-6)
    finally:
        assert client.delete("/api/episodes/kitchen_full", headers=_auth()).status_code == 200
    assert _catalog(client) == before


def test_malformed_exported_directory_is_422(client: TestClient, tmp_path: Path) -> None:
    before = _catalog(client)
    files = [("files", ("ep/episode.json", b'{"id": "bad_export", "iri": "http://example.org/E", '
                                          b'"generation": "2016", "convention": "ros"}')),
             ("files", ("ep/graph.trig", b"<http://example.org/g> {\n  <http://example.org/a> <b> .\n")),
             ("files", ("ep/poses.csv", b"track,t,x,y,z,qx,qy,qz,qw\n"))]
    r = client.post("/api/episodes", files=files, headers=_auth())
    assert r.status_code == 422, r.text
    err = r.json()["error"]
    assert err["kind"] == "invalid_log" and "graph.trig" in err["message"] and "line" in err["message"], err
    assert _catalog(client) == before


@pytest.mark.parametrize("name", ["../escape.owl", "neem/../../x.bson", "/etc/passwd", "neem//tf.bson",
                                  ".hidden/tf.bson", "a/b/c/d/e/f/g/h/i/j.bson"])
def test_upload_names_outside_staging_are_422(client: TestClient, name: str) -> None:
    r = client.post("/api/episodes", files=[("files", (name, b"x"))], headers=_auth())
    assert r.status_code == 422 and r.json()["error"]["kind"] == "validation", r.text
    assert "relative path of plain names" in r.json()["error"]["message"]


def test_a_file_given_twice_is_422(client: TestClient) -> None:
    files = [("files", ("d/EventData_x.owl", b"<rdf:RDF/>")), ("files", ("d/EventData_x.owl", b"<rdf:RDF/>"))]
    r = client.post("/api/episodes", files=files, headers=_auth())
    assert r.status_code == 422 and "twice" in r.json()["error"]["message"], r.text
