"""A simulated demonstration written as a USemLog episode and read back by the project's readers."""
from __future__ import annotations

import io

import numpy as np
import pytest
from PIL import Image
from rdflib import RDF, URIRef

from kb.readers import discover, read_episode
from sim.robot.grasplab.demos import demonstrate, write_episode
from sim.robot.grasplab.hand import load_hand
from sim.vr.vrlog import make_id

pytestmark = pytest.mark.sim

KR = "http://knowrob.org/kb/knowrob.owl#"


@pytest.fixture(scope="module")
def episode(tmp_path_factory):
    demo = demonstrate("telephone", 0.5, seed=3, tag="DemoTest")
    root = write_episode(demo, tmp_path_factory.mktemp("demo"))
    [src] = discover([root])
    return demo, read_episode(src)


def test_the_operator_lifted_the_handset(episode) -> None:
    demo, _ = episode
    assert demo.lifted > 0.10


def test_the_hand_is_a_skeletal_actor_with_the_palm_and_16_finger_bones(episode) -> None:
    _, ep = episode
    hand, obj = f"Hand_{make_id('DemoTest', 'hand')}", f"Telephone_{make_id('DemoTest', 'object')}"
    bones = sorted(t.split("/", 1)[1] for t in ep.poses.tracks if t.startswith(hand + "/"))
    assert bones == sorted(["palm", *load_hand().links])
    assert {hand, obj} <= set(ep.poses.tracks)


def test_the_events_are_the_grasp_then_the_lift_of_the_object(episode) -> None:
    demo, ep = episode
    g = ep.graph
    obj = URIRef(f"http://knowrob.org/kb/unreal_log.owl#Telephone_{make_id('DemoTest', 'object')}")
    kinds = {str(t).split("#")[1] for ev in g.subjects(URIRef(KR + "objectActedOn"), obj) for t in g.objects(ev, RDF.type)}
    # The semantic map's perception of the object at t = 0 also acts on it.
    assert kinds - {"NamedIndividual"} == {"GraspingSomething", "PickUpSituation", "SemanticMapPerception"}
    assert (obj, RDF.type, URIRef(KR + "Telephone")) in g
    assert demo.close_start < demo.close_end < demo.lift_end


def test_the_cloud_and_the_three_crops_are_stored_with_the_episode(episode) -> None:
    demo, ep = episode
    name = f"Telephone_{make_id('DemoTest', 'object')}"
    cloud = ep.clouds[name]
    np.testing.assert_allclose(cloud, demo.points, atol=1e-6)
    # The handset (195 x 55 x 45 mm) stands at (0.50, 0.00) on the table (z = 0): its cloud is there.
    assert np.all(np.abs(cloud[:, :2].mean(axis=0) - [0.5, 0.0]) < 0.03)
    assert cloud[:, 2].min() > -0.005 and cloud[:, 2].max() < 0.05
    assert sorted(ep.images) == [f"{name}_{k}" for k in range(3)]
    assert Image.open(io.BytesIO(ep.images[f"{name}_0"])).size == (64, 64)


def test_the_squeeze_depth_goes_from_the_demonstration_through_the_memory_into_the_plan(episode, tmp_path) -> None:
    from kb.memory import Memory
    from kb.settings import Settings
    from learners.shape_grasp import GraspPlanner

    telephone, _ = episode
    scissors = demonstrate("scissors", 0.0, seed=4, tag="SqueezeTest")
    mem = Memory(Settings(data_dir=tmp_path / "data", _env_file=None))
    for demo in (telephone, scissors):
        [src] = discover([write_episode(demo, tmp_path / "logs")])
        mem.ingest(read_episode(src))
    planner = GraspPlanner(mem)
    planner.refresh()
    # Per finger: spread 0, then the flexion joints 1.0, 0.5, 0.3 rad past the closure (the shared
    # squeeze) for the telephone, 2.2 times that (2.2, 1.1, 0.66) for the scissors.
    assert {d.cls: d.squeeze.tolist() for d in planner.demos if d.squeeze is not None} == {
        "Telephone": [0.0, 1.0, 0.5, 0.3] * 4, "Scissors": [0.0, 2.2, 1.1, 0.66] * 4}
    plan = planner.plan(scissors.points, [0.5, 0.0, 0.4, 0.0, 0.0, 0.0, 1.0], cls="Scissors", steps=5)
    assert plan.as_json()["squeeze"] == [0.0, 2.2, 1.1, 0.66] * 4
