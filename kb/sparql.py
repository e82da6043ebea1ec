"""SPARQL 1.1 over the memory: a pyoxigraph store, and worker processes that answer with limits.

The one module that imports pyoxigraph. :class:`SparqlStore` holds one named graph per
episode (graph IRI :func:`kb.memory.graph_iri`) and the TBox (``ontology/knowrob.ttl``) in
the default graph. It lives in memory and follows the catalog, the system of record: every
answer starts with :meth:`SparqlStore.sync` against a :func:`snapshot` of the catalog taken
for that request, which drops the graphs of removed or replaced episode versions and loads
the new ones from their ``graph.nt``, so a store never answers from a catalog older than the
request. Rebuilding from scratch takes about 1.3 s for the 90-episode benchmark memory
(165k triples), which is why nothing is persisted.

:class:`SparqlWorkers` runs stores in child processes (``spawn``): pyoxigraph cannot stop
a running query, so a query that overruns its time limit is stopped by killing its process;
a fresh process takes its place and reloads its store on its next request.
"""
from __future__ import annotations

import json
import multiprocessing
import queue
import re
from dataclasses import dataclass, field
from multiprocessing.connection import Connection
from pathlib import Path
from typing import Any, Iterable, Iterator, Optional, Union

import pyoxigraph as ox

from kb.errors import QueryError, QueryLimitExceeded, StoreError
from kb.memory import Memory, graph_iri
from ontology import PREFIXES, TBOX_PATH

__all__ = ["GRAPH_FORMATS", "RDF_EXPORT_FORMATS", "RESULT_FORMATS", "Snapshot", "SparqlAnswer", "SparqlOptions", "SparqlStore",
           "SparqlWorkers", "ntriples_terms", "serialize_ntriples", "snapshot"]

#: Formats of SELECT and ASK results: name -> media type.
RESULT_FORMATS: dict[str, str] = {"json": "application/sparql-results+json", "csv": "text/csv",
                                  "tsv": "text/tab-separated-values"}
#: Formats of CONSTRUCT and DESCRIBE results: name -> media type.
GRAPH_FORMATS: dict[str, str] = {"turtle": "text/turtle", "ntriples": "application/n-triples"}
_RDF_FORMATS = {"turtle": ox.RdfFormat.TURTLE, "ntriples": ox.RdfFormat.N_TRIPLES}
_XSD_STRING = "http://www.w3.org/2001/XMLSchema#string"
_LANG_STRING = "http://www.w3.org/1999/02/22-rdf-syntax-ns#langString"
#: Seconds a worker may take to load its store before it answers (not part of the query's time limit).
LOAD_TIMEOUT = 600.0

#: Episode id -> (version, path of its ``graph.nt``): what the catalog holds at one moment.
Snapshot = dict[str, tuple[str, str]]
Term = Union[ox.NamedNode, ox.BlankNode, ox.Literal, ox.Triple]

# Strings, IRIs and comments, blanked out before looking for keywords.
_OPAQUE = re.compile(r'"""[\s\S]*?"""|\'\'\'[\s\S]*?\'\'\'|"(?:[^"\\\n]|\\.)*"|\'(?:[^\'\\\n]|\\.)*\''
                     r'|<[^<>"{}|^`\\\s]*>|#[^\n]*')
_SERVICE = re.compile(r"(?<![\w?$:])SERVICE(?![\w:-])", re.IGNORECASE)
_FIRST_WORD = re.compile(r"^\s*(?:(?:PREFIX\s+[\w.-]*:|BASE)\s*)*([A-Za-z]+)", re.IGNORECASE)
_UPDATE_WORDS = {"insert", "delete", "load", "clear", "create", "drop", "copy", "move", "add", "with"}


