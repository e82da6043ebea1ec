"""Guarded RDF/XML parsing: XML bombs refused, every error an :class:`kb.errors.InvalidLog` with its position.

The logs declare their namespaces as internal entities (``<!ENTITY log "http://...#">``),
so entities cannot be forbidden outright. :class:`GuardedExpatParser` (``defusedxml``'s
SAX driver) forbids external entities and allows only short internal ones whose text
references no other entity; a budget on the expanded text bounds what the remaining
entities can add, and elements nest at most :data:`MAX_DEPTH` deep. Each refusal
happens while reading, so a bomb fails within milliseconds.

After parsing, every IRI (subject, predicate, object, datatype) is checked to be one
that N-Triples (the store's format) can write and read back.
"""
from __future__ import annotations

import re
import xml.sax
from pathlib import Path
from typing import Any, Mapping, Optional
from xml.sax.saxutils import escape

import rdflib
from defusedxml.expatreader import DefusedExpatParser
from rdflib.parser import InputSource, create_input_source
from rdflib.plugins.parsers.rdfxml import ErrorHandler, RDFXMLHandler

from kb.errors import InvalidLog
from kb.readers._jsonstream import position

__all__ = ["MAX_DEPTH", "MAX_ENTITY_CHARS", "GuardedExpatParser", "parse_rdfxml", "check_iris", "bad_iri"]

#: Deepest element nesting accepted (the logs nest five or six deep).
MAX_DEPTH = 100
#: Longest replacement text of an internal entity (the logs' are namespace IRIs).
MAX_ENTITY_CHARS = 512
#: Expanded text (character data and attribute values) allowed per byte of input, plus a fixed slack.
EXPANSION_FACTOR = 8
EXPANSION_SLACK = 1 << 20
#: Characters of text expat gathers before passing them on.
TEXT_BUFFER = 1 << 20

# N-Triples IRIREF excludes these; rdflib's N-Triples reader also stops at any Unicode space.
_BAD_IRI_CHAR = re.compile(r'[\x00-\x20<>"{}|^`\\\s]')
_SCHEME = re.compile(r"[A-Za-z][A-Za-z0-9+.\-]*:")
_GOOD_IRI = re.compile(r'[A-Za-z][A-Za-z0-9+.\-]*:[^\x00-\x20<>"{}|^`\\\s]*')


class _Refused(ValueError):
    """A guard refused the document; carries the message."""


class GuardedExpatParser(DefusedExpatParser):
    """``defusedxml``'s SAX driver with short, flat internal entities, a depth limit and an expansion budget.

    Its content handler is rdflib's :class:`RDFXMLHandler` (whose element stack gives the depth).
    """

    # Set by xml.sax.expatreader.ExpatParser; its stubs leave them out.
    _parser: Any
    _cont_handler: Any

    def __init__(self, input_bytes: int) -> None:
        super().__init__(forbid_dtd=False, forbid_entities=False, forbid_external=True)
        self.budget = EXPANSION_FACTOR * input_bytes + EXPANSION_SLACK

    def reset(self) -> None:
        """Install the guards on a fresh expat parser."""
        super().reset()
        expat = self._parser
        expat.EntityDeclHandler = self._entity_decl
        expat.UnparsedEntityDeclHandler = self._unparsed_entity_decl
        expat.CharacterDataHandler = self.character_data
        # Text comes in pieces of up to TEXT_BUFFER characters however many entity or
        # character references it holds: rdflib appends each piece to the literal it
        # builds, so many small pieces would cost quadratic time.
        expat.buffer_text = True
        expat.buffer_size = TEXT_BUFFER

    def _entity_decl(self, name: str, is_parameter: bool, value: Optional[str], base: Any, sysid: Any,
                     pubid: Any, notation: Any) -> None:
        if is_parameter or value is None:
            kind = "a parameter entity" if is_parameter else "an external entity"
            raise _Refused(f"expected only internal general entities, got {kind} {name!r}")
        if "&" in value or "%" in value:
            raise _Refused(f"expected entity {name!r} to reference no other entity (nested expansion), got {value[:40]!r}")
        if len(value) > MAX_ENTITY_CHARS:
            raise _Refused(f"expected entity {name!r} of at most {MAX_ENTITY_CHARS} characters, got {len(value)}")

    def _unparsed_entity_decl(self, name: str, base: Any, sysid: Any, pubid: Any, notation: Any) -> None:
        raise _Refused(f"expected only internal general entities, got the unparsed entity {name!r}")

    def _spend(self, n: int) -> None:
        self.budget -= n
        if self.budget < 0:
            raise _Refused("expected entity expansion of at most "
                           f"{EXPANSION_FACTOR} characters per input byte, got more (an entity bomb)")

    def start_element_ns(self, name: str, attrs: Mapping[str, str]) -> None:
        """Check depth and charge attribute text before the content handler sees the element.

        rdflib's handler keeps a stack of the open elements below two entries of its own,
        so the depth needs no count here (and no hook on every end tag).
        """
        if len(self._cont_handler.stack) > MAX_DEPTH + 1:
            raise _Refused(f"expected elements nested at most {MAX_DEPTH} deep, got deeper")
        if attrs:
            self._spend(sum(map(len, attrs.values())))
        super().start_element_ns(name, attrs)

    def character_data(self, data: str) -> None:
        """Charge the text to the expansion budget, then pass it on."""
        self._spend(len(data))
        self._cont_handler.characters(data)


