"""The learned parameter source end to end: robot runs → ``kb learn`` → answers from the models.

Six heuristic table-setting runs of the PR2 in robot_similar are logged as robot episodes
through the real app; ``kb learn`` trains the models from them; then the learned source is
asked through ``GET /api/params/…`` and through Prolog, and its answers are compared with
what the stored models say when asked directly in Python.
"""
from __future__ import annotations

import math
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from tests.robot_memory import robot_memory

pytestmark = [pytest.mark.sim, pytest.mark.prolog]

TOKEN = "learned-source-token"
RUNS = 6
CUP = [0.575, 1.5, 0.91, 0.0, 0.0, 1.0, 0.0]        # on robot_similar's SinkArea, turned 180 degrees
HERE = [1.425, 1.5, 0.0, 0.0, 0.0, 1.0, 0.0]        # 0.85 m in front of it, facing it


def _text(pose: list[float]) -> str:
    return ",".join(repr(v) for v in pose)


@pytest.fixture(scope="module")
def trained(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[object, Path, str]]:
    from fastapi.testclient import TestClient
    from typer.testing import CliRunner

    from queries.engine import Engine
    from server.app import create_app
    from server.cli import app as cli
    from sim.robot.executive import close_worlds, table_setting

    root = tmp_path_factory.mktemp("learned")
    data = root / "kb-data"
    memory = robot_memory(root, api_token=TOKEN)
    settings = memory.settings
    engine = Engine(memory)
    app = create_app(settings, engine=engine, announce=lambda _msg: None)
    with TestClient(app) as client:
        for seed in range(RUNS):
            table_setting(client, "robot_similar", "pr2", "heuristics", seed, log_episode=f"Learn_{seed:03d}",
                          token=TOKEN)
        result = CliRunner().invoke(cli, ["--data-dir", str(data), "learn", "--prefix", "Learn_"])
        assert result.exit_code == 0, result.output
        yield client, data / "models", result.output
    engine.close()
    close_worlds()


def _ask(client, parameter: str, source: str, **extra: str) -> list[dict]:
    params = {"object_type": "cup", "environment": "robot_similar", "robot": "pr2", "source": source,
              "object_pose": _text(CUP), "base_pose": _text(HERE), "arm": "right", **extra}
    resp = client.get(f"/api/params/{parameter}", params=params)
    assert resp.status_code == 200, resp.text
    return resp.json()["candidates"]


def test_kb_learn_reports_the_episodes_and_models(trained) -> None:
    _, models, output = trained
    assert output.startswith(f"{RUNS} robot episodes:")
    assert (models / "grasp" / "all.json").is_file()
    assert list((models / "base-location").glob("cup,*.json"))


def test_learned_grasps_are_what_the_grasp_model_says(trained) -> None:
    from learners.faces import robot_facing_face, supporting_face
    from learners.store import ModelStore

    client, models, _ = trained
    got = _ask(client, "grasp", "learned")
    model = ModelStore(models).grasp_model()
    # The cup faces away (yaw 180): the robot at +x sees its front; it stands upright.
    assert (robot_facing_face(CUP, HERE), supporting_face(CUP)) == ("front", "bottom")
    want = model.predict("cup", "front", "bottom", "right", 0.85,
                         allowed_grasps=["handle", "top", "front", "left-side"])
    assert [c["value"] for c in got] == [g for g, _ in want]
    assert [c["score"] for c in got] == pytest.approx([p for _, p in want])
    heuristic = _ask(client, "grasp", "heuristics")
    assert {c["score"] for c in heuristic} == {0.25}       # the general plan: a uniform random order
    assert len({round(c["score"], 6) for c in got}) > 1    # the specialised one ranks them


def test_learned_bases_are_drawn_from_the_success_distribution(trained) -> None:
    from kb.pose import yaw_from_quaternion
    from learners.answer import LearnedAnswers

    client, models, _ = trained
    got = _ask(client, "base_location_for_grasping", "learned", grasp="top", seed="3", samples="5")
    direct = LearnedAnswers(models)({"parameter": "base_location_for_grasping", "type": "cup", "robot": "pr2",
                                     "reach": [0.45, 0.85], "grasps": [], "samples": 5, "seed": 3,
                                     "object_pose": CUP, "base_pose": HERE, "arm": "right", "grasp": "top"})
    assert direct is not None and 0 < len(got) <= 5
    drawn = [[round(v, 9) for v in d["value"]] for d in direct]
    scores = [c["score"] for c in got]
    assert scores == sorted(scores, reverse=True)
    for c in got:   # drawn by the model (in its order, colliding ones dropped), on the ring, facing the cup
        assert [round(v, 9) for v in c["value"]] in drawn
        x, y = c["value"][:2]
        assert 0.45 - 1e-9 <= math.hypot(x - CUP[0], y - CUP[1]) <= 0.85 + 1e-9
        assert yaw_from_quaternion(c["value"][3:]) == pytest.approx(math.atan2(CUP[1] - y, CUP[0] - x), abs=1e-9)
        assert c["evidence"] == "base-location model"
    order = [drawn.index([round(v, 9) for v in c["value"]]) for c in got]
    assert order == sorted(order)
    heuristic = _ask(client, "base_location_for_grasping", "heuristics", grasp="top", seed="3", samples="5")
    assert [c["value"] for c in heuristic] != [c["value"] for c in got]


