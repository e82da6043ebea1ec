"""Tests of the KnowRob TBox, its closures, the namespaces and the alias rule."""

from __future__ import annotations

import logging
import re
import warnings
from pathlib import Path

import pytest
from rdflib import Graph, URIRef
from rdflib.namespace import OWL as O
from rdflib.namespace import RDF as R
from rdflib.namespace import RDFS as RS

import ontology
from ontology import (
    ALIAS_NAMESPACES,
    KNOWROB,
    KNOWROB_SIM,
    KNOWROB_U,
    LOG,
    PREFIXES,
    TBOX_PATH,
    U_MAP,
    canonical_iri,
    class_closure,
    expand_name,
    load_tbox,
    local_name,
    property_closure,
    short_name,
)

K = KNOWROB
LOG_DATA = Path(__file__).resolve().parents[1] / "data"


@pytest.fixture(scope="module")
def classes() -> dict[str, frozenset[str]]:
    """The class closure of the project TBox."""
    return class_closure(load_tbox())


@pytest.fixture(scope="module")
def properties() -> dict[str, frozenset[str]]:
    """The property closure of the project TBox."""
    return property_closure(load_tbox())


def is_sub(closure: dict[str, frozenset[str]], sub: str, sup: str) -> bool:
    """Tell whether knowrob:``sub`` is below knowrob:``sup`` in ``closure``."""
    return K + sup in closure[K + sub]


# --- the Turtle file -------------------------------------------------------------------


def test_tbox_file_lives_in_the_package() -> None:
    assert TBOX_PATH == Path(ontology.__file__).resolve().with_name("knowrob.ttl")
    assert TBOX_PATH.is_file()


def test_ttl_parses_without_warnings_or_log_messages(caplog: pytest.LogCaptureFixture) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with caplog.at_level(logging.DEBUG, logger="rdflib"):
            graph = Graph().parse(TBOX_PATH, format="turtle")
    assert [r for r in caplog.records if r.levelno >= logging.WARNING] == []
    assert len(graph) > 900


def test_every_class_and_property_has_a_label() -> None:
    graph = load_tbox()
    terms = set(graph.subjects(R.type, O.Class))
    terms |= set(graph.subjects(R.type, O.ObjectProperty))
    terms |= set(graph.subjects(R.type, O.DatatypeProperty))
    assert len(terms) > 250
    unlabelled = sorted(str(t) for t in terms if graph.value(t, RS.label) is None)
    assert unlabelled == []


def test_every_superclass_and_equivalent_is_declared() -> None:
    graph = load_tbox()
    declared = set(graph.subjects(R.type, O.Class))
    used = set(graph.objects(None, RS.subClassOf)) | set(graph.objects(None, O.equivalentClass))
    assert sorted(str(c) for c in used - declared) == []


def test_key_classes_have_comments() -> None:
    graph = load_tbox()
    for name in ("Bowl", "TouchingSituation", "GraspingSomething", "Transporting",
                 "HorizontalSupportingSurface", "CharacterCamera", "IslandArea"):
        assert graph.value(URIRef(K + name), RS.comment) is not None, name


def test_load_tbox_returns_independent_copies() -> None:
    first = load_tbox()
    first.remove((None, None, None))
    assert len(first) == 0
    second = load_tbox()
    assert len(second) > 900
    assert second.namespace_manager.store.namespace("knowrob") == URIRef(K)


def test_in_contact_is_symmetric_without_domain() -> None:
    graph = load_tbox()
    in_contact = URIRef(K + "inContact")
    assert (in_contact, R.type, O.SymmetricProperty) in graph
    assert graph.value(in_contact, RS.domain) is None


def test_literal_valued_properties_are_datatype_properties() -> None:
    graph = load_tbox()
    for name in ("experiment", "experimentName", "taskContext", "taskSuccess",
                 "depthOfObject", "widthOfObject", "heightOfObject", "pathToCadModel",
                 "quaternion", "translation", "graspType"):
        assert (URIRef(K + name), R.type, O.DatatypeProperty) in graph, name
    for name in ("objectActedOn", "performedBy", "startTime", "endTime", "subAction",
                 "inEpisode", "describedInMap", "eventOccursAt", "isSupported", "isSupporting"):
        assert (URIRef(K + name), R.type, O.ObjectProperty) in graph, name


# --- class closure ---------------------------------------------------------------------


