"""Tests of learners.taxonomy on the project TBox (ontology/knowrob.ttl).

Path lengths counted by hand from knowrob.ttl's rdfs:subClassOf triples:

* Spoon -> Cutlery <- Fork: 2.
* Spoon -> Cutlery -> SilverwareItem -> Tableware <- Bowl: 4 (Bowl is directly a Tableware;
  the way over Artifact would be 4 + 2 = 6).
* Spoon -> Cutlery -> SilverwareItem -> Tableware <- DrinkingVessel <- Cup: 5.
* Cup -> DrinkingVessel -> Container <- Bowl: 3 (and 3 over Tableware too).
* SpoonSoup -> Spoon -> Cutlery <- Fork <- ForkDinner: 4.
* Island is owl:equivalentClass KitchenIsland: 0.
"""
from __future__ import annotations

import pytest

from kb.errors import UnknownName
from learners.errors import UnrelatedType
from learners.taxonomy import (
    Taxonomy,
    default_taxonomy,
    path_length,
    similarity,
    similarity_weights,
)
from ontology import KNOWROB


@pytest.mark.parametrize(
    ("a", "b", "d"),
    [("spoon", "fork", 2), ("spoon", "bowl", 4), ("spoon", "cup", 5), ("cup", "bowl", 3),
     ("spoon", "spoon", 0), ("SpoonSoup", "ForkDinner", 4), ("Island", "KitchenIsland", 0)],
)
def test_path_lengths_counted_in_knowrob_ttl(a: str, b: str, d: int) -> None:
    assert path_length(a, b) == d
    assert path_length(b, a) == d
    assert similarity(a, b) == pytest.approx(1.0 / (1.0 + d))


def test_classes_without_a_common_superclass_have_similarity_zero() -> None:
    # TimePoint sits under TemporalThing, Spoon under SpatialThing: two roots.
    assert path_length("spoon", "TimePoint") is None
    assert similarity("spoon", "TimePoint") == 0.0


def test_spoon_weights_over_fork_cup_bowl() -> None:
    # Similarities 1/3, 1/6, 1/5 -> 10/30, 5/30, 6/30, normalised over 21/30.
    w = similarity_weights("spoon", ["fork", "cup", "bowl"])
    assert w == pytest.approx({"fork": 10 / 21, "cup": 5 / 21, "bowl": 6 / 21})
    assert sum(w.values()) == pytest.approx(1.0)
    assert max(w, key=w.__getitem__) == "fork"


def test_weights_drop_unrelated_types_and_fail_when_none_is_related() -> None:
    assert similarity_weights("spoon", ["fork", "timepoint"]) == {"fork": 1.0}
    with pytest.raises(UnrelatedType, match="got 'spoon'"):
        similarity_weights("spoon", ["timepoint"])


def test_resolve_accepts_bare_prefixed_and_full_names() -> None:
    t = default_taxonomy()
    assert t.resolve("spoon") == KNOWROB + "Spoon"
    assert t.resolve("Spoon") == KNOWROB + "Spoon"
    assert t.resolve("knowrob:Spoon") == KNOWROB + "Spoon"
    assert t.resolve("knowrob_sim:Spoon") == KNOWROB + "Spoon"
    assert t.resolve(KNOWROB + "WineGlass") == KNOWROB + "WineGlass"
    assert t.short("wine_glass") == "knowrob:WineGlass"
    with pytest.raises(UnknownName, match="'teapot'"):
        t.resolve("teapot")


def test_a_custom_graph_prefers_the_shortest_of_several_parents() -> None:
    from rdflib import Graph

    g = Graph().parse(data="""
        @prefix : <http://knowrob.org/kb/knowrob.owl#> .
        @prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
        :B rdfs:subClassOf :A . :C rdfs:subClassOf :B . :D rdfs:subClassOf :C, :A . :E rdfs:subClassOf :A .
    """, format="turtle")
    t = Taxonomy(g)
    assert t.ancestors("D") == {KNOWROB + "D": 0, KNOWROB + "C": 1, KNOWROB + "A": 1, KNOWROB + "B": 2}
    assert t.path_length("D", "E") == 2