def ntriples_terms(data: bytes) -> list[tuple[Any, str, Any]]:
    """The triples of an N-Triples document as plain tuples, in document order, duplicates dropped.

    IRIs are ``str``, literals ``(lexical form, datatype IRI)`` (``""`` for ``xsd:string``
    and language-tagged strings), blank nodes ``(id,)``. Raises ValueError for a document
    pyoxigraph cannot parse.
    """
    def node(t: Any) -> Any:
        if isinstance(t, ox.NamedNode):
            return t.value
        if isinstance(t, ox.Literal):
            dt = t.datatype.value
            return (t.value, "" if dt in (_XSD_STRING, _LANG_STRING) else dt)
        return (t.value,)

    try:
        rows = {(node(t.subject), t.predicate.value, node(t.object)): None
                for t in ox.parse(data, format=ox.RdfFormat.N_TRIPLES)}
    except SyntaxError as e:
        raise ValueError(f"expected N-Triples, got: {e}") from None
    return list(rows)


def snapshot(memory: Memory) -> Snapshot:
    """The memory's committed episodes as a :data:`Snapshot` (after re-reading the catalog)."""
    memory.refresh()
    return {i.id: (i.version, str(memory.episode_dir(i.id) / "graph.nt")) for i in memory.episodes()}


@dataclass(frozen=True)
class SparqlOptions:
    """How to answer: the formats the client accepts and the limits.

    ``result_format`` (SELECT, ASK) and ``graph_format`` (CONSTRUCT, DESCRIBE) are keys of
    :data:`RESULT_FORMATS` and :data:`GRAPH_FORMATS`, or None when the client accepts none.
    """

    result_format: Optional[str] = "json"
    graph_format: Optional[str] = "turtle"
    max_solutions: int = 10_000
    max_bytes: int = 1_000_000
    default_graphs: tuple[str, ...] = ()
    named_graphs: tuple[str, ...] = ()


@dataclass
class SparqlAnswer:
    """A serialised answer: its form (``select``, ``ask``, ``graph``), media type and body.

    ``count`` is the number of solutions (or triples) in the body; ``truncated`` is None, or
    ``"max_solutions"`` / ``"max_answer_bytes"`` when the answer was cut at that limit.
    """

    form: str
    media_type: str
    body: bytes
    count: int = 0
    truncated: Optional[str] = None


def check_query(text: str) -> None:
    """Refuse what a read-only endpoint must not run: SERVICE (it would fetch over HTTP).

    Raises :class:`QueryError` (kind ``service_refused``).
    """
    if _SERVICE.search(_OPAQUE.sub(" ", text)):
        raise QueryError(text, "expected a query over this memory, got a SERVICE call to another endpoint",
                         "service_refused")


def _syntax_error(text: str, e: SyntaxError) -> QueryError:
    m = _FIRST_WORD.match(_OPAQUE.sub(" ", text))
    if m and m.group(1).lower() in _UPDATE_WORDS:
        return QueryError(text, f"expected a read-only query, got a SPARQL update ({m.group(1).upper()})",
                          "update_refused")
    return QueryError(text, f"expected a SPARQL 1.1 query, got a syntax error: {e}", "syntax")


# -- serialising -------------------------------------------------------------------------------
def _json_term(t: Term) -> dict[str, Any]:
    if isinstance(t, ox.NamedNode):
        return {"type": "uri", "value": t.value}
    if isinstance(t, ox.BlankNode):
        return {"type": "bnode", "value": t.value}
    if isinstance(t, ox.Literal):
        d: dict[str, Any] = {"type": "literal", "value": t.value}
        if t.language:
            d["xml:lang"] = t.language
        elif t.datatype.value not in (_XSD_STRING, _LANG_STRING):
            d["datatype"] = t.datatype.value
        return d
    return {"type": "triple", "value": {"subject": _json_term(t.subject), "predicate": _json_term(t.predicate),
                                        "object": _json_term(t.object)}}