@pytest.mark.parametrize(
    ("sub", "sup"),
    [
        ("Bowl", "Container"),
        ("Bowl", "Basin"),
        ("Bowl", "Tableware"),
        ("Bowl", "Artifact"),
        ("Bowl", "HumanScaleObject"),
        ("Bowl", "SpatialThing"),
        ("BowlLarge", "Container"),
        ("Cup", "Container"),
        ("Mug", "Tableware"),
        ("GlassRedwine", "Glass"),
        ("PlateClassic", "Tableware"),
        ("Spoon", "Cutlery"),
        ("Fork", "Cutlery"),
        ("Knife", "Cutlery"),
        ("TableKnife", "Cutlery"),
        ("KnifeTable", "TableKnife"),
        ("SpoonSoup", "SilverwareItem"),
        ("Cutlery", "Tableware"),
        ("Bottle", "Container"),
        ("Pan", "Container"),
        ("Skillet", "Pan"),
        ("Carafe", "Container"),
        ("Screwdriver", "HandTool"),
        ("Hammer", "Artifact"),
        ("Wrench", "HandTool"),
        ("Scissors", "HandTool"),
        ("Telephone", "Device"),
        ("Valve", "Device"),
        ("Lamp", "Device"),
        ("Muesli", "FoodOrDrink"),
        ("Milk", "FoodOrDrink"),
        ("BaerenMarkeFrischeAlpenmilch", "Milk"),
        ("KoellnMuesliCranberry", "Cereal"),
        ("Bacon", "FoodOrDrink"),
        ("DiningTable", "Table"),
        ("DiningTable", "HorizontalSupportingSurface"),
        ("DiningTable", "FurniturePiece"),
        ("Island", "KitchenIsland"),
        ("Island", "IslandArea"),
        ("KitchenIsland", "IslandArea"),
        ("IslandArea", "HorizontalSupportingSurface"),
        ("SinkCounter", "CounterTop"),
        ("SinkArea", "CounterTop"),
        ("Countertop", "CounterTop"),
        ("Refrigerator", "FurniturePiece"),
        ("Fridge", "FurniturePiece"),
        ("Oven", "FurniturePiece"),
        ("Drawer", "FurniturePiece"),
        ("IslandDrawerTopLeft", "Drawer"),
        ("Cupboard", "Cabinet"),
        ("FridgeDoor", "Door"),
        ("LeftHand", "Hand"),
        ("RightHand", "BodyPart"),
        ("CharacterCamera", "Camera"),
        ("CharacterCamera", "Head"),
        ("PR2", "Robot"),
        ("Boxy", "Agent"),
        ("Human", "Agent"),
        ("SimulationEvent", "Event"),
        ("TouchingSituation", "SimulationEvent"),
        ("TouchingSituation", "StaticSituation"),
        ("TouchingSituation", "Situation"),
        ("TouchingSituation", "Event"),
        ("GraspingSomething", "HoldingWithOneHand"),
        ("GraspingSomething", "HoldingWithHand"),
        ("GraspingSomething", "HoldingAnObject"),
        ("GraspingSomething", "ActionOnObject"),
        ("GraspingSomething", "Action"),
        ("GraspingSomething", "SimulationEvent"),
        ("GraspingSomething", "Event"),
        ("PickUpSituation", "SimulationEvent"),
        ("SupportedBySituation", "SimulationEvent"),
        ("FurnitureStateHalfOpened", "FurnitureState"),
        ("FurnitureStateClosed", "SimulationEvent"),
        ("HandManipulation", "SimulationEvent"),
        ("UnrealExperiment", "Episode"),
        ("AmevaExperiment", "Experiment"),
        ("RobotExperiment", "Episode"),
        ("PlateClassic28", "Plate"),
        ("BaerenMarkeFrischeAlpenmilch18", "Milk"),
        ("Transporting", "RobotAction"),
        ("Fetching", "Action"),
        ("LookingAt", "Event"),
    ],
)
def test_subclass_holds(classes: dict[str, frozenset[str]], sub: str, sup: str) -> None:
    assert is_sub(classes, sub, sup)


@pytest.mark.parametrize(
    ("sub", "sup"),
    [
        ("Container", "Bowl"),
        ("Bowl", "Event"),
        ("Spoon", "Container"),
        ("TouchingSituation", "Action"),
        ("UnrealExperiment", "Event"),
        ("IslandArea", "KitchenIsland"),
        ("DiningTable", "IslandArea"),
        ("SemanticMapPerception", "RobotAction"),
        ("Plate", "Container"),
    ],
)
def test_subclass_does_not_hold(classes: dict[str, frozenset[str]], sub: str, sup: str) -> None:
    assert not is_sub(classes, sub, sup)


