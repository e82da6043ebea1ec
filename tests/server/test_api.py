"""HTTP API tests on the real RobCoG logs: every endpoint, with its error bodies."""
from __future__ import annotations

from pathlib import Path
from typing import Iterator

import pytest
import yaml
from fastapi.testclient import TestClient

from kb.settings import Settings
from server.app import create_app
from server.routers.docs import QUESTIONS
from tests.conftest import ROBCOG_2016

pytestmark = pytest.mark.prolog
TOKEN = "test-token-123"


@pytest.fixture(scope="module")
def client(engine: object, real_settings: Settings) -> Iterator[TestClient]:
    settings = real_settings.model_copy(update={"api_token": TOKEN, "max_open_queries_per_client": 3})
    app = create_app(settings, engine=engine)
    with TestClient(app) as c:
        yield c


def auth() -> dict[str, str]:
    return {"Authorization": f"Bearer {TOKEN}"}


def test_query_first_page_and_next(client: TestClient) -> None:
    r = client.post("/api/query", json={"query": "occurs(u_0, E, S, T)", "limit": 30})
    assert r.status_code == 200
    body = r.json()
    assert body["vars"] == ["E", "S", "T"] and len(body["solutions"]) == 30 and body["more"] is True
    qid = body["id"]
    r2 = client.post(f"/api/query/{qid}/next", json={"limit": 30})
    assert len(r2.json()["solutions"]) == 30 and r2.json()["more"] is True
    r3 = client.post(f"/api/query/{qid}/next", json={"limit": 30})
    assert len(r3.json()["solutions"]) == 8 and r3.json()["more"] is False
    seen = {s["E"] for p in (body, r2.json(), r3.json()) for s in p["solutions"]}
    assert len(seen) == 68
    assert client.post(f"/api/query/{qid}/next", json={}).status_code == 404


def test_labels_give_short_and_full_forms(client: TestClient) -> None:
    body = client.post("/api/query", json={"query": "episode_tag(E, u_1)"}).json()
    assert body["solutions"] == [{"E": "http://knowrob.org/kb/unreal_log.owl#UnrealExperiment_Shbc"}]
    assert body["labels"] == {"http://knowrob.org/kb/unreal_log.owl#UnrealExperiment_Shbc": "log:UnrealExperiment_Shbc"}
    assert body["more"] is False


def test_compound_bindings(client: TestClient) -> None:
    body = client.post("/api/query", json={"query": "X = f(a, [1, 2.5], \"s\")"}).json()
    assert body["solutions"] == [{"X": {"functor": "f", "args": ["a", [1, 2.5], "s"]}}]


def test_delete_query(client: TestClient) -> None:
    qid = client.post("/api/query", json={"query": "between(1, inf, X)", "limit": 2}).json()["id"]
    assert client.delete(f"/api/query/{qid}").status_code == 204
    r = client.delete(f"/api/query/{qid}")
    assert r.status_code == 404 and r.json()["error"]["kind"] == "unknown_query"


def test_open_query_cap(client: TestClient) -> None:
    ids = [client.post("/api/query", json={"query": "between(1, inf, X)", "limit": 1}).json()["id"] for _ in range(3)]
    r = client.post("/api/query", json={"query": "between(1, inf, X)", "limit": 1})
    assert r.status_code == 429 and r.json()["error"]["kind"] == "too_many_queries"
    for qid in ids:
        client.delete(f"/api/query/{qid}")


def test_idle_queries_are_closed(client: TestClient) -> None:
    reg = client.app.state.kb["queries"]
    qid = client.post("/api/query", json={"query": "between(1, inf, X)", "limit": 1}).json()["id"]
    reg.open[qid].last_used -= reg.idle + 1
    client.portal.call(client.app.state.close_idle)
    assert qid not in reg.open
    assert client.post(f"/api/query/{qid}/next", json={}).status_code == 404


