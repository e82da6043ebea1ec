"""The Prolog mirror of the memory: generated, compiled fact files.

Each committed episode version gets one fact file (``ep-<id>.<version>-f<format>.pl``)
in ``<data_dir>/facts/v<format>/``; the TBox plus the schema of all episodes gets
``tbox-<hash>.pl``. The fact text is computed from the episode's stored N-Triples without
rdflib (:mod:`queries._facts`; rdflib only for semantic-map poses), by worker processes when
many files are missing at once (a first open). :func:`compile_facts` compiles them to
``.qlf`` in separate ``swipl`` processes (``kb ingest`` does so right away), one per core,
without running the facts through term expansion (``fact_compile.pl``), each file in two parts:
its ``triple/3`` clauses (``<stem>.t.qlf``, see :func:`triple_part`) and the rest
(``<stem>.qlf``); the engine loads the two parts of all files in two threads at once, each
part in the files' order (``kb_fact_load:kb_load_fact_parts/3``, queries/fact_load.pl). Files are written atomically, with their triples sorted so that the order of
solutions is reproducible, and end with :data:`TRAILER`; they are derived data, checked
rather than fsynced: a missing or torn file (no trailer, unreadable schema, a ``.qlf``
without its recorded checksum) is regenerated.

Code of another fact format on the same data dir keeps to its own ``v<format>``
directory. Each :class:`Mirror` holds a shared lock on ``facts/v<format>.lock``;
the directory of another format is removed only when nobody holds its lock and
nothing in it changed for :data:`STALE_FORMAT_S` seconds.

Facts (all in module ``kb_facts``, static, multifile; IRIs are canonical, see
:func:`ontology.canonical_iri`)::

    episode(EpIRI, Tag)                 event(EpIRI, Ev, Start, End)   % seconds
    environment(MapIRI, Tag)            % a semantic map ingested on its own (generation "map")
    map_object(EpIRI, MapIRI, Obj, [X,Y,Z,QX,QY,QZ,QW])                % semantic-map poses
    inst(I, Class)                      triple(S, P, O)                % O: IRI atom or literal
    timepoint(TpIRI, Seconds)           track(EpIRI, ActorIRI, Track)  % pose-store track name
    bone(EpIRI, ActorIRI, Bone, Track)  dims(Obj, Depth, Width, Height)
    name(LowerLocalName, IRI)           stat_inst(EpIRI, Class, N)
    stat_prop(EpIRI, P, N, NSubjects, NObjects)   stat_events(EpIRI, N)
    sub(C, Super)  subprop(P, Super)  is_class(C)  is_property(P)        % tbox file
"""
from __future__ import annotations

import fcntl
import hashlib
import json
import os
import shutil
import subprocess
import sys
import time
from collections import defaultdict
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Iterable, Optional

import rdflib
from rdflib import OWL, RDF, RDFS, URIRef

from kb.errors import QueryError
from kb.memory import EpisodeInfo, Memory
from kb.posestore import file_sha256
from kb.readers.semantic_map import map_object_poses
from kb.sparql import ntriples_terms
from ontology import class_closure, load_tbox, property_closure
from queries import _plterm as pt
from queries._facts import episode_facts_text, local_name, needs_map_graph, schema_of_triples, triples_from_graph

__all__ = ["Mirror", "episode_facts", "schema_of", "tbox_facts", "record_qlf", "qlf_matches", "compile_facts",
           "FACTS_FORMAT", "TRAILER", "STALE_FORMAT_S", "PARALLEL_FROM", "SNAPSHOT_PREFIX", "triple_part", "atomic_write",
           "fact_compile_goal", "place_parts"]

#: Bump when the fact layout changes; each format has its own directory ``facts/v<format>/``.
FACTS_FORMAT = 7
#: Last line of every generated fact file; a file without it is torn and regenerated.
TRAILER = "% end of generated facts\n"
#: Names of the snapshot files (queries/snapshot.py), which ``Mirror.files`` leaves to that module.
SNAPSHOT_PREFIX = "snapshot-"
#: Age (seconds since the last change) after which an unlocked directory of another format is removed.
STALE_FORMAT_S = 7 * 24 * 3600.0
#: Fact files to write (or compile) at once from which on the work is spread over one process per core.
PARALLEL_FROM = 16
_PROLOG_DIR = Path(__file__).resolve().parent


