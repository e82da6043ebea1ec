"""Acceptance checks of the memory predicates on the real RobCoG data, through the engine.

Expected values are computed here from the files in tests/data by independent
means (rdflib over the OWL files, json.raw_decode over the raw pose excerpts,
regular expressions), never by calling the project's readers.
"""
from __future__ import annotations

import json
import math
import re
from pathlib import Path

import pytest
import rdflib
from rdflib import RDF, RDFS, Literal, URIRef

from kb.errors import QueryError

pytestmark = pytest.mark.prolog

DATA = Path(__file__).resolve().parents[1] / "data"
ONTOLOGY = Path(__file__).resolve().parents[2] / "ontology" / "knowrob.ttl"
KR = "http://knowrob.org/kb/knowrob.owl#"
SIM = "http://knowrob.org/kb/knowrob_sim.owl#"
LOG = "http://knowrob.org/kb/unreal_log.owl#"
FILES = {"u_0": DATA / "robcog-2016" / "u_0_EventData.owl", "u_1": DATA / "robcog-2016" / "u_1_EventData.owl"}
RVYS = DATA / "robcog-rvys"


# -- independent readings of the files --------------------------------------------------------

_graphs: dict[str, rdflib.Graph] = {}


def owl(tag: str) -> rdflib.Graph:
    if tag not in _graphs:
        g = rdflib.Graph()
        g.parse(FILES[tag], format="xml")
        _graphs[tag] = g
    return _graphs[tag]


def seconds(tp: rdflib.term.Node) -> float:
    m = re.search(r"timepoint_([0-9.]+)$", str(tp))
    assert m, tp
    return float(m.group(1))


def experiment(tag: str) -> URIRef:
    g = owl(tag)
    (ep,) = [s for s, o in g.subject_objects(URIRef(KR + "experiment")) if str(o) == tag]
    return ep


def events(tag: str) -> list[URIRef]:
    return list(owl(tag).objects(experiment(tag), URIRef(KR + "subAction")))


def typed(tag: str, cls: str) -> list[URIRef]:
    g = owl(tag)
    return [e for e in events(tag) if (e, RDF.type, URIRef(cls)) in g]


def interval(tag: str, ev: URIRef) -> tuple[float, float]:
    g = owl(tag)
    return seconds(g.value(ev, URIRef(KR + "startTime"))), seconds(g.value(ev, URIRef(KR + "endTime")))


def grasps(tag: str) -> set[tuple[str, float, float, str]]:
    g = owl(tag)
    return {(str(e), *interval(tag, e), str(g.value(e, URIRef(KR + "objectActedOn"))))
            for e in typed(tag, KR + "GraspingSomething")}


def contacts(tag: str) -> set[tuple[str, str]]:
    g = owl(tag)
    return {(str(e), str(o)) for e in events(tag) for o in g.objects(e, URIRef(SIM + "inContact"))}


def raw_ticks(path: Path) -> list[dict]:
    text, dec, i, out = path.read_text(), json.JSONDecoder(), 0, []
    while True:
        while i < len(text) and text[i].isspace():
            i += 1
        if i >= len(text):
            return out
        obj, i = dec.raw_decode(text, i)
        out.append(obj)


def raw_samples(actor: str) -> list[tuple[float, list[float]]]:
    """(time, [x,y,z,qx,qy,qz,qw]) of an actor in both excerpts, chronological."""
    out = []
    for part in ("head", "tail"):
        for tick in raw_ticks(RVYS / f"RawData_RvYS.{part}.json"):
            for a in tick["actors"]:
                if a["name"] == actor:
                    p, r = a["pos"], a["rot"]
                    out.append((float(tick["timestamp"]), [p["x"], p["y"], p["z"], r["x"], r["y"], r["z"], r["w"]]))
    return sorted(out, key=lambda s: s[0])


def q(engine, text: str) -> list[dict]:
    return engine.query(text)


# -- events -----------------------------------------------------------------------------------

@pytest.mark.parametrize("tag,n,touch,grasp", [("u_0", 68, 64, 4), ("u_1", 14, 11, 3)])
def test_event_counts(engine, tag: str, n: int, touch: int, grasp: int) -> None:
    assert (len(events(tag)), len(typed(tag, SIM + "TouchingSituation")),
            len(typed(tag, KR + "GraspingSomething"))) == (n, touch, grasp)
    base = f"episode_tag(E, {tag}), occurs(E, Ev, _, _)"
    assert len(q(engine, base)) == n
    assert len(q(engine, base + ", type(Ev, 'TouchingSituation')")) == touch
    assert len(q(engine, base + ", type(Ev, 'GraspingSomething')")) == grasp
    assert len(q(engine, base + ", type(Ev, knowrob_sim:'TouchingSituation')")) == touch