def _csv_field(t: Optional[Term]) -> str:
    if t is None:
        return ""
    v = f"_:{t.value}" if isinstance(t, ox.BlankNode) else (t.value if hasattr(t, "value") else str(t))
    return '"' + v.replace('"', '""') + '"' if any(c in v for c in ',"\r\n') else v


def _rows(form: str, names: list[str], solutions: Iterable[ox.QuerySolution]) -> Iterator[bytes]:
    first = True
    for s in solutions:
        if form == "json":
            row = {n: _json_term(t) for n, t in zip(names, s) if t is not None}
            yield (b"" if first else b",") + json.dumps(row, ensure_ascii=False).encode()
        elif form == "csv":
            yield (",".join(_csv_field(t) for t in s) + "\r\n").encode()
        else:
            yield ("\t".join("" if t is None else str(t) for t in s) + "\n").encode()
        first = False


def _select(solutions: ox.QuerySolutions, fmt: str, opts: SparqlOptions) -> SparqlAnswer:
    names = [v.value for v in solutions.variables]
    if fmt == "json":
        head = b'{"head":{"vars":' + json.dumps(names).encode() + b'},"results":{"bindings":['
    elif fmt == "csv":
        head = (",".join(names) + "\r\n").encode()
    else:
        head = ("\t".join("?" + n for n in names) + "\n").encode()
    parts, size, count, cut = [head], len(head) + 64, 0, None
    for row in _rows(fmt, names, solutions):
        if count == opts.max_solutions:
            cut = "max_solutions"
            break
        if size + len(row) > opts.max_bytes:
            cut = "max_answer_bytes"
            break
        parts.append(row)
        size, count = size + len(row), count + 1
    if fmt == "json":
        tail = b"]}" + (b',"truncated":' + json.dumps({"limit": cut, "solutions": count}).encode() if cut else b"")
        parts.append(tail + b"}")
    return SparqlAnswer("select", RESULT_FORMATS[fmt], b"".join(parts), count, cut)


def _ask(value: bool, fmt: str) -> SparqlAnswer:
    word = "true" if value else "false"
    body = {"json": f'{{"head":{{}},"boolean":{word}}}', "csv": f"_askResult\r\n{word}\r\n",
            "tsv": f"?_askResult\n{word}\n"}[fmt]
    return SparqlAnswer("ask", RESULT_FORMATS[fmt], body.encode(), 1)


def _graph(triples: ox.QueryTriples, fmt: str, opts: SparqlOptions) -> SparqlAnswer:
    kept: list[ox.Triple] = []
    size, cut = 0, None
    for t in triples:
        if len(kept) == opts.max_solutions:
            cut = "max_solutions"
            break
        line = len(str(t)) + 3  # its N-Triples line: an upper bound of its Turtle
        if size + line > opts.max_bytes:
            cut = "max_answer_bytes"
            break
        kept.append(t)
        size += line
    prefixes = {k: str(v) for k, v in PREFIXES.items()} if fmt == "turtle" else None
    body = ox.serialize(kept, format=_RDF_FORMATS[fmt], prefixes=prefixes) or b""
    if cut and fmt == "turtle":
        body = f"# truncated at {cut}: {len(kept)} triples\n".encode() + body
    return SparqlAnswer("graph", GRAPH_FORMATS[fmt], body, len(kept), cut)


#: Formats :func:`serialize_ntriples` writes.
RDF_EXPORT_FORMATS = ("turtle", "trig", "nquads", "jsonld")
_EXPORT = {"turtle": ox.RdfFormat.TURTLE, "trig": ox.RdfFormat.TRIG, "nquads": ox.RdfFormat.N_QUADS,
           "jsonld": ox.RdfFormat.JSON_LD}