def episode_facts(info: EpisodeInfo, graph: rdflib.Graph, tracks: Iterable[str]) -> str:
    """Prolog source of one episode's facts, from its rdflib graph."""
    return episode_facts_text(info.id, info.iri, info.generation, triples_from_graph(graph), tracks,
                              map_object_poses(graph, info.id))


def schema_of(graph: rdflib.Graph) -> dict[str, list[Any]]:
    """Classes, properties and subclass/subproperty axioms an episode graph declares or uses."""
    return schema_of_triples(triples_from_graph(graph))


def tbox_facts(schemas: Iterable[dict[str, list]]) -> str:
    """Prolog source of the class and property closures over the TBox and the episodes' schemas."""
    g = rdflib.Graph()
    for t in load_tbox():
        g.add(t)
    extra_classes: set[str] = set()
    extra_props: set[str] = set()
    for sch in schemas:
        extra_classes.update(sch["classes"])
        extra_props.update(sch["properties"])
        for a, b in sch["subclass"]:
            g.add((URIRef(a), RDFS.subClassOf, URIRef(b)))
        for a, b in sch["subprop"]:
            g.add((URIRef(a), RDFS.subPropertyOf, URIRef(b)))
    for c in extra_classes:
        g.add((URIRef(c), RDF.type, OWL.Class))
    for p in extra_props:
        g.add((URIRef(p), RDF.type, RDF.Property))
    classes = class_closure(g)
    props = property_closure(g)
    for p in extra_props:
        props.setdefault(p, frozenset({p}))
    for c in extra_classes:
        classes.setdefault(c, frozenset({c}))
    out: list[str] = []
    names: dict[str, set[str]] = defaultdict(set)
    for c in sorted(classes):
        out.append(f"kb_facts:is_class({pt.atom(c)}).\n")
        names[local_name(c).lower()].add(c)
        for sup in sorted(classes[c]):
            out.append(f"kb_facts:sub({pt.atom(c)}, {pt.atom(sup)}).\n")
    for p in sorted(props):
        out.append(f"kb_facts:is_property({pt.atom(p)}).\n")
        names[local_name(p).lower()].add(p)
        for sup in sorted(props[p]):
            out.append(f"kb_facts:subprop({pt.atom(p)}, {pt.atom(sup)}).\n")
    for lc, iris in sorted(names.items()):
        for iri in sorted(iris):
            out.append(f"kb_facts:name({pt.atom(lc)}, {pt.atom(iri)}).\n")
    return "".join(out)


def atomic_write(path: Path, text: str) -> None:
    """Write ``text`` (and, for a ``.pl``, the trailer) to a temporary file renamed to ``path``.

    No fsync: every reader checks what it reads (the trailer, the JSON, the ``.qlf``'s checksum).
    """
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
        if path.suffix == ".pl":
            f.write(TRAILER)
    os.replace(tmp, path)


def _is_whole(pl: Path) -> bool:
    """True if the fact file ``pl`` exists and ends with :data:`TRAILER`."""
    end = TRAILER.encode()
    try:
        with open(pl, "rb") as f:
            f.seek(0, os.SEEK_END)
            if f.tell() < len(end):
                return False
            f.seek(-len(end), os.SEEK_END)
            return f.read() == end
    except FileNotFoundError:
        return False


def triple_part(source: Path) -> Path:
    """The name under which the ``triple/3`` part of ``source`` is compiled: its ``.qlf`` and checksum go beside it."""
    return source.with_suffix(".t.pl")


def record_qlf(source: Path, qlf: Path) -> None:
    """Record the sha256, size and modification time of ``qlf``, compiled from ``source``, beside it (``<stem>.qlfsum``).

    Call before renaming ``qlf`` into place, so a kill leaves a mismatch (a recompile), never a match.
    """
    st = qlf.stat()
    atomic_write(source.with_suffix(".qlfsum"), f"{file_sha256(qlf)} {st.st_size} {st.st_mtime_ns}")


