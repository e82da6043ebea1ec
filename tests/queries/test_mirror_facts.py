"""The generated fact files: the same text as before the generator left rdflib, whichever way it is made."""
from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
import sys
from collections import Counter
from pathlib import Path

import pytest
import rdflib
from rdflib import RDF, XSD, Literal, URIRef

import queries.mirror as mirror_module
from kb.memory import EpisodeInfo, Memory
from kb.readers.semantic_map import map_object_poses
from kb.sparql import ntriples_terms
from queries._facts import episode_facts_text, schema_of_triples, triples_from_graph
from queries.mirror import TRAILER, Mirror, compile_facts, episode_facts, qlf_matches, schema_of, triple_part
from tests.conftest import DATA, ingest_paths

ROOT = Path(__file__).resolve().parents[2]

#: sha256 of each episode's fact text as the previous generator (rdflib graph in the loop,
#: queries/mirror.py before this change) wrote it for the logs under tests/data.
PREVIOUS = {
    "u_0": "c07bd95284e1ddbc60d1d58fe09585a4f0293b7784cc964ed7fbcb6895cae19a",
    "u_1": "b481a8aa06aa74233cd043548334d68ab0804ef1dfcb2259fe6e17286f0239ef",
    "RvYS": "a0ebbbc8fe4d48a58a114ec54d21553778d77a4f7ee51c9f7d454c2ebe04620f",
    "1d08d2a80-b711-11eb-aa6a-eba4eb72d71d": "5d62356c1f95aa8dea62d838656f458e4db004dbf4e015ccd53f5a15be5a6f34",
    "utJDwYBP8CA": "73c0cd290714ad9a0f763b3cb43f1744b8f1893fa444abe2b83eaedad46525a6",  # a semantic map
    "Gx7Q": "6c81199de318e9f0689929f9c5cc888e759405b378d5722ff6329d3fe59ed8b1",
    "Ep_0dQ5x2LmRa-8Zb3kYtVwEw": "dd91cae94e050cae5c0c9082a0a41238321e60db691dd8e050de77bd0c93be1a",
    "kitchen_full": "4eedd8cc0561363c5267c1de38b652206b4f440bbe60baaec55b2fe3bcc7d1ae",
    "tf_only": "e0ecdee3e2be397cd7d4e961f733eaf35b8848297442a24ed61ed71026e59643",
}
SOURCES = ("robcog-2016", "robcog-rvys", "robcog-ameva", "generations", "neem")
KR = "http://knowrob.org/kb/knowrob.owl#"
LOG = "http://knowrob.org/kb/unreal_log.owl#"


@pytest.fixture(scope="module")
def logs_memory(tmp_path_factory: pytest.TempPathFactory) -> Memory:
    """Every log under tests/data that the readers take, ingested."""
    from kb.settings import Settings

    memory = Memory(Settings(data_dir=tmp_path_factory.mktemp("facts") / "kb-data", _env_file=None))
    ingest_paths(memory, *(DATA / name for name in SOURCES))
    return memory