def _where(reader: GuardedExpatParser) -> str:
    expat = reader._parser
    if expat is None:  # the document was read to its end
        return "the end of the file"
    return f"line {expat.CurrentLineNumber}, column {expat.CurrentColumnNumber + 1}"


def parse_rdfxml(path: Path, source: InputSource, size: int, wanted: str) -> rdflib.Graph:
    """Parse RDF/XML from ``source`` (the file ``path`` of ``size`` bytes) into a new graph.

    ``wanted`` names the expected content in messages ("well-formed RDF/XML").

    Raises
    ------
    InvalidLog
        Malformed XML, a refused entity, nesting or expansion, or bad RDF (an invalid
        language tag, IRI, ...), each with line and column; an IRI N-Triples cannot write.
    """
    graph = rdflib.Graph()
    reader = GuardedExpatParser(size)
    reader.start_namespace_decl("xml", "http://www.w3.org/XML/1998/namespace")
    reader.setFeature(xml.sax.handler.feature_namespaces, 1)
    handler = RDFXMLHandler(graph)
    handler.setDocumentLocator(source)  # type: ignore[arg-type]  # as rdflib's own parser does
    reader.setContentHandler(handler)  # type: ignore[arg-type]  # rdflib types its handler loosely
    reader.setErrorHandler(ErrorHandler())
    try:
        reader.parse(source)
    except xml.sax.SAXParseException as e:
        # expat counts columns from 0; positions here count from 1 like the JSON readers.
        raise InvalidLog(str(path), f"line {e.getLineNumber()}, column {(e.getColumnNumber() or 0) + 1}",
                         f"expected {wanted}, got {e.getMessage()}") from None
    except _Refused as e:
        raise InvalidLog(str(path), _where(reader), str(e)) from None
    except (RecursionError, MemoryError):
        raise InvalidLog(str(path), _where(reader), f"expected {wanted}, got a document too large to read") from None
    except Exception as e:  # rdflib raises ParserError, ValueError and bare exceptions for bad RDF
        raise InvalidLog(str(path), _where(reader), f"expected {wanted}, got {type(e).__name__}: {e}") from None
    finally:
        if getattr(source, "auto_close", False):
            source.close()
    check_iris(graph, path)
    return graph


def source_of_bytes(data: bytes, public_id: str) -> InputSource:
    """An input source of ``data`` whose relative IRIs resolve against ``public_id``."""
    return create_input_source(data=data, publicID=public_id, format="xml")


def source_of_file(path: Path) -> InputSource:
    """An input source reading ``path``, its relative IRIs resolving as rdflib resolves a location."""
    return create_input_source(location=str(path), format="xml")


def bad_iri(iri: str) -> Optional[str]:
    """Why N-Triples cannot hold ``iri`` (no scheme, a space, ``<`` ...), or None if it can."""
    if not _SCHEME.match(iri):
        return "expected an absolute IRI (with a scheme)"
    m = _BAD_IRI_CHAR.search(iri)
    if m:
        return f"expected an IRI without spaces, control characters or any of <>\"{{}}|^`\\, got {m.group()!r} in it"
    return None


def _terms(graph: rdflib.Graph) -> set[rdflib.term.Node]:
    """Every subject, predicate and object of ``graph``.

    rdflib's in-memory store (rdflib is pinned) indexes triples by subject, predicate and
    object; their keys are the terms, read at C speed. Another store is iterated.
    """
    indexes = [getattr(graph.store, f"_Memory__{k}", None) for k in ("spo", "pos", "osp")]
    if all(isinstance(i, dict) for i in indexes):
        return set().union(*indexes)  # type: ignore[arg-type]
    terms: set[rdflib.term.Node] = set()
    for triple in graph:
        terms.update(triple)
    return terms


def check_iris(graph: rdflib.Graph, path: Path) -> None:
    """Raise :class:`InvalidLog` for the first IRI of ``graph`` that N-Triples cannot hold."""
    terms = _terms(graph)
    good = _GOOD_IRI.fullmatch
    iris = (t.datatype if isinstance(t, rdflib.Literal) else t for t in terms)
    bad = sorted(str(i) for i in iris if isinstance(i, rdflib.URIRef) and not good(i))
    if bad:
        iri = rdflib.URIRef(bad[0])
        problem = bad_iri(bad[0]) or "expected an IRI N-Triples can hold"
        subject = next((s for s, p, o in graph if iri in (s, p, o) or getattr(o, "datatype", None) == iri), iri)
        raise InvalidLog(str(path), _locate_iri(path, bad[0], subject), f"{problem}: {bad[0][:120]!r}")


def _locate_iri(path: Path, iri: str, subject: rdflib.term.Node) -> str:
    """The line and column where ``iri`` (or its last segment) is written, else its subject."""
    try:
        text = path.read_bytes().decode("utf-8", "replace")
    except OSError:
        text = ""
    tail = re.split(r"[#/;]", iri)[-1]
    bad = _BAD_IRI_CHAR.search(iri)
    head = iri[:bad.end()] if bad else iri  # e.g. a namespace declaration that holds the bad character
    for needle in (iri, tail, escape(tail, {'"': "&quot;"}), head, escape(head, {'"': "&quot;"})):
        if len(needle) >= 3:
            i = text.find(needle)
            if i >= 0:
                return position(text, i)
    return f"individual <{subject}>"