def qlf_matches(source: Path) -> bool:
    """True if ``source``'s ``.qlf`` is the file compiled from it: recorded size and time, else recorded sha256.

    SWI-Prolog aborts the whole process on a torn ``.qlf`` and loads an empty one as
    nothing, so the engine loads only a ``.qlf`` that passes this check. A file still of
    the size and modification time recorded when it was compiled (rename keeps both) is
    not hashed again: hashing every ``.qlf`` took a second of each reopen of 900 episodes.
    """
    try:
        recorded = source.with_suffix(".qlfsum").read_text().split()
        qlf = source.with_suffix(".qlf")
        if len(recorded) == 3:
            st = qlf.stat()
            if [str(st.st_size), str(st.st_mtime_ns)] == recorded[1:]:
                return True
        return bool(recorded) and recorded[0] == file_sha256(qlf)
    except (FileNotFoundError, UnicodeDecodeError):
        return False


def _cores() -> int:
    """Cores this process may run on."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)


def _workers(n: int) -> int:
    """Processes to spread ``n`` files over: one per core (at most 4), 1 below :data:`PARALLEL_FROM`."""
    return 1 if n < PARALLEL_FROM else max(1, min(_cores(), 4))


@dataclass(frozen=True)
class _Job:
    """One episode's fact file to write from its stored N-Triples (picklable, for worker processes)."""

    episode_id: str
    iri: str
    generation: str
    triples: int
    tracks: tuple[str, ...]
    nt: str
    pl: str
    schema: str


def _write_job(job: _Job) -> Optional[str]:
    """Write the schema and fact file of ``job``; None, or why the caller must go through rdflib instead."""
    try:
        triples = ntriples_terms(Path(job.nt).read_bytes())
    except (OSError, ValueError) as e:
        return str(e)
    if len(triples) != job.triples:
        return f"expected {job.triples} triples as ingested, parsed {len(triples)}"
    map_poses = {}
    if needs_map_graph(triples):
        graph = rdflib.Graph()
        graph.parse(job.nt, format="nt")
        map_poses = map_object_poses(graph, job.episode_id)
    schema = schema_of_triples(triples)
    atomic_write(Path(job.schema), json.dumps(schema))
    atomic_write(Path(job.pl), episode_facts_text(job.episode_id, job.iri, job.generation, triples, job.tracks,
                                                   map_poses, schema))
    return None


def _run_jobs(jobs: list[_Job], scratch: Path) -> list[Optional[str]]:
    """Run ``jobs`` (:func:`_write_job`), spread over one ``python`` process per core if there are many.

    Worker processes are started as commands (not ``multiprocessing``), so they never import the
    caller's main module, and this process's threads (the Prolog thread) are never forked.
    A worker that fails leaves its jobs to this process.
    """
    k = _workers(len(jobs))
    if k == 1:
        return [_write_job(job) for job in jobs]
    chunks = [jobs[i::k] for i in range(k)]
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in (str(_PROLOG_DIR.parent), os.environ.get("PYTHONPATH"))
                                                      if p))
    runs = []
    for i, chunk in enumerate(chunks):
        path = scratch / f".jobs-{os.getpid()}-{i}.json"
        path.write_text(json.dumps([asdict(job) for job in chunk]))
        runs.append((path, subprocess.Popen([sys.executable, "-c", "import queries.mirror as m; m._job_worker()", str(path)],
                                            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True, env=env)))
    results: list[list[Optional[str]]] = []
    for (path, proc), chunk in zip(runs, chunks):
        out, _ = proc.communicate()
        path.unlink(missing_ok=True)
        try:
            got = json.loads(out.splitlines()[-1]) if proc.returncode == 0 else None
        except (ValueError, IndexError):
            got = None
        results.append(got if isinstance(got, list) and len(got) == len(chunk) else [_write_job(j) for j in chunk])
    failed: list[Optional[str]] = [None] * len(jobs)
    for i, got in enumerate(results):
        failed[i::k] = got
    return failed