@pytest.mark.parametrize("tag", ["u_0", "u_1"])
def test_grasp_intervals_and_objects(engine, tag: str) -> None:
    rows = q(engine, f"episode_tag(E, {tag}), occurs(E, Ev, S, En), type(Ev, 'GraspingSomething'), "
                     "property(Ev, objectActedOn, O)")
    assert {(r["Ev"], r["S"], r["En"], r["O"]) for r in rows} == grasps(tag)
    assert len(rows) == len(grasps(tag))


@pytest.mark.parametrize("tag", ["u_0", "u_1"])
def test_episode_bounds(engine, tag: str) -> None:
    g, ep = owl(tag), experiment(tag)
    want = (seconds(g.value(ep, URIRef(KR + "startTime"))), seconds(g.value(ep, URIRef(KR + "endTime"))))
    rows = q(engine, f"episode_tag(E, {tag}), property(E, startTime, T0), property(E, endTime, T1), "
                     "time_value(T0, S), time_value(T1, En)")
    assert [(r["E"], r["S"], r["En"]) for r in rows] == [(str(ep), *want)]


def test_u0_end_is_the_documented_timepoint(engine) -> None:
    assert interval("u_0", experiment("u_0"))[1] == 75.816933


# -- contacts and name spellings --------------------------------------------------------------

@pytest.mark.parametrize("prop", [
    "inContact", "'knowrob:inContact'", "knowrob:inContact", "knowrob_u:inContact",
    "'http://knowrob.org/kb/knowrob_sim.owl#inContact'", "knowrob_sim:inContact", "'INCONTACT'",
])
@pytest.mark.parametrize("tag", ["u_0", "u_1"])
def test_contacts_under_every_spelling(engine, tag: str, prop: str) -> None:
    want = contacts(tag)
    assert len(want) == 2 * len(typed(tag, SIM + "TouchingSituation"))
    rows = q(engine, f"episode_tag(E, {tag}), occurs(E, Ev, _, _), property(Ev, {prop}, O)")
    assert {(r["Ev"], r["O"]) for r in rows} == want


def _ontology() -> rdflib.Graph:
    g = rdflib.Graph()
    g.parse(ONTOLOGY, format="turtle")
    return g


def test_bowls_are_containers(engine) -> None:
    onto = _ontology()
    assert URIRef(KR + "Container") in set(onto.transitive_objects(URIRef(KR + "Bowl"), RDFS.subClassOf))
    bowls = {str(s) for tag in FILES for s in owl(tag).subjects(RDF.type, URIRef(KR + "Bowl"))}
    assert len(bowls) >= 4
    containers = {r["B"] for r in q(engine, "type(B, 'Container')")}
    assert bowls <= containers
    for b in sorted(bowls):
        assert q(engine, f"type({b!r}, 'Container')") == [{}]
        assert q(engine, f"subclass_of({b!r}, 'Container')") != []


def test_subclass_of_individual(engine) -> None:
    (bowl,) = [s for s in owl("u_0").subjects(RDF.type, URIRef(KR + "Bowl")) if str(s).endswith("Bowl_10xN6")]
    assert q(engine, f"subclass_of({str(bowl)!r}, knowrob:'Container')") != []
    assert q(engine, "subclass_of('Bowl_10xN6', 'Spoon')") == []
    classes = {r["C"] for r in q(engine, "subclass_of('Bowl_10xN6', C)")}
    assert {KR + "Bowl", KR + "Container"} <= classes


def test_property_respects_sub_property(engine) -> None:
    onto = _ontology()
    for p in ("objectActedOn", "inContact"):
        assert (URIRef(KR + p), RDFS.subPropertyOf, URIRef(KR + "eventParticipant")) in onto
    g = owl("u_1")
    want = {(str(e), str(o)) for e in events("u_1")
            for p in (KR + "objectActedOn", SIM + "inContact") for o in g.objects(e, URIRef(p))}
    rows = q(engine, "episode_tag(E, u_1), occurs(E, Ev, _, _), property(Ev, eventParticipant, O)")
    assert {(r["Ev"], r["O"]) for r in rows} == want