def test_syntax_error_400(client: TestClient) -> None:
    r = client.post("/api/query", json={"query": "occurs(E,"})
    assert r.status_code == 400
    assert r.json()["error"]["kind"] == "syntax" and r.json()["error"]["goal"] == "occurs(E,"


def test_sandbox_rejects_403(client: TestClient) -> None:
    r = client.post("/api/query", json={"query": "shell('ls')"})
    assert r.status_code == 403 and r.json()["error"]["kind"] == "rejected"
    assert "shell" in r.json()["error"]["message"]


def test_time_limit_408_and_engine_usable(client: TestClient) -> None:
    r = client.post("/api/query", json={"query": "repeat, fail"})
    # 10^8 inferences run out in about 3 s here, before the 5 s time limit
    assert r.status_code == 408 and r.json()["error"]["kind"] in ("time_limit", "inference_limit")
    r = client.post("/api/query", json={"query": "length(L, N), N < 0"})
    assert r.status_code == 408
    assert client.post("/api/query", json={"query": "X = 1"}).json()["solutions"] == [{"X": 1}]


def test_huge_answer_is_cut(client: TestClient) -> None:
    body = client.post("/api/query", json={"query": "numlist(1, 300000, L)"}).json()
    cut = body["solutions"][0]["L"]
    assert cut["truncated"] is True and cut["bytes"] > 1_000_000 and cut["preview"].startswith("[1,2,3,4,")


def test_validation_422(client: TestClient) -> None:
    r = client.post("/api/query", json={"limit": 3})
    assert r.status_code == 422 and r.json()["error"]["kind"] == "validation"
    r = client.post("/api/query", json={"query": "true", "limit": 0})
    assert r.status_code == 422


def test_episode_list_and_one(client: TestClient) -> None:
    eps = {e["id"]: e for e in client.get("/api/episodes").json()}
    assert sorted(eps) == ["RvYS", "u_0", "u_1"]
    assert (eps["u_0"]["events"], eps["u_0"]["duration"]) == (68, 75.816933)
    one = client.get("/api/episodes/RvYS").json()
    names = {o["name"]: o for o in one["objects"]}
    assert len(names) >= 225 and names["RightHand_uNGy"]["types"] == ["http://knowrob.org/kb/knowrob.owl#RightHand"]
    assert client.get("/api/episodes/nope").status_code == 404
    assert client.get("/api/episodes/nope").json()["error"] == {"kind": "not_found", "message": "no episode 'nope' is stored"}


def test_events_for_timeline(client: TestClient) -> None:
    evs = client.get("/api/episodes/u_1/events").json()
    assert len(evs) == 14 and [e["start"] for e in evs] == sorted(e["start"] for e in evs)
    grasps = [e for e in evs if e["type"] == "GraspingSomething"]
    assert sorted((g["start"], g["end"]) for g in grasps) == [(7.099284, 20.299393), (9.992813, 22.116514), (24.432219, 31.880051)]
    assert all(len(e["participants"]["inContact"]) == 2 for e in evs if e["type"] == "TouchingSituation")


def test_scene(client: TestClient) -> None:
    scene = client.get("/api/episodes/RvYS/scene", params={"t": 0.0}).json()
    actors = {a["name"]: a for a in scene["actors"]}
    assert len(actors) == 225
    hand = actors["RightHand_uNGy"]
    assert hand["kind"] == "hand" and [round(v, 5) for v in hand["pose"][:3]] == [-2.77, -1.71, 0.97]
    assert actors["CharacterCamera_LPbi"]["kind"] == "head"
    assert client.get("/api/episodes/RvYS/scene", params={"t": "abc"}).status_code == 422