def test_closure_of_touching_situation_is_exact(classes: dict[str, frozenset[str]]) -> None:
    assert classes[K + "TouchingSituation"] == frozenset(
        K + n for n in ("TouchingSituation", "StaticSituation", "Situation",
                        "SimulationEvent", "Event", "TemporalThing")
    )


def test_closure_of_grasping_is_exact(classes: dict[str, frozenset[str]]) -> None:
    assert classes[K + "GraspingSomething"] == frozenset(
        K + n for n in ("GraspingSomething", "HoldingWithOneHand", "HoldingWithHand",
                        "HoldingAnObject", "ActionOnObject", "Action", "SimulationEvent",
                        "Event", "TemporalThing")
    )


def test_closure_is_reflexive_over_canonical_iris(classes: dict[str, frozenset[str]]) -> None:
    assert all(iri in supers for iri, supers in classes.items())
    assert all(canonical_iri(iri) == iri for iri in classes)
    assert KNOWROB_U + "TouchingSituation" not in classes
    assert K + "Timepoint" not in classes
    assert classes[K + "TimePoint"] == frozenset({K + "TimePoint", K + "TemporalThing"})


def test_equivalent_classes_share_superclasses(classes: dict[str, frozenset[str]]) -> None:
    assert classes[K + "Island"] == classes[K + "KitchenIsland"]
    assert classes[K + "Refrigerator"] == classes[K + "Fridge"]
    assert K + "Countertop" in classes[K + "CounterTop"]


def test_closure_defaults_to_the_project_tbox(classes: dict[str, frozenset[str]]) -> None:
    assert class_closure() == classes


def test_closure_of_a_small_graph() -> None:
    graph = Graph().parse(
        data=f"""
        @prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
        @prefix owl: <http://www.w3.org/2002/07/owl#> .
        <{KNOWROB_SIM}A> rdfs:subClassOf <{K}B> .
        <{K}B> owl:equivalentClass <{K}C> .
        <{K}C> rdfs:subClassOf [ a owl:Restriction ] .
        <{K}D> a owl:Class .
        """,
        format="turtle",
    )
    assert class_closure(graph) == {
        K + "A": frozenset({K + "A", K + "B", K + "C"}),
        K + "B": frozenset({K + "B", K + "C"}),
        K + "C": frozenset({K + "B", K + "C"}),
        K + "D": frozenset({K + "D"}),
    }


# --- property closure ------------------------------------------------------------------


def test_property_closure(properties: dict[str, frozenset[str]]) -> None:
    assert properties[K + "inContact"] == frozenset({K + "inContact", K + "eventParticipant"})
    assert K + "eventParticipant" in properties[K + "objectActedOn"]
    assert properties[K + "startTime"] == frozenset({K + "startTime"})
    assert properties[K + "dynamicEntity"] == frozenset({K + "dynamicEntity"})
    assert KNOWROB_U + "inContact" not in properties
    assert all(iri in supers for iri, supers in properties.items())


def test_logger_property_spellings_are_declared_equivalent() -> None:
    graph = load_tbox()
    for ns in (KNOWROB_SIM, KNOWROB_U):
        assert (URIRef(ns + "inContact"), O.equivalentProperty, URIRef(K + "inContact")) in graph
    for name in ("pathToSkeletalMesh", "dynamicEntity"):
        assert (URIRef(KNOWROB_U + name), O.equivalentProperty, URIRef(K + name)) in graph


def test_logger_class_spellings_are_declared_equivalent() -> None:
    graph = load_tbox()
    pairs = [(KNOWROB_SIM, "TouchingSituation"), (KNOWROB_U, "TouchingSituation"),
             (KNOWROB_SIM, "KitchenEpisode"), (KNOWROB_SIM, "ParticleTranslation"),
             (KNOWROB_U, "HandManipulation"), (KNOWROB_U, "FurnitureStateClosed"),
             (KNOWROB_U, "FurnitureStateOpened"), (KNOWROB_U, "FurnitureStateHalfClosed"),
             (KNOWROB_U, "FurnitureStateHalfOpened"), (KNOWROB_U, "KitchenEpisode")]
    for ns, name in pairs:
        assert (URIRef(ns + name), O.equivalentClass, URIRef(K + name)) in graph, name
    assert (URIRef(K + "Timepoint"), O.equivalentClass, URIRef(K + "TimePoint")) in graph


# --- aliases ---------------------------------------------------------------------------


def test_canonical_iri_merges_the_three_spellings() -> None:
    spellings = [ns + "TouchingSituation" for ns in (KNOWROB_SIM, KNOWROB_U, KNOWROB)]
    assert {canonical_iri(s) for s in spellings} == {K + "TouchingSituation"}
    assert canonical_iri(KNOWROB_U + "inContact") == K + "inContact"