# -- time -------------------------------------------------------------------------------------

def test_time_between_inclusive(engine) -> None:
    (ev, s, e, _), *_ = sorted(grasps("u_1"))
    assert q(engine, f"time_between({s}, {s}, {e})") == [{}]
    assert q(engine, f"time_between({e}, {s}, {e})") == [{}]
    assert q(engine, f"T is {e} + 0.000001, time_between(T, {s}, {e})") == []
    assert q(engine, f"T is {s} - 0.000001, time_between(T, {s}, {e})") == []
    assert q(engine, f"occurs(_, {ev!r}, S, En), time_between(S, S, En), time_between(En, [S, En])") != []
    tp_end = "timepoint_75.816933"
    assert q(engine, f"time_between('{tp_end}', 0.0, 75.816933)") == [{}]
    assert q(engine, f"time_between(75.816933, ['{tp_end}'])") == [{}]
    assert q(engine, f"time_between(75.81693, ['{tp_end}'])") == []
    assert q(engine, "time_between(1.0e9, [0.0])") == [{}]


def test_touch_containing_grasp_start(engine) -> None:
    """The contacts whose interval contains a grasp's start, inclusive at both ends."""
    g = owl("u_0")
    want = set()
    for ev, s, _e, obj in grasps("u_0"):
        for t in typed("u_0", SIM + "TouchingSituation"):
            ts, te = interval("u_0", t)
            parties = {str(o) for o in g.objects(t, URIRef(SIM + "inContact"))}
            if obj in parties and ts <= s <= te:
                want.add((ev, str(t)))
    assert want
    rows = q(engine, "episode_tag(E, u_0), occurs(E, Ev, S, _), type(Ev, 'GraspingSomething'), "
                     "property(Ev, objectActedOn, O), occurs(E, T, TS, TE), type(T, 'TouchingSituation'), "
                     "property(T, inContact, O), time_between(S, TS, TE)")
    assert {(r["Ev"], r["T"]) for r in rows} == want


# -- object likely location -------------------------------------------------------------------

OLL_SYMBOLIC = (
    "subclass_of(Object, bowl), episode(Episode), occurs(Episode, Event, Start, End), "
    "type(Event, 'GraspingSomething'), property(Event, objectActedOn, Object), "
    "occurs(Episode, Touch, TStart, TEnd), type(Touch, 'TouchingSituation'), "
    "property(Touch, inContact, Object), property(Touch, inContact, Surface), Surface \\== Object, "
    "time_between(Start, TStart, TEnd)"
)
OLL = OLL_SYMBOLIC + (", actor_pose(Episode, Object, Start, ObjectPose), "
                      "actor_pose(Episode, Surface, Start, SurfacePose)")


def expected_oll_2016() -> set[tuple[str, str, float, str]]:
    out = set()
    for tag in FILES:
        g = owl(tag)
        for ev, s, _e, obj in grasps(tag):
            if (URIRef(obj), RDF.type, URIRef(KR + "Bowl")) not in g:
                continue
            for t in typed(tag, SIM + "TouchingSituation"):
                ts, te = interval(tag, t)
                parties = {str(o) for o in g.objects(t, URIRef(SIM + "inContact"))}
                if obj in parties and ts <= s <= te:
                    for sf in parties - {obj}:
                        out.add((obj, ev, s, sf))
    return out


def test_object_likely_location_symbolic(engine) -> None:
    want = expected_oll_2016()
    assert want
    rows = q(engine, OLL_SYMBOLIC)
    assert {(r["Object"], r["Event"], r["Start"], r["Surface"]) for r in rows} == want


def test_rvys_has_no_grasps(engine) -> None:
    assert q(engine, "episode_tag(E, 'RvYS'), occurs(E, Ev, _, _), type(Ev, 'GraspingSomething')") == []