def test_the_distribution_is_zero_where_the_robot_collides(trained) -> None:
    client, _, _ = trained
    got = _ask(client, "base_location_for_grasping", "learned", grasp="top", samples="40")
    # behind the cup is the counter (the SinkArea spans x 0.105 .. 0.725): no base there
    assert got and all(c["value"][0] > 0.725 + 0.3 for c in got)


def test_auto_falls_back_to_the_heuristics_and_learned_says_what_is_missing(trained) -> None:
    client, _, _ = trained
    assert _ask(client, "arm", "auto") == _ask(client, "arm", "heuristics")
    assert _ask(client, "grasp", "auto") == _ask(client, "grasp", "learned")
    resp = client.get("/api/params/arm", params={"object_type": "cup", "environment": "robot_similar",
                                                 "source": "learned"})
    assert resp.status_code == 400 and "model" in resp.json()["error"]["message"]


def test_prolog_asks_the_same_models(trained) -> None:
    client, _, _ = trained
    goal = (f"grasp(cup, robot_similar, [source(learned), arm(right), object_pose({CUP}), "
            f"base_pose({HERE})], Cs), findall(G-S, member(candidate(G, S, _), Cs), GS)")
    resp = client.post("/api/query", json={"query": goal})
    assert resp.status_code == 200, resp.text
    got = [(p["args"][0], p["args"][1]) for p in resp.json()["solutions"][0]["GS"]]
    want = [(c["value"], c["score"]) for c in _ask(client, "grasp", "learned")]
    assert [g for g, _ in got] == [g for g, _ in want]
    assert np.allclose([s for _, s in got], [s for _, s in want])


def test_the_models_survive_a_restart(trained) -> None:
    from learners.answer import LearnedAnswers

    client, models, _ = trained
    request = {"parameter": "grasp", "type": "cup", "robot": "pr2", "reach": [0.45, 0.85], "grasps": [],
               "samples": 10, "seed": 0, "object_pose": CUP, "base_pose": HERE, "arm": "right"}
    first, second = LearnedAnswers(models)(request), LearnedAnswers(models)(request)
    assert first == second and first


def test_learning_again_without_new_episodes_changes_nothing(trained, tmp_path: Path) -> None:
    from typer.testing import CliRunner

    from server.cli import app as cli

    _, models, _ = trained
    data = models.parent
    result = CliRunner().invoke(cli, ["--data-dir", str(data), "learn", "--prefix", "Learn_"])
    assert result.exit_code == 0, result.output
    assert " 0 models (re)trained" in result.output
    result = CliRunner().invoke(cli, ["--data-dir", str(data), "learn", "--prefix", "Nothing_"])
    assert result.exit_code == 1 and "robot episodes" in result.output


def test_a_pose_that_is_not_seven_numbers_is_an_invalid_record(tmp_path: Path) -> None:
    from learners.answer import LearnedAnswers
    from learners.errors import InvalidRecord

    with pytest.raises(InvalidRecord, match=r"expected object_pose to be 7 finite numbers .*, got \[1, 2, 3\]"):
        LearnedAnswers(tmp_path)({"parameter": "grasp", "type": "cup", "object_pose": [1, 2, 3]})


def test_a_base_request_without_the_reach_ring_is_an_invalid_record(trained) -> None:
    from learners.answer import LearnedAnswers
    from learners.errors import InvalidRecord

    _, models, _ = trained
    request = {"parameter": "base_location_for_grasping", "type": "cup", "robot": "pr2", "samples": 5,
               "object_pose": CUP, "arm": "right", "grasp": "top"}
    with pytest.raises(InvalidRecord, match=r"expected reach to be \[min, max\] metres .*, got None"):
        LearnedAnswers(models)(request)
    with pytest.raises(InvalidRecord, match=r"expected reach to be .*, got \[0.85, 0.45\]"):
        LearnedAnswers(models)({**request, "reach": [0.85, 0.45]})
