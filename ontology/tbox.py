"""The project's KnowRob TBox (``knowrob.ttl``) and its subclass/subproperty closures.

The closures are what ``type/2``, ``subclass_of/2`` and ``property/3`` reason over: reflexive,
transitive, with ``owl:equivalentClass``/``owl:equivalentProperty`` read in both directions, and
keyed by canonical IRIs (:func:`ontology.aliases.canonical_iri`).
"""

from __future__ import annotations

from collections.abc import Iterable
from functools import lru_cache
from pathlib import Path

from rdflib import BNode, Graph, URIRef
from rdflib.namespace import OWL as _OWL
from rdflib.namespace import RDF as _RDF
from rdflib.namespace import RDFS as _RDFS

from ontology.aliases import canonical_iri
from ontology.namespaces import PREFIXES

__all__ = ["TBOX_PATH", "class_closure", "load_tbox", "property_closure"]

TBOX_PATH: Path = Path(__file__).resolve().with_name("knowrob.ttl")
"""Location of the Turtle TBox, beside this module (it ships inside the package)."""

_CLASS_TYPES = (_OWL.Class, _RDFS.Class)
_PROPERTY_TYPES = (
    _RDF.Property,
    _OWL.ObjectProperty,
    _OWL.DatatypeProperty,
    _OWL.AnnotationProperty,
    _OWL.SymmetricProperty,
    _OWL.TransitiveProperty,
    _OWL.FunctionalProperty,
    _OWL.InverseFunctionalProperty,
)


@lru_cache(maxsize=1)
def _parsed_tbox() -> Graph:
    graph = Graph()
    graph.parse(TBOX_PATH, format="turtle")
    return graph


def load_tbox() -> Graph:
    """Return a fresh copy of the TBox graph, with :data:`~ontology.namespaces.PREFIXES` bound.

    The file is parsed once per process; each call copies the parsed triples (about 1,000),
    so callers may add to or change the result freely.
    """
    copy = Graph()
    for prefix, namespace in PREFIXES.items():
        copy.bind(prefix, namespace, override=True)
    for triple in _parsed_tbox():
        copy.add(triple)
    return copy


def class_closure(graph: Graph | None = None) -> dict[str, frozenset[str]]:
    """Map every named class to the set of its superclasses, itself included.

    ``graph`` defaults to the project TBox. Classes are the IRIs typed ``owl:Class`` or
    ``rdfs:Class`` and every IRI on either side of ``rdfs:subClassOf`` or
    ``owl:equivalentClass``; all are canonicalised, so alias spellings merge into one key.
    """
    g = _parsed_tbox() if graph is None else graph
    return _closure(g, _CLASS_TYPES, _RDFS.subClassOf, _OWL.equivalentClass)


def property_closure(graph: Graph | None = None) -> dict[str, frozenset[str]]:
    """Map every named property to the set of its super-properties, itself included.

    ``graph`` defaults to the project TBox. Properties are the IRIs typed as an RDF or OWL
    property and every IRI on either side of ``rdfs:subPropertyOf`` or
    ``owl:equivalentProperty``, canonicalised as in :func:`class_closure`.
    """
    g = _parsed_tbox() if graph is None else graph
    return _closure(g, _PROPERTY_TYPES, _RDFS.subPropertyOf, _OWL.equivalentProperty)


def _closure(
    graph: Graph, types: Iterable[URIRef], sub: URIRef, equivalent: URIRef
) -> dict[str, frozenset[str]]:
    parents: dict[str, set[str]] = {}

    def node(term: object) -> str | None:
        # Blank nodes are anonymous class expressions (restrictions, unions): not named terms.
        if isinstance(term, BNode) or not isinstance(term, URIRef):
            return None
        iri = canonical_iri(str(term))
        parents.setdefault(iri, set())
        return iri

    for type_ in types:
        for subject in graph.subjects(_RDF.type, type_):
            node(subject)
    for s, o in graph.subject_objects(sub):
        child, parent = node(s), node(o)
        if child is not None and parent is not None:
            parents[child].add(parent)
    for s, o in graph.subject_objects(equivalent):
        a, b = node(s), node(o)
        if a is not None and b is not None:
            parents[a].add(b)
            parents[b].add(a)

    result: dict[str, frozenset[str]] = {}
    for start in parents:
        seen = {start}
        stack = [start]
        while stack:
            for parent in parents[stack.pop()]:
                if parent not in seen:
                    seen.add(parent)
                    stack.append(parent)
        result[start] = frozenset(seen)
    return result
