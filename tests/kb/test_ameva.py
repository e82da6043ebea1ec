"""The real 2021 (knowrob_ameva) episode and its semantic map, read, stored and queried.

Expected values are counted or worked out by hand from the files in
tests/data/robcog-ameva (see its README), never taken from the readers.
"""
from __future__ import annotations

from typing import Iterator

import pytest
from rdflib import OWL, RDF, URIRef

from kb.memory import Memory
from kb.readers import discover, read_episode, read_event_log, read_semantic_map
from kb.readers.semantic_map import map_object_poses
from kb.settings import Settings
from tests.conftest import DATA

AMEVA = DATA / "robcog-ameva"
EPISODE = "1d08d2a80-b711-11eb-aa6a-eba4eb72d71d"
EVENTS = AMEVA / f"{EPISODE}_ED.owl"
MAP = AMEVA / "utJDwYBP8CA_SM.owl"
KR = "http://knowrob.org/kb/knowrob.owl#"
LOG = "http://knowrob.org/kb/ameva_log.owl#"

# IAIDrawerW60H29 individual zVBHGrf9n0qEVqc8aDbF-w; its knowrob:pose NIWdNtzbU0qR2sAeMyjGOg
# (utJDwYBP8CA_SM.owl lines 4672-4675) gives translation "148.878143 264.864197 50.812706" and
# quaternion "0.000000 0.000000 1.000000 -0.000000", in the order x y z w (the identity poses
# of the file read "0 0 0 1"). Unreal to map: (x, -y, z) / 100 and (-qx, qy, -qz, qw).
DRAWER = "zVBHGrf9n0qEVqc8aDbF-w"
DRAWER_POSE = [1.48878143, -2.64864197, 0.50812706, -0.0, 0.0, -1.0, -0.0]


def test_the_episode_has_50_events_25_touching_25_supported_by() -> None:
    # Counted with  grep -o 'rdf:type rdf:resource="&knowrob;[A-Za-z]*"' <file> | sort | uniq -c :
    # 25 TouchingSituation, 25 SupportedBySituation, 5 Timepoint, 1 AmevaExperiment;
    # grep -c '<knowrob:subAction ' gives 50 and grep -c '<knowrob:inEpisode ' gives 50.
    log = read_event_log(EVENTS)
    assert (log.episode_id, log.generation, len(log.events)) == (EPISODE, "2021", 50)
    types = [str(t) for e in log.events for t in log.graph.objects(URIRef(e), RDF.type) if t != OWL.NamedIndividual]
    assert sorted(set(types)) == [KR + "SupportedBySituation", KR + "TouchingSituation"]
    assert types.count(KR + "TouchingSituation") == 25 and types.count(KR + "SupportedBySituation") == 25


def test_the_map_has_17_objects_each_a_pose_at_time_zero() -> None:
    # grep -c 'rdf:resource="&knowrob;Pose"' utJDwYBP8CA_SM.owl gives 17, as does
    # grep -c '<knowrob:pose ' (one per object) and grep -c '<knowrob:describedInMap '.
    smap = read_semantic_map(MAP)
    assert smap.map_iri == LOG + "utJDwYBP8CA" and smap.convention == "unreal"
    assert len(smap.objects) == 17 and smap.objects[DRAWER] == KR + "IAIDrawerW60H29"
    poses = smap.initial_poses
    assert len(poses.tracks) == 17 and len(poses) == 17 and set(poses.times.tolist()) == {0.0}
    assert poses.pose_at(DRAWER, 0.0) == pytest.approx(DRAWER_POSE, abs=1e-6)
    assert map_object_poses(smap.graph, str(MAP))[LOG + DRAWER][0] == LOG + "utJDwYBP8CA"


def test_map_values_are_centimetres() -> None:
    smap = read_semantic_map(MAP)
    # The class IAIDrawerW60H29 restricts depth 51.091423, width 59.491394, height 28.505981 (cm):
    # 60 cm wide and 29 cm high as its name says, so the map is in centimetres and x-y-z ordered.
    assert smap.dimensions[DRAWER] == pytest.approx((0.51091423, 0.59491394, 0.28505981), abs=1e-9)
    # A Cup (class restrictions 12.657532 x 9.638947 x 9.073944 cm) and a dinner plate.
    assert smap.dimensions["2Spo7VY_TUqrog7CO9eaYg"] == pytest.approx((0.12657532, 0.09638947, 0.09073944), abs=1e-9)
    assert smap.dimensions["03lxEFtTP0iJeD7iH3sGkA"] == pytest.approx((0.23625793, 0.23625793, 0.02781433), abs=1e-9)
    # Every object stands between the floor and 1 m; the cups (z 62.815399 cm) sit 2.2 cm above
    # the upper rack's origin (z 60.610748 cm), within the rack's 14.9 cm height.
    z = smap.initial_poses.poses[:, 2]
    assert z.min() > 0.2 and z.max() < 1.0
    cup = smap.initial_poses.pose_at("2Spo7VY_TUqrog7CO9eaYg", 0.0)
    rack = smap.initial_poses.pose_at("61nqVeqryECsFlyF5fjcBQ", 0.0)
    assert cup is not None and rack is not None
    assert cup[2] - rack[2] == pytest.approx(0.02204651, abs=1e-6)


def test_the_episode_reads_with_its_map_as_unreal() -> None:
    (source,) = discover([AMEVA])
    assert source.map_file == MAP
    ep = read_episode(source)
    assert (ep.id, ep.generation, ep.convention) == (EPISODE, "2021", "unreal")
    assert len(ep.poses.tracks) == 17
    assert ep.poses.pose_at(DRAWER, 0.0) == pytest.approx(DRAWER_POSE, abs=1e-6)


@pytest.fixture(scope="module")
def ameva_engine(tmp_path_factory: pytest.TempPathFactory) -> Iterator[object]:
    from queries.engine import Engine

    m = Memory(Settings(data_dir=tmp_path_factory.mktemp("ameva") / "kb-data", _env_file=None))
    (info,) = [m.ingest(read_episode(src)) for src in discover([AMEVA])]
    assert (info.convention, info.tracks) == ("unreal", 17)
    e = Engine(m)
    yield e
    e.close()


@pytest.mark.prolog
def test_actor_pose_through_the_engine(ameva_engine) -> None:
    [row] = ameva_engine.query(f"actor_pose('{EPISODE}', '{LOG}{DRAWER}', 0, P)")
    assert row["P"] == pytest.approx(DRAWER_POSE, abs=1e-6)
    assert ameva_engine.query(f"actor_pose('{EPISODE}', '{LOG}{DRAWER}', 12.5, P)") == [row]
    rows = ameva_engine.query(f"occurs('{EPISODE}', E, S, End)")
    assert len(rows) == 50