def serialize_ntriples(nt_path: Path, fmt: str, graph_name: str) -> bytes:
    """An N-Triples file in ``fmt`` (a name of :data:`RDF_EXPORT_FORMATS`), keeping every lexical form.

    Turtle holds the triples; TriG, N-Quads and JSON-LD put them in the graph ``graph_name``.
    (rdflib 7.6 writes ``xsd:double`` literals in Turtle and TriG as ``%e``, six digits.)
    """
    triples = ox.parse(path=str(nt_path), format=ox.RdfFormat.N_TRIPLES)
    prefixes = {k: str(v) for k, v in PREFIXES.items()}
    if fmt == "turtle":
        return ox.serialize(list(triples), format=_EXPORT[fmt], prefixes=prefixes) or b""
    g = ox.NamedNode(graph_name)
    quads = [ox.Quad(t.subject, t.predicate, t.object, g) for t in triples]
    return ox.serialize(quads, format=_EXPORT[fmt], prefixes=prefixes if fmt == "trig" else None) or b""


# -- the store ---------------------------------------------------------------------------------
class SparqlStore:
    """An in-memory pyoxigraph store of the TBox and of one named graph per episode."""

    def __init__(self, tbox_path: Path = TBOX_PATH) -> None:
        self._store = ox.Store()
        self._store.load(path=str(tbox_path), format=ox.RdfFormat.TURTLE)
        self.loaded: dict[str, str] = {}  #: episode id -> version held
        self._prefixes = {k: str(v) for k, v in PREFIXES.items()}

    def sync(self, snap: Snapshot) -> int:
        """Make the store hold exactly the episode versions of ``snap``; returns how many it loaded.

        Raises :class:`StoreError` when a graph file cannot be read (the catalog moved on).
        """
        for eid in [e for e, v in self.loaded.items() if snap.get(e, ("",))[0] != v]:
            self._drop(eid)
        n = 0
        for eid, (version, path) in sorted(snap.items()):
            if eid in self.loaded:
                continue
            try:
                self._store.load(path=path, format=ox.RdfFormat.N_TRIPLES, to_graph=ox.NamedNode(graph_iri(eid)))
            except (OSError, SyntaxError) as e:
                self._drop(eid)
                raise StoreError(f"expected the graph of episode {eid!r} at {path!r}, got: {e}") from None
            self.loaded[eid] = version
            n += 1
        return n

    def _drop(self, eid: str) -> None:
        g = ox.NamedNode(graph_iri(eid))
        if self._store.contains_named_graph(g):
            self._store.remove_graph(g)
        self.loaded.pop(eid, None)

    def __len__(self) -> int:
        return len(self._store)

    def query(self, text: str) -> Any:
        """The raw pyoxigraph result of ``text`` (solutions, boolean or triples), unlimited."""
        return self._store.query(text, prefixes=self._prefixes)

    def answer(self, text: str, opts: SparqlOptions = SparqlOptions()) -> SparqlAnswer:
        """Run a read-only query and serialise its answer within the limits of ``opts``.

        Raises :class:`QueryError`: kind ``syntax``, ``update_refused``, ``service_refused``, or
        ``not_acceptable`` when the client accepts no format of the query's form.
        """
        check_query(text)
        kw: dict[str, Any] = {}
        if opts.default_graphs:
            kw["default_graph"] = [ox.NamedNode(g) for g in opts.default_graphs]
        if opts.named_graphs:
            kw["named_graphs"] = [ox.NamedNode(g) for g in opts.named_graphs]
        try:
            result = self._store.query(text, prefixes=self._prefixes, **kw)
        except SyntaxError as e:
            raise _syntax_error(text, e) from None
        fmt = opts.graph_format if isinstance(result, ox.QueryTriples) else opts.result_format
        if fmt is None:
            offered = GRAPH_FORMATS if isinstance(result, ox.QueryTriples) else RESULT_FORMATS
            raise QueryError(text, f"expected an Accept header or format among {sorted(offered.values())!r} "
                                   "for this query form, got none of them", "not_acceptable")
        try:
            if isinstance(result, ox.QueryBoolean):
                return _ask(bool(result), fmt)
            if isinstance(result, ox.QueryTriples):
                return _graph(result, fmt, opts)
            return _select(result, fmt, opts)
        except OSError as e:  # evaluation errors surface while iterating
            raise QueryError(text, f"expected the query to evaluate, got: {e}", "query_error") from None


