"""SPARQL 1.1 Protocol tests on the real RobCoG logs (expected values read off the OWL files)."""
from __future__ import annotations

import csv
import io
import time
from typing import Iterator

import pyoxigraph as ox
import pytest
from fastapi.testclient import TestClient

from kb.settings import Settings
from server.app import create_app

pytestmark = pytest.mark.prolog
TOKEN = "test-token-sparql"
U1 = "urn:episodic-kb:episode:u_1"
LOG = "http://knowrob.org/kb/unreal_log.owl#"

# u_1: the one bowl grasp that starts inside a contact of the bowl with a surface. Bowl_2YtSt's
# grasp starts at 7.099284, 0.011 s after its contact with Island_4zzNk ends (7.088287), so it
# does not count; Bowl_1Zffr's grasp (GraspingSomething_4oc1, 24.432219) starts inside its
# contact TouchingSituation_cF1Q with Sink_10GIoL (0.437849 to 24.574917).
JOIN_U1 = f"""
SELECT ?object ?grasp ?surface ?graspStart ?touchStart ?touchEnd FROM <{U1}> WHERE {{
  ?grasp a knowrob:GraspingSomething ; knowrob:objectActedOn ?object ; knowrob:startTime ?gs .
  ?object a knowrob:Bowl .
  ?touch a knowrob_sim:TouchingSituation ; knowrob_sim:inContact ?object, ?surface ;
         knowrob:startTime ?ts ; knowrob:endTime ?te .
  FILTER(?object != ?surface)
  BIND(xsd:double(STRAFTER(STR(?gs), "timepoint_")) AS ?graspStart)
  BIND(xsd:double(STRAFTER(STR(?ts), "timepoint_")) AS ?touchStart)
  BIND(xsd:double(STRAFTER(STR(?te), "timepoint_")) AS ?touchEnd)
  FILTER(?touchStart <= ?graspStart && ?graspStart <= ?touchEnd)
}}"""
EVENTS = "SELECT ?g (COUNT(?e) AS ?n) WHERE { GRAPH ?g { ?x knowrob:subAction ?e } } GROUP BY ?g ORDER BY ?g"
SLOW = "SELECT (COUNT(*) AS ?n) WHERE { ?a ?b ?c . ?d ?e ?f . ?g ?h ?i . ?j ?k ?l }"


@pytest.fixture(scope="module")
def client(engine: object, real_settings: Settings) -> Iterator[TestClient]:
    settings = real_settings.model_copy(update={"api_token": TOKEN})
    with TestClient(create_app(settings, engine=engine)) as c:
        yield c


@pytest.fixture(scope="module")
def tight(engine: object, real_settings: Settings) -> Iterator[TestClient]:
    """A service with small limits, bound to all addresses (reads need the token)."""
    settings = real_settings.model_copy(update={"api_token": TOKEN, "host": "0.0.0.0", "query_time_limit": 1.0,
                                                "query_max_solutions": 5, "query_max_answer_bytes": 600})
    with TestClient(create_app(settings, engine=engine)) as c:
        c.headers["Authorization"] = f"Bearer {TOKEN}"
        yield c


def _bindings(body: dict) -> list[dict[str, str]]:
    return [{k: v["value"] for k, v in row.items()} for row in body["results"]["bindings"]]


def test_select_json_the_bowl_join_on_u_1(client: TestClient) -> None:
    r = client.get("/api/sparql", params={"query": JOIN_U1})
    assert r.status_code == 200 and r.headers["content-type"] == "application/sparql-results+json"
    body = r.json()
    assert body["head"]["vars"] == ["object", "grasp", "surface", "graspStart", "touchStart", "touchEnd"]
    assert _bindings(body) == [{"object": LOG + "Bowl_1Zffr", "grasp": LOG + "GraspingSomething_4oc1",
                                "surface": LOG + "Sink_10GIoL", "graspStart": "24.432219",
                                "touchStart": "0.437849", "touchEnd": "24.574917"}]
    assert body["results"]["bindings"][0]["graspStart"]["datatype"] == "http://www.w3.org/2001/XMLSchema#double"
    assert "truncated" not in body and "KB-Truncated" not in r.headers