def _job_worker() -> None:
    """Entry point of a worker process: run the jobs in the JSON file ``sys.argv[1]``; print their outcomes."""
    jobs = [_Job(**{**d, "tracks": tuple(d["tracks"])}) for d in json.loads(Path(sys.argv[1]).read_text())]
    print(json.dumps([_write_job(job) for job in jobs]))


def fact_compile_goal(call: str) -> str:
    """A ``swipl -g`` goal that loads kb.pl (its declarations of ``kb_facts``) and fact_compile.pl, then runs ``call``."""
    return (f"use_module({pt.atom(str(_PROLOG_DIR / 'kb.pl'))}), "
            f"use_module({pt.atom(str(_PROLOG_DIR / 'fact_compile.pl'))}), {call}")


def place_parts(source: Path, stub: Path, tstub: Path) -> None:
    """Record the checksums of ``source``'s two parts, compiled at ``stub``'s and ``tstub``'s ``.qlf``, and
    rename them into place (the triples' part first)."""
    for part, compiled in ((triple_part(source), tstub), (source, stub)):
        record_qlf(part, compiled.with_suffix(".qlf"))
        os.replace(compiled.with_suffix(".qlf"), part.with_suffix(".qlf"))


def compile_facts(sources: list[Path]) -> None:
    """Compile fact files to ``.qlf`` in separate ``swipl`` processes (one per core for many files).

    Compiling in the engine's own Prolog would unload each file afterwards, which costs
    time in proportion to all the facts already loaded for the same (multifile)
    predicates. Each file is compiled through a private stub (``.<stem>.<pid>.pl``,
    fact_compile.pl) whose ``.qlf`` is renamed into place after its checksum is recorded,
    so a kill never leaves a half-written ``.qlf`` under the real name.
    """
    if not sources:
        return
    pairs = [(src, src.with_name(f".{src.stem}.{os.getpid()}.pl"), src.with_name(f".{src.stem}.t.{os.getpid()}.pl"))
             for src in sources]
    k = _workers(len(pairs))
    chunks = [pairs[i::k] for i in range(k)]
    procs = []
    try:
        for chunk in chunks:
            terms = ", ".join(f"{pt.atom(str(src))}-{pt.atom(str(stub))}-{pt.atom(str(tstub))}"
                              for src, stub, tstub in chunk)
            goal = fact_compile_goal(f"fact_compile:compile_fact_files([{terms}])")
            procs.append((goal, subprocess.Popen(["swipl", "-q", "--nosignals", "-g", goal, "-t", "halt"],
                                                 stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)))
        for goal, proc in procs:
            _, err = proc.communicate()
            if proc.returncode != 0:
                raise QueryError(goal[:200], f"expected the fact files to compile, swipl said: {err.strip()[:2000]}")
        for src, stub, tstub in pairs:
            place_parts(src, stub, tstub)
    finally:
        for _, proc in procs:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
        for _, stub, tstub in pairs:
            for compiled in (stub, tstub):
                compiled.unlink(missing_ok=True)
                compiled.with_suffix(".qlf").unlink(missing_ok=True)