# -- worker processes --------------------------------------------------------------------------
def _worker_main(conn: Connection, tbox_path: str) -> None:
    """A worker's loop: sync, say so, answer; until the pipe closes."""
    store = SparqlStore(Path(tbox_path))
    while True:
        try:
            snap, text, opts = conn.recv()
        except (EOFError, OSError):
            return
        try:
            store.sync(snap)
            conn.send(("synced",))
            conn.send(("ok", store.answer(text, opts)))
        except QueryError as e:
            conn.send(("error", e.kind, e.detail))
        except StoreError as e:
            conn.send(("error", "store", str(e)))


@dataclass
class _Worker:
    process: Any
    conn: Connection
    alive: bool = field(default=True)

    def stop(self) -> None:
        self.alive = False
        self.process.kill()
        self.process.join(5)
        self.conn.close()
        self.process.close()


class SparqlWorkers:
    """``size`` worker processes, each with its own :class:`SparqlStore`; started on first use."""

    def __init__(self, size: int = 1, tbox_path: Path = TBOX_PATH) -> None:
        self._ctx = multiprocessing.get_context("spawn")
        self._tbox = str(tbox_path)
        self._idle: "queue.Queue[Optional[_Worker]]" = queue.Queue()
        self._all: list[_Worker] = []
        self.closed = False
        for _ in range(size):
            self._idle.put(None)  # a slot; its process starts when first taken

    def _spawn(self) -> _Worker:
        parent, child = self._ctx.Pipe()
        p = self._ctx.Process(target=_worker_main, args=(child, self._tbox), daemon=True, name="kb-sparql")
        p.start()
        child.close()
        w = _Worker(p, parent)
        self._all.append(w)
        return w

    def answer(self, snap: Snapshot, text: str, opts: SparqlOptions, time_limit: float) -> SparqlAnswer:
        """Answer ``text`` over ``snap`` in a worker (blocking; run it in a thread).

        Raises :class:`QueryLimitExceeded` (``time_limit``) after killing the worker when the
        query runs longer than ``time_limit`` seconds, :class:`QueryError` for a refused or
        malformed query, :class:`StoreError` when the store cannot follow the catalog.
        """
        if self.closed:
            raise StoreError("expected a running SPARQL service, got one that is shut down")
        w = self._idle.get()
        try:
            if w is None or not w.alive:
                w = self._spawn()
            w.conn.send((snap, text, opts))
            reply = self._recv(w, LOAD_TIMEOUT, text)
            if reply[0] == "synced":
                reply = self._recv(w, time_limit, text)
        except BaseException:
            if w is not None and w.alive:
                self._retire(w)
            self._idle.put(None)
            raise
        self._idle.put(w)
        if reply[0] == "ok":
            answer: SparqlAnswer = reply[1]
            return answer
        if reply[1] == "store":
            raise StoreError(reply[2])
        raise QueryError(text, reply[2], reply[1])

    def _retire(self, w: _Worker) -> None:
        w.stop()
        if w in self._all:
            self._all.remove(w)

    @staticmethod
    def _recv(w: _Worker, timeout: float, text: str) -> Any:
        if not w.conn.poll(timeout):
            raise QueryLimitExceeded(text, "time_limit",
                                     f"expected the query to finish within {timeout:g} s, it ran longer and was stopped")
        try:
            return w.conn.recv()
        except EOFError:
            raise StoreError("expected an answer from the SPARQL worker, it exited") from None

    def close(self) -> None:
        """Stop every worker process."""
        self.closed = True
        for w in self._all:
            if w.alive:
                w.stop()
        self._all.clear()