def test_canonical_iri_maps_timepoint_spelling() -> None:
    assert canonical_iri(K + "Timepoint") == K + "TimePoint"
    assert canonical_iri(KNOWROB_U + "Timepoint") == K + "TimePoint"
    assert canonical_iri(K + "TimePoint") == K + "TimePoint"


def test_canonical_iri_leaves_other_iris_alone() -> None:
    for iri in (LOG + "timepoint_10.316236", LOG + "Bowl_X3dA", U_MAP + "Transformation_1",
                K + "Bowl", "http://example.org/x#Timepoint", "not an iri"):
        assert canonical_iri(iri) == iri
    assert ALIAS_NAMESPACES == (KNOWROB_SIM, KNOWROB_U)


# --- namespaces ------------------------------------------------------------------------


def test_prefixes_are_unquoted_prolog_atoms() -> None:
    assert sorted(PREFIXES) == sorted(["knowrob", "knowrob_sim", "knowrob_u", "log", "u_map",
                                       "ameva_log", "robot_log", "rdf", "rdfs", "owl", "xsd"])
    assert all(re.fullmatch(r"[a-z][A-Za-z0-9_]*", p) for p in PREFIXES)
    assert PREFIXES["log"] == "http://knowrob.org/kb/unreal_log.owl#"
    assert PREFIXES["robot_log"] == "http://knowrob.org/kb/robot_log.owl#"


def test_short_name() -> None:
    assert short_name(K + "Bowl") == "knowrob:Bowl"
    assert short_name(KNOWROB_SIM + "inContact") == "knowrob_sim:inContact"
    assert short_name(LOG + "timepoint_0.5") == "log:timepoint_0.5"
    assert short_name(str(R.type)) == "rdf:type"
    assert short_name("http://example.org/x#Y") == "http://example.org/x#Y"
    assert short_name(K) == K


def test_short_name_tries_longer_namespaces_first() -> None:
    from ontology import namespaces

    lengths = [len(ns) for ns, _ in namespaces._BY_LENGTH]
    assert lengths == sorted(lengths, reverse=True)
    assert {prefix for _, prefix in namespaces._BY_LENGTH} == set(PREFIXES)


@pytest.mark.parametrize("iri", [K + "Bowl", KNOWROB_U + "dynamicEntity", U_MAP + "Sink_1",
                                 str(O.Class), "http://www.w3.org/2001/XMLSchema#double"])
def test_short_and_expand_round_trip(iri: str) -> None:
    assert expand_name(short_name(iri)) == iri


def test_expand_name() -> None:
    assert expand_name("knowrob:Bowl") == "http://knowrob.org/kb/knowrob.owl#Bowl"
    assert expand_name("u_map:Sink_1") == U_MAP + "Sink_1"


def test_expand_name_rejects_unknown_prefix() -> None:
    with pytest.raises(ValueError, match=r"got 'dul' in 'dul:Event'"):
        expand_name("dul:Event")


def test_expand_name_rejects_missing_prefix() -> None:
    with pytest.raises(ValueError, match=r"prefix:Local, got 'Bowl'"):
        expand_name("Bowl")


def test_local_name() -> None:
    assert local_name(K + "Bowl") == "Bowl"
    assert local_name("http://knowrob.org/kb/unreal_log.owl#timepoint_10.3") == "timepoint_10.3"
    assert local_name("package://robcog/Bowl.dae") == "Bowl.dae"
    assert local_name("Bowl") == "Bowl"


# --- coverage of the real logs ---------------------------------------------------------


def test_every_knowrob_term_in_the_real_logs_is_known(classes: dict[str, frozenset[str]],
                                                      properties: dict[str, frozenset[str]]) -> None:
    files = sorted(LOG_DATA.glob("robcog-*/*.owl"))
    if not files:
        pytest.skip(f"no real logs under {LOG_DATA}")
    known = set(classes) | set(properties)
    unknown: set[str] = set()
    for path in files:
        graph = Graph().parse(path, format="xml")
        for s, p, o in graph:
            terms = [p] + ([o] if p == R.type else [])
            for term in terms:
                iri = canonical_iri(str(term))
                if iri.startswith(K) and iri not in known:
                    unknown.add(short_name(iri))
    assert sorted(unknown) == []


def test_readme_example_runs() -> None:
    readme = (Path(ontology.__file__).with_name("README.md")).read_text(encoding="utf-8")
    block = re.search(r"```python\n(.*?)```", readme, re.S)
    assert block is not None
    exec(compile(block.group(1), "ontology/README.md", "exec"), {})