def _collect_other_formats(facts: Path, fmt: int, now: float) -> None:
    """Remove the directories of other fact formats that nobody uses and nothing changed lately."""
    for d in facts.glob("v*"):
        if not d.is_dir() or d.name == f"v{fmt}":
            continue
        with open(facts / f"{d.name}.lock", "a+") as lock:
            try:
                fcntl.flock(lock.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                continue  # a process of that format runs
            newest = max((f.stat().st_mtime for f in d.iterdir()), default=d.stat().st_mtime)
            if now - newest > STALE_FORMAT_S:
                shutil.rmtree(d, ignore_errors=True)


class Mirror:
    """Keeps the generated fact files of a memory up to date.

    ``files()`` returns the files the engine must have loaded: one per
    committed episode plus the TBox file; stale files are removed.
    ``fmt`` is the fact format (its directory); other formats' files are left alone.
    """

    def __init__(self, memory: Memory, fmt: int = FACTS_FORMAT) -> None:
        self.memory = memory
        self.format = fmt
        facts = Path(memory.root) / "facts"
        facts.mkdir(exist_ok=True)
        # Held for the mirror's life: tells mirrors of other formats that this directory is in use.
        self._lock = open(facts / f"v{fmt}.lock", "a+")
        fcntl.flock(self._lock.fileno(), fcntl.LOCK_SH)
        self.dir = facts / f"v{fmt}"
        self.dir.mkdir(exist_ok=True)
        _collect_other_formats(facts, fmt, time.time())

    def close(self) -> None:
        """Release the lock on this format's directory."""
        self._lock.close()

    def __del__(self) -> None:
        lock = getattr(self, "_lock", None)
        if lock is not None:
            lock.close()

    def _stem(self, info: EpisodeInfo) -> str:
        return f"ep-{info.dirname}-f{self.format}"

    def _missing(self, info: EpisodeInfo) -> bool:
        pl = self.dir / f"{self._stem(info)}.pl"
        return not _is_whole(pl) or not pl.with_suffix(".schema.json").exists()

    def episode_file(self, info: EpisodeInfo) -> Path:
        """The fact file of one episode version, generated if missing or torn."""
        if self._missing(info):
            self._generate([info])
        return self.dir / f"{self._stem(info)}.pl"

    def _generate(self, infos: list[EpisodeInfo]) -> None:
        """Write the fact files of ``infos``: from their N-Triples, in worker processes if there are many."""
        jobs = []
        for info in infos:
            pl = self.dir / f"{self._stem(info)}.pl"
            jobs.append(_Job(info.id, info.iri, info.generation, info.triples, tuple(self.memory.poses(info.id).tracks),
                             str(self.memory.episode_dir(info.id) / "graph.nt"), str(pl),
                             str(pl.with_suffix(".schema.json"))))
        failed = _run_jobs(jobs, self.dir)
        for info, why in zip(infos, failed):
            if why is not None:  # pyoxigraph refused the file or it is gone: rdflib reads it (or says why not)
                self._generate_from_graph(info)

    def _generate_from_graph(self, info: EpisodeInfo) -> None:
        graph = self.memory.graph(info.id)
        pl = self.dir / f"{self._stem(info)}.pl"
        atomic_write(pl.with_suffix(".schema.json"), json.dumps(schema_of(graph)))
        atomic_write(pl, episode_facts(info, graph, self.memory.poses(info.id).tracks))

    def _schema(self, info: EpisodeInfo) -> dict[str, list]:
        path = self.dir / f"{self._stem(info)}.schema.json"
        try:
            return json.loads(path.read_text())
        except ValueError:  # torn: regenerate it with the fact file
            path.unlink(missing_ok=True)
            self.episode_file(info)
            return json.loads(path.read_text())

    def tbox_file(self, infos: list[EpisodeInfo]) -> Path:
        """The TBox fact file for the given episodes' schemas, generated if missing or torn."""
        schemas = []
        for info in infos:
            self.episode_file(info)
            schemas.append(self._schema(info))
        key = hashlib.sha256(json.dumps([self.format, schemas], sort_keys=True).encode()).hexdigest()[:16]
        pl = self.dir / f"tbox-{key}.pl"
        if not _is_whole(pl):
            atomic_write(pl, tbox_facts(schemas))
        return pl

    def files(self) -> list[Path]:
        """Fact files of the current catalog (TBox first); removes files of gone versions."""
        infos = self.memory.episodes()
        self._generate([i for i in infos if self._missing(i)])
        wanted = [self.tbox_file(infos)] + [self.episode_file(i) for i in infos]
        keep = {p.stem for p in wanted} | {triple_part(p).stem for p in wanted} | {f"{self._stem(i)}.schema" for i in infos}
        for f in self.dir.iterdir():
            if f.name.startswith((".", SNAPSHOT_PREFIX)):
                continue  # a temporary file another writer may still be renaming into place; a snapshot's
            if f.name.rsplit(".", 1)[0] not in keep:
                f.unlink(missing_ok=True)
        return wanted