def _sha(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()


def test_the_logs_give_the_previous_fact_text(logs_memory: Memory) -> None:
    infos = {i.id: i for i in logs_memory.episodes()}
    assert sorted(infos) == sorted(PREVIOUS)
    for ep, sha in PREVIOUS.items():
        info = infos[ep]
        tracks = logs_memory.poses(ep).tracks
        assert _sha(episode_facts(info, logs_memory.graph(ep), tracks)) == sha, ep


def _blanked(triples: list) -> Counter[str]:
    """The triples with every blank node as ``_`` (each parse names them anew), as a multiset."""
    return Counter(repr(tuple(t if isinstance(t, str) or len(t) == 2 else "_" for t in tr)) for tr in triples)


def test_ntriples_and_graph_give_the_same_triples_schema_and_text(logs_memory: Memory) -> None:
    for info in logs_memory.episodes():
        graph = logs_memory.graph(info.id)
        from_nt = ntriples_terms((logs_memory.episode_dir(info.id) / "graph.nt").read_bytes())
        from_graph = triples_from_graph(graph)
        assert _blanked(from_nt) == _blanked(from_graph), info.id
        assert schema_of_triples(from_nt) == schema_of(graph), info.id
        tracks, poses = logs_memory.poses(info.id).tracks, map_object_poses(graph, info.id)
        assert (episode_facts_text(info.id, info.iri, info.generation, from_nt, tracks, poses)
                == episode_facts(info, graph, tracks)), info.id


def test_mirror_files_hold_the_previous_text(logs_memory: Memory) -> None:
    mirror = Mirror(logs_memory)
    try:
        files = {f.name.split(".")[0][3:]: f for f in mirror.files()[1:]}
    finally:
        mirror.close()
    for ep, sha in PREVIOUS.items():
        text = files[ep].read_text()
        assert text.endswith(TRAILER)
        assert _sha(text[: -len(TRAILER)]) == sha, ep


def _info(**kw: object) -> EpisodeInfo:
    base = dict(id="t_1", iri=LOG + "Exp_1", generation="2016", version="v1", convention="ros", start=0.0, end=9.0,
                triples=0, events=1, event_types={}, samples=0, tracks=0, sources=[], ingested_at=0.0)
    return EpisodeInfo(**{**base, **kw})  # type: ignore[arg-type]


def test_a_small_graph_gives_these_facts() -> None:
    g = rdflib.Graph()
    ep, ev, cup = URIRef(LOG + "Exp_1"), URIRef(LOG + "Grasp_1"), URIRef("http://knowrob.org/kb/knowrob_u.owl#Cup_1")
    g.add((ep, RDF.type, URIRef(KR + "UnrealExperiment")))
    g.add((ep, URIRef(KR + "subAction"), ev))
    g.add((ev, RDF.type, URIRef(KR + "GraspingSomething")))
    g.add((ev, URIRef(KR + "startTime"), URIRef(LOG + "timepoint_1.5")))
    g.add((ev, URIRef(KR + "objectActedOn"), cup))
    g.add((cup, URIRef(KR + "depthOfObject"), Literal("0.1", datatype=XSD.double)))
    g.add((cup, URIRef(KR + "widthOfObject"), Literal("2", datatype=XSD.integer)))
    g.add((cup, URIRef(KR + "heightOfObject"), Literal("0.25")))
    g.add((cup, URIRef(KR + "label"), Literal("it's")))
    g.add((cup, URIRef(KR + "handled"), Literal("true", datatype=XSD.boolean)))
    text = episode_facts(_info(), g, ["Cup_1", "Cup_1/handle"])
    e, c, k = f"'{LOG}Exp_1'", f"'{KR}Cup_1'", "'http://knowrob.org/kb/knowrob.owl#"
    # Sorted by (subject, property, object) as written; the knowrob_u: spelling becomes knowrob:.
    assert text.splitlines() == [
        f"kb_facts:episode({e}, 't_1').",
        f"kb_facts:triple({c}, {k}depthOfObject', 0.1).",
        f"kb_facts:triple({c}, {k}handled', true).",
        f"kb_facts:triple({c}, {k}heightOfObject', \"0.25\").",
        f"kb_facts:triple({c}, {k}label', \"it's\").",
        f"kb_facts:triple({c}, {k}widthOfObject', 2).",
        f"kb_facts:triple({e}, {k}subAction', '{LOG}Grasp_1').",
        f"kb_facts:triple({e}, 'http://www.w3.org/1999/02/22-rdf-syntax-ns#type', {k}UnrealExperiment').",
        f"kb_facts:inst({e}, {k}UnrealExperiment').",
        f"kb_facts:triple('{LOG}Grasp_1', {k}objectActedOn', {c}).",
        f"kb_facts:triple('{LOG}Grasp_1', {k}startTime', '{LOG}timepoint_1.5').",
        f"kb_facts:triple('{LOG}Grasp_1', 'http://www.w3.org/1999/02/22-rdf-syntax-ns#type', {k}GraspingSomething').",
        f"kb_facts:inst('{LOG}Grasp_1', {k}GraspingSomething').",
        f"kb_facts:event({e}, '{LOG}Grasp_1', 1.5, 1.0Inf).",  # no end time: open
        f"kb_facts:timepoint('{LOG}timepoint_1.5', 1.5).",
        f"kb_facts:dims({c}, 0.1, 2.0, 0.25).",
        # No rdf:type for Cup_1: its track falls back to the log namespace.
        f"kb_facts:track({e}, '{LOG}Cup_1', 'Cup_1').",
        f"kb_facts:bone({e}, '{LOG}Cup_1', 'handle', 'Cup_1/handle').",
        f"kb_facts:name('cup_1', {c}).",
        f"kb_facts:name('cup_1', '{LOG}Cup_1').",
        f"kb_facts:name('exp_1', {e}).",
        f"kb_facts:name('grasp_1', '{LOG}Grasp_1').",
        f"kb_facts:name('t_1', {e}).",
        f"kb_facts:name('timepoint_1.5', '{LOG}timepoint_1.5').",
        f"kb_facts:stat_inst({e}, {k}GraspingSomething', 1).",
        f"kb_facts:stat_inst({e}, {k}UnrealExperiment', 1).",
        f"kb_facts:stat_prop({e}, {k}depthOfObject', 1, 1, 1).",
        f"kb_facts:stat_prop({e}, {k}handled', 1, 1, 1).",
        f"kb_facts:stat_prop({e}, {k}heightOfObject', 1, 1, 1).",
        f"kb_facts:stat_prop({e}, {k}label', 1, 1, 1).",
        f"kb_facts:stat_prop({e}, {k}objectActedOn', 1, 1, 1).",
        f"kb_facts:stat_prop({e}, {k}startTime', 1, 1, 1).",
        f"kb_facts:stat_prop({e}, {k}subAction', 1, 1, 1).",
        f"kb_facts:stat_prop({e}, {k}widthOfObject', 1, 1, 1).",
        f"kb_facts:stat_prop({e}, 'http://www.w3.org/1999/02/22-rdf-syntax-ns#type', 2, 2, 2).",
        f"kb_facts:stat_events({e}, 1).",
    ]
    assert episode_facts_text("t_1", LOG + "Exp_1", "2016", triples_from_graph(g), ["Cup_1", "Cup_1/handle"], {}) == text


def test_worker_processes_write_what_this_process_writes(logs_memory: Memory, monkeypatch: pytest.MonkeyPatch,
                                                         tmp_path: Path) -> None:
    mirror = Mirror(logs_memory)
    try:
        sequential = {f.name: f.read_text() for f in mirror.files()}
        for f in list(mirror.dir.iterdir()):
            f.unlink()
        monkeypatch.setattr(mirror_module, "PARALLEL_FROM", 2)
        monkeypatch.setattr(mirror_module, "_cores", lambda: 2)
        parallel = {f.name: f.read_text() for f in mirror.files()}
    finally:
        mirror.close()
    assert parallel == sequential
    assert [f.name for f in mirror.dir.iterdir() if f.name.startswith(".")] == []  # job files removed


def test_compiled_facts_are_the_source_facts(logs_memory: Memory, monkeypatch: pytest.MonkeyPatch) -> None:
    mirror = Mirror(logs_memory)
    try:
        files = mirror.files()
    finally:
        mirror.close()
    monkeypatch.setattr(mirror_module, "PARALLEL_FROM", 2)
    monkeypatch.setattr(mirror_module, "_cores", lambda: 2)
    compile_facts(files)  # two swipl processes
    assert all(qlf_matches(f) and qlf_matches(triple_part(f)) for f in files)
    kb = mirror_module._PROLOG_DIR / "kb.pl"
    dump = ("forall((member(P, [episode/2, environment/2, map_object/4, event/4, inst/2, triple/3, timepoint/2, "
            "track/3, bone/4, dims/4, name/2, stat_inst/3, stat_prop/5, stat_events/2, sub/2, subprop/2, is_class/1, "
            "is_property/1]), P = N/A, functor(H, N, A), kb_facts:H), (writeq(H), nl))")
    outs = []
    for parts in ([f for f in files], [g.with_suffix(".qlf") for f in files for g in (f, triple_part(f))]):
        loads = ", ".join(f"load_files('{f}', [silent(true)])" for f in parts)
        outs.append(subprocess.run(["swipl", "-q", "-g", f"use_module('{kb}'), {loads}, {dump}", "-t", "halt"],
                                   capture_output=True, text=True, check=True).stdout)
    assert outs[0] == outs[1]
    assert outs[0].count("\n") == sum(f.read_text().count("\n") - 1 for f in files)  # every fact, the trailer not


def test_an_engine_loads_the_facts_in_the_files_order_however_many_files(logs_memory: Memory) -> None:
    """The answers over several episodes come in one order, the same in every process that opens
    the memory: the catalog's (the fact files' names sort as their episodes' ids), also where
    the facts were written and compiled by several processes. Each order is read in a process
    of its own (one process shares one Prolog)."""
    script = (
        "import json, sys\n"
        "import queries.mirror as m\n"
        "m.PARALLEL_FROM = 2\n"
        "m._cores = lambda: 2\n"
        "from kb.memory import Memory\n"
        "from kb.settings import Settings\n"
        "from queries.engine import Engine\n"
        "e = Engine(Memory(Settings(data_dir=sys.argv[1], _env_file=None)))\n"
        "print(json.dumps([str(t) for t in e.raw('findall(T, kb_facts:episode(_, T), Ts)')[0]['Ts']]))\n"
        "e.close()\n")
    orders = []
    for fresh in (True, False):
        if fresh:  # the first process writes and compiles the facts in two processes, the second loads them
            shutil.rmtree(logs_memory.root / "facts", ignore_errors=True)
        out = subprocess.run([sys.executable, "-c", script, str(logs_memory.root)], capture_output=True, text=True,
                             check=True, cwd=ROOT, env={**os.environ, "PYTHONPATH": str(ROOT)}).stdout
        orders.append(json.loads(out.strip().splitlines()[-1]))
    ids = [i.id for i in logs_memory.episodes()]
    assert len(orders[0]) >= 3
    assert orders[0] == orders[1] == [i for i in ids if i in orders[0]]


def test_every_predicate_comes_in_the_order_of_the_sources_loaded_one_by_one(logs_memory: Memory) -> None:
    """The engine loads the triples' parts and the rest in two threads at once; each predicate's
    clauses are still those of the source files loaded one after the other, in the same order."""
    mirror = Mirror(logs_memory)
    try:
        files = mirror.files()
    finally:
        mirror.close()
    digest = ("forall(member(P, [triple/3, event/4, inst/2, name/2, timepoint/2, track/3, stat_prop/5]), "
              "(P = N/A, functor(H, N, A), findall(H, kb_facts:H, L), length(L, Len), variant_sha1(L, S), "
              "format('~w ~w ~w~n', [N, Len, S])))")
    loads = ", ".join(f"load_files('{f}', [silent(true)])" for f in files)
    kb = mirror_module._PROLOG_DIR / "kb.pl"
    sources = subprocess.run(["swipl", "-q", "-g", f"use_module('{kb}'), {loads}, {digest}", "-t", "halt"],
                             capture_output=True, text=True, check=True).stdout
    script = ("import sys\n"
              "from kb.memory import Memory\n"
              "from kb.settings import Settings\n"
              "from queries.engine import Engine\n"
              "e = Engine(Memory(Settings(data_dir=sys.argv[1], _env_file=None)))\n"
              f"print(e.raw({('with_output_to(string(Out), (' + digest + '))')!r})[0]['Out'].decode(), end='')\n"
              "e.close()\n")
    engine = subprocess.run([sys.executable, "-c", script, str(logs_memory.root)], capture_output=True, text=True,
                            check=True, cwd=ROOT, env={**os.environ, "PYTHONPATH": str(ROOT)}).stdout
    assert len(sources.splitlines()) == 7 and int(sources.split()[1]) > 1000  # triple/3: many clauses
    assert engine == sources
