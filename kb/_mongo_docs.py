"""The documents of the MongoDB memory: triples as KnowRob 2 keeps them, and files as chunks.

A triple is one document ``{s, p, o, graph}`` (KnowRob 2's mongolog triple store: subject,
property and object, and the named graph it belongs to), plus what makes it lossless and
collectable here: ``episode`` and ``version``, and the kinds of its nodes — ``st: "b"`` for a
blank-node subject, ``ot`` ``"i"`` (IRI), ``"b"`` (blank node) or ``"l"`` (literal, ``o`` its
lexical form, ``dt`` its datatype IRI, ``lang`` its language tag).

A file of an episode version (a point cloud ``clouds/<Object>.npy``, a view
``images/<Object>_<k>.png``) is stored as chunks of at most :data:`CHUNK` bytes,
``{episode, version, name, n, data}``, below MongoDB's 16 MB document limit.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any, Iterable, Iterator

import rdflib
from rdflib import BNode, Literal, URIRef

__all__ = ["CHUNK", "doc_from_triple", "triple_from_doc", "file_docs", "join_chunks"]

#: Bytes per file chunk document.
CHUNK = 8 << 20


def doc_from_triple(triple: tuple[Any, Any, Any], graph: str, episode: str, version: str) -> dict[str, Any]:
    """The document of one rdflib triple of ``graph`` (an IRI) in an episode version."""
    s, p, o = triple
    doc: dict[str, Any] = {"s": str(s), "p": str(p), "o": str(o), "graph": graph, "episode": episode,
                           "version": version}
    if isinstance(s, BNode):
        doc["st"] = "b"
    if isinstance(o, URIRef):
        doc["ot"] = "i"
    elif isinstance(o, BNode):
        doc["ot"] = "b"
    else:
        doc["ot"] = "l"
        if isinstance(o, Literal):
            if o.datatype is not None:
                doc["dt"] = str(o.datatype)
            if o.language:
                doc["lang"] = o.language
    return doc


def triple_from_doc(doc: dict[str, Any]) -> tuple[Any, Any, Any]:
    """The rdflib triple a document holds (the inverse of :func:`doc_from_triple`)."""
    s: Any = BNode(doc["s"]) if doc.get("st") == "b" else URIRef(doc["s"])
    kind = doc.get("ot", "l")
    o: Any
    if kind == "i":
        o = URIRef(doc["o"])
    elif kind == "b":
        o = BNode(doc["o"])
    else:
        dt = doc.get("dt")
        o = Literal(doc["o"], datatype=URIRef(dt) if dt else None, lang=doc.get("lang"))
    return s, URIRef(doc["p"]), o


def graph_from_docs(docs: Iterable[dict[str, Any]], identifier: str) -> rdflib.Graph:
    """An rdflib graph named ``identifier`` of the given triple documents."""
    g = rdflib.Graph(identifier=URIRef(identifier))
    for doc in docs:
        g.add(triple_from_doc(doc))
    return g


def file_docs(root: Path, episode: str, version: str) -> Iterator[dict[str, Any]]:
    """Chunk documents of every file under ``root`` (names relative to it, ``/``-separated)."""
    for path in sorted(p for p in root.rglob("*") if p.is_file()):
        data = path.read_bytes()
        name = path.relative_to(root).as_posix()
        for n, at in enumerate(range(0, max(len(data), 1), CHUNK)):
            yield {"episode": episode, "version": version, "name": name, "n": n, "data": data[at:at + CHUNK]}


def join_chunks(docs: Iterable[dict[str, Any]]) -> dict[str, bytes]:
    """File name → bytes from chunk documents (in any order)."""
    parts: dict[str, list[tuple[int, bytes]]] = {}
    for d in docs:
        parts.setdefault(str(d["name"]), []).append((int(d["n"]), bytes(d["data"])))
    return {name: b"".join(chunk for _, chunk in sorted(chunks)) for name, chunks in parts.items()}