def test_events_per_episode_graph(client: TestClient) -> None:
    # README of tests/data/robcog-2016: u_0 has 68 events, u_1 has 14.
    body = client.post("/api/sparql", content=EVENTS, headers={"Content-Type": "application/sparql-query"}).json()
    counts = {row["g"]: int(row["n"]) for row in _bindings(body)}
    assert counts["urn:episodic-kb:episode:u_0"] == 68 and counts[U1] == 14


def test_form_post_csv_and_tsv(client: TestClient) -> None:
    q = f"SELECT ?name WHERE {{ GRAPH <{U1}> {{ ?x knowrob:experiment ?name }} }}"
    r = client.post("/api/sparql", data={"query": q}, headers={"Accept": "text/csv"})
    assert r.status_code == 200 and r.headers["content-type"].startswith("text/csv")
    assert list(csv.reader(io.StringIO(r.text))) == [["name"], ["u_1"]]
    r = client.get("/api/sparql", params={"query": q, "format": "tsv"})
    assert r.headers["content-type"].startswith("text/tab-separated-values")
    assert r.text == '?name\n"u_1"\n'


def test_ask_and_construct(client: TestClient) -> None:
    ask = f"ASK {{ GRAPH <{U1}> {{ log:GraspingSomething_itfB knowrob:objectActedOn log:Bowl_2YtSt }} }}"
    assert client.get("/api/sparql", params={"query": ask}).json() == {"head": {}, "boolean": True}
    construct = (f"CONSTRUCT {{ ?g knowrob:objectActedOn ?o }} WHERE {{ GRAPH <{U1}> "
                 "{ ?g knowrob:objectActedOn ?o } }")
    r = client.get("/api/sparql", params={"query": construct}, headers={"Accept": "application/n-triples"})
    assert r.headers["content-type"].startswith("application/n-triples")
    lines = sorted(r.text.strip().splitlines())
    assert lines == sorted(f"<{LOG}GraspingSomething_{g}> <http://knowrob.org/kb/knowrob.owl#objectActedOn> "
                           f"<{LOG}{o}> ." for g, o in (("itfB", "Bowl_2YtSt"), ("Zzyy", "Cup_3blJ"),
                                                         ("4oc1", "Bowl_1Zffr")))
    r = client.get("/api/sparql", params={"query": construct})
    assert r.headers["content-type"].startswith("text/turtle") and "log:GraspingSomething_4oc1" in r.text


def test_the_tbox_is_the_default_graph(client: TestClient) -> None:
    q = "ASK { knowrob:Bowl rdfs:subClassOf+ ?c }"
    assert client.get("/api/sparql", params={"query": q}).json()["boolean"] is True


@pytest.mark.parametrize("query, kind", [
    ("SELECT * WHERE { ?s ?p }", "syntax"),
    ("PREFIX ex: <http://example.org/> INSERT DATA { ex:a ex:b ex:c }", "update_refused"),
    ("DELETE WHERE { ?s ?p ?o }", "update_refused"),
    ("SELECT * WHERE { SERVICE <http://example.org/sparql> { ?s ?p ?o } }", "service_refused"),
])
def test_refused_queries_are_400(client: TestClient, query: str, kind: str) -> None:
    r = client.get("/api/sparql", params={"query": query})
    assert r.status_code == 400 and r.json()["error"]["kind"] == kind


def test_update_parameter_and_missing_query(client: TestClient) -> None:
    r = client.post("/api/sparql", data={"update": "CLEAR ALL"})
    assert r.status_code == 400 and r.json()["error"]["kind"] == "update_refused"
    r = client.get("/api/sparql")
    assert r.status_code == 400 and r.json()["error"]["kind"] == "validation"


