"""Path similarity of object classes over the TBox's ``rdfs:subClassOf`` hierarchy.

The models answer for an object type never seen in training by mixing the answers for the
seen types, each weighted by how close it is to the asked type in the class hierarchy.

Measure: ``similarity(a, b) = 1 / (1 + d)``, where ``d`` is the length of the shortest path
from ``a`` up to a common superclass and down to ``b`` (counted in ``rdfs:subClassOf`` edges;
``owl:equivalentClass`` edges count 0). Classes with no common superclass have similarity 0.
This is WordNet's path similarity. It is chosen over Wu-Palmer because Wu-Palmer needs each
class's depth below a single root, which the TBox does not give: it has several roots, and
multiple inheritance gives one class several depths (``knowrob:Bowl`` sits 4 levels below
``knowrob:SpatialThing`` through ``Tableware`` and 5 through ``Basin``). The path needs neither,
and it separates siblings from cousins more sharply: for spoon, fork (a sibling under
``Cutlery``, d = 2) scores 1/3 against bowl's 1/5 and cup's 1/6, where Wu-Palmer would give
0.86, 0.67 and 0.62.

:func:`similarity_weights` normalises the similarities to the seen types to sum 1.
"""
from __future__ import annotations

import heapq
from collections.abc import Iterable
from functools import lru_cache

from rdflib import Graph, URIRef
from rdflib.namespace import OWL, RDF, RDFS

from kb.errors import UnknownName
from learners.errors import UnrelatedType
from ontology import canonical_iri, load_tbox, local_name, short_name
from ontology.namespaces import PREFIXES

__all__ = ["Taxonomy", "default_taxonomy", "path_length", "similarity", "similarity_weights"]


class Taxonomy:
    """The subclass hierarchy of a TBox, with path lengths between classes.

    Parameters
    ----------
    graph : rdflib.Graph, optional
        The TBox; defaults to the project's ``ontology/knowrob.ttl``.
    """

    def __init__(self, graph: Graph | None = None) -> None:
        g = load_tbox() if graph is None else graph
        # Edges upward: child -> {parent: cost}; equivalences cost 0 in both directions.
        self._up: dict[str, dict[str, int]] = {}
        for type_ in (OWL.Class, RDFS.Class):
            for s in g.subjects(RDF.type, type_):
                if isinstance(s, URIRef):
                    self._up.setdefault(canonical_iri(str(s)), {})
        for s, o in g.subject_objects(RDFS.subClassOf):
            if isinstance(s, URIRef) and isinstance(o, URIRef):
                self._edge(canonical_iri(str(s)), canonical_iri(str(o)), 1)
        for s, o in g.subject_objects(OWL.equivalentClass):
            if isinstance(s, URIRef) and isinstance(o, URIRef):
                a, b = canonical_iri(str(s)), canonical_iri(str(o))
                self._edge(a, b, 0)
                self._edge(b, a, 0)
        self._by_name: dict[str, list[str]] = {}
        for iri in sorted(self._up):
            self._by_name.setdefault(_fold(local_name(iri)), []).append(iri)

    def _edge(self, child: str, parent: str, cost: int) -> None:
        self._up.setdefault(child, {})
        self._up.setdefault(parent, {})
        old = self._up[child].get(parent)
        self._up[child][parent] = cost if old is None else min(old, cost)

    def resolve(self, name: str) -> str:
        """The canonical class IRI of a type name.

        ``name`` is a full IRI, a ``prefix:Local`` name, or a bare name matched against the
        classes' local names ignoring case and underscores (``"spoon"``, ``"Spoon"``,
        ``"wine_glass"``); a bare name matching several namespaces prefers ``knowrob:``.

        Raises
        ------
        UnknownName
            If no class of the hierarchy has that name.
        """
        if name.startswith(("http://", "https://")):
            iri = canonical_iri(name)
        elif ":" in name and name.partition(":")[0] in PREFIXES:
            prefix, _, local = name.partition(":")
            iri = canonical_iri(PREFIXES[prefix] + local)
        else:
            candidates = self._by_name.get(_fold(name), [])
            iri = next((c for c in candidates if c.startswith(PREFIXES["knowrob"])),
                       candidates[0] if candidates else "")
        if iri not in self._up:
            raise UnknownName(name)
        return iri

    def ancestors(self, name: str) -> dict[str, int]:
        """Every superclass of a class (itself included) with its distance in subclass edges."""
        start = self.resolve(name)
        dist = {start: 0}
        queue = [(0, start)]
        while queue:
            d, node = heapq.heappop(queue)
            if d > dist[node]:
                continue
            for parent, cost in self._up[node].items():
                if d + cost < dist.get(parent, d + cost + 1):
                    dist[parent] = d + cost
                    heapq.heappush(queue, (d + cost, parent))
        return dist

    def path_length(self, a: str, b: str) -> int | None:
        """Edges on the shortest path from ``a`` up to a common superclass and down to ``b``.

        Returns None when the two classes share no superclass.
        """
        up_a, up_b = self.ancestors(a), self.ancestors(b)
        common = up_a.keys() & up_b.keys()
        return min((up_a[c] + up_b[c] for c in common), default=None)

    def similarity(self, a: str, b: str) -> float:
        """``1 / (1 + path_length(a, b))``, in ``(0, 1]``, or 0 for classes with no common superclass."""
        d = self.path_length(a, b)
        return 0.0 if d is None else 1.0 / (1.0 + d)

    def similarity_weights(self, target: str, seen_types: Iterable[str]) -> dict[str, float]:
        """Weights of the seen types for answering about ``target``: similarities normalised to sum 1.

        Parameters
        ----------
        target : the asked type name (``"spoon"``)
        seen_types : the type names the models were trained on (``["fork", "cup", "bowl"]``)

        Returns
        -------
        dict, seen type name (as given) -> weight; types with similarity 0 are left out.

        Raises
        ------
        UnrelatedType
            If no seen type shares a superclass with ``target``.
        UnknownName
            If a name resolves to no class.
        """
        seen = list(dict.fromkeys(seen_types))
        raw = {t: self.similarity(target, t) for t in seen}
        total = sum(raw.values())
        if total <= 0.0:
            raise UnrelatedType(target, seen)
        return {t: s / total for t, s in raw.items() if s > 0.0}

    def __repr__(self) -> str:
        return f"Taxonomy({len(self._up)} classes)"

    def short(self, name: str) -> str:
        """The ``prefix:Local`` name of a type name's class (``"spoon"`` -> ``"knowrob:Spoon"``)."""
        return short_name(self.resolve(name))


def _fold(name: str) -> str:
    return name.replace("_", "").replace("-", "").lower()


@lru_cache(maxsize=1)
def default_taxonomy() -> Taxonomy:
    """The taxonomy of the project TBox, built once per process."""
    return Taxonomy()


def path_length(a: str, b: str) -> int | None:
    """:meth:`Taxonomy.path_length` on the project TBox."""
    return default_taxonomy().path_length(a, b)


def similarity(a: str, b: str) -> float:
    """:meth:`Taxonomy.similarity` on the project TBox."""
    return default_taxonomy().similarity(a, b)


def similarity_weights(target: str, seen_types: Iterable[str]) -> dict[str, float]:
    """:meth:`Taxonomy.similarity_weights` on the project TBox."""
    return default_taxonomy().similarity_weights(target, seen_types)