def test_docs_endpoints(client: TestClient) -> None:
    preds = {p["name"]: p for p in client.get("/api/predicates").json()}
    assert preds["actor_pose/4"]["modes"] == "actor_pose(+Episode, +Actor, +Time, -Pose)"
    qs = client.get("/api/questions").json()
    assert len(qs) >= 15 and qs == yaml.safe_load(QUESTIONS.read_text())["questions"]
    assert client.get("/openapi.json").json()["info"]["title"] == "episodic-kb"
    assert client.get("/api/health").json()["episodes"] == 3


def test_every_library_question_runs(client: TestClient) -> None:
    for q in client.get("/api/questions").json():
        r = client.post("/api/query", json={"query": q["query"], "limit": 5})
        assert r.status_code == 200, (q["id"], r.json())
        if r.json()["more"]:
            client.delete(f"/api/query/{r.json()['id']}")
        if "needs" not in q or q["id"] in ("hand-pose", "hand-trajectory", "object-size"):
            assert r.json()["solutions"], q["id"]


def test_writes_need_token(client: TestClient, tmp_path: Path) -> None:
    f = ROBCOG_2016 / "u_1_EventData.owl"
    r = client.post("/api/episodes", files=[("files", (f.name, f.read_bytes()))])
    assert r.status_code == 401 and r.json()["error"]["kind"] == "unauthorized"
    r = client.post("/api/episodes", files=[("files", (f.name, f.read_bytes()))], headers={"Authorization": "Bearer wrong"})
    assert r.status_code == 401
    r = client.delete("/api/episodes/u_1")
    assert r.status_code == 401


def test_upload_query_delete_cycle(client: TestClient, tmp_path: Path) -> None:
    text = (ROBCOG_2016 / "u_1_EventData.owl").read_text().replace(">u_1<", ">u_up<").replace("_Shbc", "_UpUp")
    r = client.post("/api/episodes", files=[("files", ("EventData_u_up.owl", text.encode()))], headers=auth())
    assert r.status_code == 201, r.json()
    assert [e["id"] for e in r.json()["ingested"]] == ["u_up"]
    sols = client.post("/api/query", json={"query": "episode_tag(E, u_up), occurs(E, Ev, _, _)", "limit": 100}).json()
    assert len(sols["solutions"]) == 14
    r = client.delete("/api/episodes/u_up", headers=auth())
    assert r.status_code == 200 and r.json() == {"deleted": "u_up"}
    assert client.post("/api/query", json={"query": "episode_tag(E, u_up)"}).json()["solutions"] == []
    assert client.delete("/api/episodes/u_up", headers=auth()).status_code == 404


def test_bad_upload_422(client: TestClient) -> None:
    r = client.post("/api/episodes", files=[("files", ("EventData_bad.owl", b"<rdf:RDF"))], headers=auth())
    assert r.status_code == 422 and r.json()["error"]["kind"] == "invalid_log"
    assert "EventData_bad.owl: line 1" in r.json()["error"]["message"]


def test_console_page(client: TestClient) -> None:
    r = client.get("/")
    assert r.status_code == 200 and "<title>episodic-kb" in r.text


def test_generated_token_is_stored_and_announced(tmp_path: Path, engine: object) -> None:
    from server.auth import load_or_create_token

    token, created = load_or_create_token(tmp_path, None)
    again, created2 = load_or_create_token(tmp_path, None)
    assert created and not created2 and token == again and len(token) >= 32
    assert oct((tmp_path / "api_token").stat().st_mode & 0o777) == "0o600"


def test_reads_need_token_off_loopback(engine: object, real_settings: Settings) -> None:
    settings = real_settings.model_copy(update={"api_token": TOKEN, "host": "0.0.0.0"})
    with TestClient(create_app(settings, engine=engine)) as c:
        r = c.get("/api/episodes")
        assert r.status_code == 401 and r.json()["error"]["kind"] == "unauthorized"
        assert r.headers["www-authenticate"] == "Bearer"
        assert c.post("/api/query", json={"query": "true"}).status_code == 401
        assert c.get("/api/episodes", headers=auth()).status_code == 200
        assert c.get("/api/health").status_code == 200