def test_not_acceptable(client: TestClient) -> None:
    q = "SELECT * WHERE { ?s ?p ?o } LIMIT 1"
    r = client.get("/api/sparql", params={"query": q}, headers={"Accept": "image/png"})
    assert r.status_code == 406 and r.json()["error"]["kind"] == "not_acceptable"
    r = client.get("/api/sparql", params={"query": q}, headers={"Accept": "text/turtle"})
    assert r.status_code == 406


def test_ingest_and_delete_are_followed(client: TestClient, real_settings: Settings) -> None:
    from kb.model import Episode
    from rdflib import Graph, Literal, URIRef

    g = Graph()
    g.add((URIRef(LOG + "UnrealExperiment_Tmp"), URIRef("http://knowrob.org/kb/knowrob.owl#experiment"),
           Literal("tmp_ep")))
    memory = client.app.state.kb["memory"]
    q = "SELECT ?g WHERE { GRAPH ?g { ?x knowrob:experiment \"tmp_ep\" } }"
    memory.ingest(Episode(id="tmp_ep", iri=LOG + "UnrealExperiment_Tmp", generation="test", graph=g))
    try:
        assert _bindings(client.get("/api/sparql", params={"query": q}).json()) == [
            {"g": "urn:episodic-kb:episode:tmp_ep"}]
    finally:
        memory.delete("tmp_ep")
    assert _bindings(client.get("/api/sparql", params={"query": q}).json()) == []


def test_reads_need_the_token_off_loopback(tight: TestClient) -> None:
    r = tight.get("/api/sparql", params={"query": "ASK {}"}, headers={"Authorization": ""})
    assert r.status_code == 401
    assert tight.get("/api/sparql", params={"query": "ASK {}"}).status_code == 200


def test_cut_answers_say_so(tight: TestClient) -> None:
    q = f"SELECT ?e WHERE {{ GRAPH <{U1}> {{ ?x knowrob:subAction ?e }} }}"
    r = tight.get("/api/sparql", params={"query": q})
    body = r.json()
    assert len(body["results"]["bindings"]) == 5 and r.headers["KB-Truncated"] == "max_solutions"
    assert body["truncated"] == {"limit": "max_solutions", "solutions": 5}
    r = tight.get("/api/sparql", params={"query": "SELECT * WHERE { ?s ?p ?o }", "format": "csv"})
    assert r.headers["KB-Truncated"] == "max_answer_bytes" and len(r.content) <= 600


def test_time_limit_stops_the_query_and_the_service_goes_on(tight: TestClient) -> None:
    t0 = time.monotonic()
    r = tight.get("/api/sparql", params={"query": SLOW})
    assert r.status_code == 408 and r.json()["error"]["kind"] == "time_limit"
    assert time.monotonic() - t0 < 30
    assert tight.get("/api/sparql", params={"query": "ASK { ?s ?p ?o }"}).json()["boolean"] is True


@pytest.mark.parametrize("accept, media, fmt", [
    (None, "text/turtle", ox.RdfFormat.TURTLE), ("application/trig", "application/trig", ox.RdfFormat.TRIG),
    ("application/n-quads", "application/n-quads", ox.RdfFormat.N_QUADS),
    ("application/ld+json", "application/ld+json", ox.RdfFormat.JSON_LD),
])
def test_episode_graph_by_accept(client: TestClient, accept: str, media: str, fmt: ox.RdfFormat) -> None:
    r = client.get("/api/episodes/u_1/graph", headers={"Accept": accept} if accept else {})
    assert r.status_code == 200 and r.headers["content-type"].startswith(media)
    parsed = list(ox.parse(r.content, format=fmt))
    assert len(parsed) == client.app.state.kb["memory"].info("u_1").triples


def test_episode_graph_errors(client: TestClient) -> None:
    r = client.get("/api/episodes/u_1/graph", headers={"Accept": "application/rdf+xml"})
    assert r.status_code == 406 and r.json()["error"]["kind"] == "not_acceptable"
    assert client.get("/api/episodes/nope/graph").status_code == 404