def _hand_made_episode(tag: str = "hm1"):
    """A tiny episode with known poses: a bowl grasped at 1.5 s from a table it touched 0.0-1.5 s."""
    from kb.model import Episode, PoseTable

    g = rdflib.Graph()
    ep, ev, touch = URIRef(LOG + f"UnrealExperiment_{tag}"), URIRef(LOG + "GraspingSomething_h1"), URIRef(LOG + "TouchingSituation_h1")
    bowl, table, cup = URIRef(LOG + "Bowl_h1"), URIRef(LOG + "Table_h1"), URIRef(LOG + "Cup_h1")
    tp = lambda s: URIRef(LOG + f"timepoint_{s}")  # noqa: E731
    g.add((ep, RDF.type, URIRef(KR + "UnrealExperiment")))
    g.add((ep, URIRef(KR + "experiment"), Literal(tag)))
    g.add((ep, URIRef(KR + "startTime"), tp("0.0")))
    g.add((ep, URIRef(KR + "endTime"), tp("3.0")))
    for x in (ev, touch):
        g.add((ep, URIRef(KR + "subAction"), x))
    g.add((bowl, RDF.type, URIRef(KR + "Bowl")))
    g.add((table, RDF.type, URIRef(KR + "Table")))
    g.add((cup, RDF.type, URIRef(KR + "Cup")))
    g.add((ev, RDF.type, URIRef(KR + "GraspingSomething")))
    g.add((ev, URIRef(KR + "startTime"), tp("1.5")))
    g.add((ev, URIRef(KR + "endTime"), tp("3.0")))
    g.add((ev, URIRef(KR + "objectActedOn"), bowl))
    g.add((touch, RDF.type, URIRef(SIM + "TouchingSituation")))
    g.add((touch, URIRef(KR + "startTime"), tp("0.0")))
    g.add((touch, URIRef(KR + "endTime"), tp("1.5")))
    g.add((touch, URIRef(SIM + "inContact"), bowl))
    g.add((touch, URIRef(SIM + "inContact"), table))
    rows = [
        ("Bowl_h1", 0.0, [1.0, 0.5, 0.75, 0.0, 0.0, 0.0, 1.0]),
        ("Bowl_h1", 1.0, [1.25, 0.5, 0.75, 0.5, 0.5, 0.5, 0.5]),
        ("Bowl_h1", 1.625, [1.5, 0.25, 1.0, 0.0, 0.0, 0.0, 1.0]),
        ("Table_h1", 0.0, [1.0, 0.5, 0.375, 0.0, 0.0, 0.0, 1.0]),
    ]
    poses = PoseTable.from_samples([r[0] for r in rows], [r[1] for r in rows], [r[2] for r in rows])
    return Episode(id=tag, iri=str(ep), generation="2016", graph=g, poses=poses, convention="ros")


@pytest.fixture
def hm_engine(memory):
    from queries.engine import Engine

    memory.ingest(_hand_made_episode())
    e = Engine(memory)
    yield e
    e.close()


def test_object_likely_location_with_poses(hm_engine) -> None:
    rows = q(hm_engine, OLL)
    assert [(r["Object"], r["Surface"], r["Start"], r["ObjectPose"], r["SurfacePose"]) for r in rows] == [
        (LOG + "Bowl_h1", LOG + "Table_h1", 1.5,
         [1.25, 0.5, 0.75, 0.5, 0.5, 0.5, 0.5],      # latest Bowl_h1 sample <= 1.5 (t = 1.0)
         [1.0, 0.5, 0.375, 0.0, 0.0, 0.0, 1.0]),     # Table_h1 sample at t = 0.0
    ]


def test_engines_share_prolog_and_reload(hm_engine, engine) -> None:
    assert [r["T"] for r in q(hm_engine, "episode_tag(_, T)")] == ["hm1"]
    assert sorted(r["T"] for r in q(engine, "episode_tag(_, T)")) == ["RvYS", "u_0", "u_1"]
    assert [r["T"] for r in q(hm_engine, "episode_tag(_, T)")] == ["hm1"]


def test_follows_ingest_and_delete(memory) -> None:
    from queries.engine import Engine

    e = Engine(memory)
    try:
        assert q(e, "episode(E)") == []
        memory.ingest(_hand_made_episode("hm2"))
        assert q(e, "episode_tag(E, T)") == [{"E": LOG + "UnrealExperiment_hm2", "T": "hm2"}]
        assert q(e, "actor_pose(hm2, 'Table_h1', 2.0, P)") == [{"P": [1.0, 0.5, 0.375, 0.0, 0.0, 0.0, 1.0]}]
        memory.delete("hm2")
        assert q(e, "episode(E)") == []
        with pytest.raises(QueryError, match="hm2"):
            q(e, "actor_pose(hm2, 'Table_h1', 2.0, P)")
    finally:
        e.close()


# -- poses on RvYS ----------------------------------------------------------------------------

def _close(got: list[float], want: list[float], tol: float = 1e-5) -> bool:
    return len(got) == len(want) and all(math.isclose(a, b, abs_tol=tol) for a, b in zip(got, want))


def test_actor_pose_first_sample(engine) -> None:
    (p,) = [r["P"] for r in q(engine, "actor_pose('RvYS', 'RightHand_uNGy', 0.0, P)")]
    assert _close(p, [-2.77, -1.71, 0.97, -0.68301, 0.18301, -0.68301, 0.18302])
    t0, want = raw_samples("RightHand_uNGy")[0]
    assert t0 == 0.0
    assert p == want  # float32-exact values, stored as float32


@pytest.mark.parametrize("time", ["'timepoint_5.742653'", "5.742653",
                                  "'http://knowrob.org/kb/unreal_log.owl#timepoint_5.742653'"])
def test_actor_pose_at_last_timepoint(engine, time: str) -> None:
    ends = re.findall(r"timepoint_([0-9.]+)", (RVYS / "EventData_RvYS.owl").read_text())
    assert max(map(float, ends)) == 5.742653
    samples = raw_samples("RightHand_uNGy")
    assert samples[-1][0] > 5.742653  # the tail tick is after the last time point
    t, want = [s for s in samples if s[0] <= 5.742653][-1]
    assert t < 1.0  # i.e. the head excerpt's last tick
    (p,) = [r["P"] for r in q(engine, f"actor_pose('RvYS', 'RightHand_uNGy', {time}, P)")]
    assert p == want


def test_actor_pose_at_tail_tick(engine) -> None:
    t, want = raw_samples("RightHand_uNGy")[-1]
    (p,) = [r["P"] for r in q(engine, f"actor_pose('RvYS', 'RightHand_uNGy', {t!r}, P)")]
    assert p == want


def test_actor_pose_before_first_sample(engine) -> None:
    assert q(engine, "actor_pose('RvYS', 'RightHand_uNGy', -0.001, P)") == []


def test_actor_pose_unknown_episode(engine) -> None:
    with pytest.raises(QueryError, match="no_such_episode"):
        q(engine, "actor_pose(no_such_episode, 'RightHand_uNGy', 0.0, P)")


def test_actor_trajectory_inclusive_chronological(engine) -> None:
    samples = [s for s in raw_samples("RightHand_uNGy") if s[0] < 1.0]
    lo, hi = samples[1][0], samples[-1][0]
    (traj,) = [r["T"] for r in q(engine, f"actor_trajectory('RvYS', 'RightHand_uNGy', {lo!r}, {hi!r}, T)")]
    got = [(x["args"][0], x["args"][1]) for x in traj]
    assert all(x["functor"] == "-" for x in traj)
    assert [t for t, _ in got] == pytest.approx([t for t, _ in samples[1:]], abs=1e-9)
    assert [p for _, p in got] == [p for _, p in samples[1:]]
    assert [t for t, _ in got] == sorted(t for t, _ in got)
    assert q(engine, "actor_trajectory('RvYS', 'RightHand_uNGy', 1.0, 2.0, T)") == [{"T": []}]


# -- names ------------------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["'BOWL'", "bowl", "knowrob:'Bowl'", "'knowrob:Bowl'", "knowrob_u:'Bowl'",
                                  "'http://knowrob.org/kb/knowrob.owl#Bowl'"])
def test_name_resolution(engine, name: str) -> None:
    assert q(engine, f"kb_resolve({name}, I)") == [{"I": KR + "Bowl"}]


def test_name_resolution_individual(engine) -> None:
    assert q(engine, "kb_resolve('bowl_10XN6', I)") == [{"I": LOG + "Bowl_10xN6"}]


def test_ambiguous_name_lists_candidates(engine) -> None:
    texts = [ONTOLOGY.read_text()] + [p.read_text() for p in sorted(DATA.rglob("*.owl"))]
    cands = sorted({m for t in texts for m in re.findall(r"[#:;]([A-Za-z_]+)\b", t) if m.lower() == "countertop"})
    assert len(cands) >= 2, cands
    with pytest.raises(QueryError, match="ambiguous") as exc:
        q(engine, "type(X, countertop)")
    for c in cands:
        assert c in str(exc.value)
