"""The specialisation experiment: the summary columns on hand-made rows, the fixed configurations, and tiny
real training and evaluation runs against the service.

The service is the FastAPI app served by uvicorn on a free 127.0.0.1 port in a thread, over a
memory holding the robot_similar map and a real Prolog engine; the runs reach it over HTTP.
"""
from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import replace
from pathlib import Path

import httpx
import pytest
from typer.testing import CliRunner

from sim.robot.executive import RunResult, close_worlds
from sim.vr.kitchens import kitchen
from sim.experiments.specialisation_plot import base_distribution, heatmap_cup_pose, plot_base_distribution
from sim.experiments.specialisation import (
    CONFIG_BAND,
    EVALUATION_TASKS,
    SpecRow,
    configurations,
    phase_retries,
    read_rows,
    run_evaluation,
    run_training,
    summarise,
    summary_markdown,
    training_tasks,
    write_results,
    write_rows,
)
from tests.robot_memory import robot_memory

pytestmark = [pytest.mark.sim]

TOKEN = "specialisation-test-token"
CLI_ENV = {"KB_PROGRESS": "false"}
LOG = "http://knowrob.org/kb/unreal_log.owl#"
SOURCES = {"general": "heuristics", "specialised": "auto"}


def srow(plan: str, obj: str, fetched: bool, delivered: bool, fr: int = 0, dr: int = 0, run: int = 0) -> SpecRow:
    """A hand-made row: ``fr``/``dr`` retries in fetching/delivering."""
    phase = "" if delivered else "deliver" if fetched else "fetch"
    return SpecRow(plan, SOURCES[plan], 0, run, 10_000 + run, obj, "SinkArea", "IslandArea", "left", fetched,
                   delivered, fr, dr, fr + dr, fr + 1, (dr + 1) if fetched else 0, 0, 1, fr + dr,
                   "left" if fetched else "", "top" if fetched else "", phase, 0.25 * (run + 1),
                   f"{phase} gave up" if phase else "", "")


#: general: 3 of 4 fetched, 2 delivered, 9 retries; specialised: all of 4, 2 retries.
HAND_ROWS = [
    srow("general", "bowl", True, True, 2, 1), srow("general", "bowl", True, False, 0, 3, run=1),
    srow("general", "spoon", False, False, 3), srow("general", "cup", True, True),
    srow("specialised", "bowl", True, True), srow("specialised", "bowl", True, True, 1, run=1),
    srow("specialised", "spoon", True, True, 0, 1), srow("specialised", "cup", True, True),
]


def test_summarise_gives_the_hand_computed_columns() -> None:
    general, special = summarise(list(reversed(HAND_ROWS)))
    assert (general.plan, general.source, special.plan, special.source) == ("general", "heuristics",
                                                                            "specialised", "auto")
    t = general.total
    assert (t.runs, t.fetches, t.deliveries, t.actions, t.successful_actions, t.retries) == (4, 3, 2, 8, 5, 9)
    assert t.retries_per_action == 9 / 8
    assert list(general.objects) == ["bowl", "spoon", "cup"]
    assert {o: (x.runs, x.fetches, x.deliveries, x.retries, x.retries_per_action)
            for o, x in general.objects.items()} == {"bowl": (2, 2, 1, 6, 1.5), "spoon": (1, 0, 0, 3, 1.5),
                                                     "cup": (1, 1, 1, 0, 0.0)}
    t = special.total
    assert (t.runs, t.fetches, t.deliveries, t.successful_actions, t.retries, t.retries_per_action) == \
        (4, 4, 4, 8, 2, 0.25)
    assert {o: x.retries_per_action for o, x in special.objects.items()} == {"bowl": 0.25, "spoon": 0.5, "cup": 0.0}
    lines = summary_markdown([general, special]).splitlines()
    assert "| general | heuristics | robot | all | 3/4 | 2/4 | 5/8 | 9 | 1.12 |" in lines
    assert "| general | heuristics | robot | spoon | 0/1 | 0/1 | 0/2 | 3 | 1.50 |" in lines
    assert "| specialised | auto | robot | all | 4/4 | 4/4 | 8/8 | 2 | 0.25 |" in lines
    assert "| specialised | auto | robot | spoon | 1/1 | 1/1 | 2/2 | 1 | 0.50 |" in lines


def test_summarise_misuse() -> None:
    with pytest.raises(ValueError, match="got none"):
        summarise([])
    with pytest.raises(ValueError, match="'auto' and 'learned' for 'specialised'"):
        summarise([HAND_ROWS[4], replace(HAND_ROWS[4], source="learned")])


def test_rows_and_results_round_trip(tmp_path: Path) -> None:
    path = write_rows(HAND_ROWS, tmp_path / "rows.csv")
    assert read_rows(path) == HAND_ROWS
    summaries = write_results(HAND_ROWS, tmp_path / "out", notes=["hand-made"])
    assert [s.plan for s in summaries] == ["general", "specialised"]
    assert read_rows(tmp_path / "out" / "specialisation.csv") == HAND_ROWS
    md = (tmp_path / "out" / "specialisation.md").read_text()
    assert md.startswith("# General vs specialised plan\n\nhand-made\n")
    assert "| specialised | auto | robot | cup | 1/1 | 1/1 | 2/2 | 0 | 0.00 |" in md
    bad = tmp_path / "bad.csv"
    bad.write_text(path.read_text().replace("true", "yes", 1))
    with pytest.raises(ValueError, match=r"bad\.csv: line 2: .*'yes'"):
        read_rows(bad)


def test_phase_retries_leave_out_the_failure_a_phase_gave_up_after() -> None:
    r = RunResult("cup", "cup", non_recoverable="fetch", retries=3)
    r.failure_reasons = [("perception", "base_location_for_perceiving", "x"), ("manipulation", "grasp", "y"),
                         ("navigation", "base_location_for_grasping", "z"), ("manipulation", "grasp", "w")]
    assert phase_retries(r) == {"search": 1, "fetch": 2, "deliver": 0}
    r = RunResult("cup", "cup", success=True, retries=2)
    r.failure_reasons = [("manipulation", "grasp", "y"), ("manipulation", "object_placement_location", "v")]
    assert phase_retries(r) == {"search": 0, "fetch": 1, "deliver": 1}


def test_fixed_configurations_are_deterministic_for_a_seed() -> None:
    a, b, c = configurations(3), configurations(3), configurations(4)
    assert a == b and a != c
    assert [x.arm for x in a] == ["left", "left", "right", "right"]
    k = kitchen("robot_similar")
    for cfg in a:
        assert [(p.object, p.origin, p.destination) for p in cfg.placements] == \
            [(cls.lower(), s, d) for cls, s, d in EVALUATION_TASKS]
        for p in cfg.placements:
            for surface, (u, v, yaw) in ((p.origin, p.spawn), (p.destination, p.goal)):
                depth = k.surface(surface).size[0]
                assert depth / 2 - CONFIG_BAND <= u < depth / 2 and abs(v) <= 0.55
                assert abs(yaw - math.pi) <= math.radians(25)
    poses = a[0].as_json()["placements"][0]
    assert len(poses["spawn_pose"]) == 7 and poses["spawn_pose"][2] > 0.86  # on the SinkArea's top


def test_training_carries_fork_cup_bowl_in_turn_both_ways() -> None:
    tasks = training_tasks(7, seed=2, prefix="T")
    assert [(t.cls, t.origin, t.seed, t.episode) for t in tasks] == [
        ("Fork", "SinkArea", 2, "T_000"), ("Cup", "SinkArea", 3, "T_001"), ("Bowl", "SinkArea", 4, "T_002"),
        ("Fork", "IslandArea", 5, "T_003"), ("Cup", "IslandArea", 6, "T_004"), ("Bowl", "IslandArea", 7, "T_005"),
        ("Fork", "SinkArea", 8, "T_006")]
    assert all(t.arm is None and t.destination != t.origin for t in tasks)
    assert training_tasks(7, seed=2, prefix="T") == tasks


# -- against the real service ------------------------------------------------------------------

@pytest.fixture(scope="module")
def service(tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    """The URL of the service over a memory holding the robot_similar map."""
    from server.app import create_app
    from server.live import serving

    root = tmp_path_factory.mktemp("specialisation")
    # The heatmaps ask for 1000 base samples a request; the first, on a cold service, can take
    # longer than the default 5 s a query may run.
    settings = robot_memory(root, api_token=TOKEN, query_time_limit=30.0).settings
    with serving(create_app(settings, announce=lambda _msg: None)) as url:
        yield url
    close_worlds()


def _query(url: str, goal: str) -> list[dict]:
    resp = httpx.post(f"{url}/api/query", json={"query": goal, "limit": 1000}, timeout=60)
    assert resp.status_code == 200, resp.text
    return resp.json()["solutions"]


@pytest.mark.prolog
def test_training_runs_are_logged_as_robot_episodes_of_their_objects(service: str) -> None:
    rows = run_training(service, runs=3, jobs=1, token=TOKEN, prefix="SpecTest")
    assert [(r.plan, r.run, r.object, r.origin, r.destination, r.arm, r.episode) for r in rows] == [
        ("training", 0, "fork", "SinkArea", "IslandArea", "", "SpecTest_000"),
        ("training", 1, "cup", "SinkArea", "IslandArea", "", "SpecTest_001"),
        ("training", 2, "bowl", "SinkArea", "IslandArea", "", "SpecTest_002")]
    episodes = {e["id"]: e for e in httpx.get(f"{service}/api/episodes", timeout=30).json()}
    sink = kitchen("robot_similar").surface("SinkArea")
    for r in rows:
        assert episodes[r.episode]["generation"] == "robot"
        got = _query(service, f"occurs('{r.episode}', E, S, _), type(E, 'Transporting'), "
                              f"property(E, 'objectActedOn', O), type(O, C), actor_pose('{r.episode}', O, S, P)")
        classes = {g["C"].rsplit("#", 1)[1] for g in got}  # the class and its superclasses
        assert r.object.title() in classes and not classes & ({"Fork", "Cup", "Bowl"} - {r.object.title()})
        x, y, z = got[0]["P"][:3]
        u, v = sink.to_local([x, y])
        assert abs(u) <= sink.size[0] / 2 and abs(v) <= sink.size[1] / 2 and z > sink.top_z  # on the SinkArea
        assert r.fetched >= r.delivered
        assert (r.arm_used in ("left", "right")) == r.fetched


@pytest.mark.prolog
def test_a_tiny_evaluation_gives_two_actions_per_object_and_repeats(service: str) -> None:
    cfg = configurations(0)[:1]
    rows = run_evaluation(service, plans={"general": "heuristics"}, configs=cfg, runs=1, jobs=1)
    assert [(r.plan, r.source, r.config, r.object, r.origin, r.arm, r.seed) for r in rows] == [
        ("general", "heuristics", 0, "bowl", "SinkArea", "left", 10_000),
        ("general", "heuristics", 0, "spoon", "SinkArea", "left", 10_000),
        ("general", "heuristics", 0, "cup", "IslandArea", "left", 10_000)]
    (s,) = summarise(rows)
    assert {o: t.actions for o, t in s.objects.items()} == {"bowl": 2, "spoon": 2, "cup": 2}
    assert s.total.actions == 6
    for r in rows:
        assert r.fetch_retries + r.deliver_retries <= r.retries
        assert r.arm_used == ("left" if r.fetched else "")
        assert r.delivered == (r.non_recoverable == "")
    again = run_evaluation(service, plans={"general": "heuristics"}, configs=cfg, runs=1, jobs=2)
    assert [r.without_time() for r in again] == [r.without_time() for r in rows]  # for any number of workers


@pytest.mark.prolog
def test_the_heuristic_base_distribution_is_a_ring_around_the_cup(service: str, tmp_path: Path) -> None:
    with httpx.Client(base_url=service, timeout=60) as client:
        pts = base_distribution(client, "heuristics", samples=50, seeds=(0, 1))
    assert pts.shape == (100, 3)
    dist = (pts[:, 0] ** 2 + pts[:, 1] ** 2) ** 0.5
    assert dist.min() >= 0.45 - 1e-9 and dist.max() <= 0.85 + 1e-9  # the PR2's heuristic ring
    assert (pts[:, 0] < 0).all()  # in front of the cup: behind it is the SinkArea
    assert abs(pts[:, 2].sum() - 2.0) < 1e-9  # scores sum to 1 per answer
    out = plot_base_distribution(pts, tmp_path / "h.png", "heuristics", object_pose=heatmap_cup_pose())
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.prolog
def test_the_cli_lists_and_runs_the_specialisation_against_a_service(service: str, tmp_path: Path) -> None:
    from server.cli import app

    r = CliRunner().invoke(app, ["experiment", "list"], env=CLI_ENV)
    assert r.exit_code == 0 and "specialisation" in r.output
    r = CliRunner().invoke(app, ["experiment", "run", "specialisation", "Pr2HrSim"], env=CLI_ENV)
    assert r.exit_code == 2 and "expected specialisation alone" in r.output
    r = CliRunner().invoke(app, ["experiment", "run", "specialisation", "--variant", "all"], env=CLI_ENV)
    assert r.exit_code == 2 and "expected --variant heuristic, vr or both, got 'all'" in r.output
    out = tmp_path / "out"
    r = CliRunner().invoke(app, ["experiment", "run", "specialisation", "--url", service, "--token", TOKEN,
                                 "--eval-runs", "1", "--jobs", "1", "--out", str(out)], env=CLI_ENV)
    assert r.exit_code == 0, r.output
    assert "General vs specialised plan" in r.output
    rows = read_rows(out / "specialisation.csv")
    assert [(x.plan, x.config, x.object) for x in rows if x.run == 0][:3] == [("general", 0, "bowl"),
                                                                              ("general", 0, "spoon"),
                                                                              ("general", 0, "cup")]
    assert len(rows) == 36  # 3 plans (general fitted and unfitted, specialised) x 4 configurations x 3 objects x 1 run
    assert {(x.plan, x.source, x.fit) for x in rows} == {("general", "heuristics", "robot"),
                                                         ("general-unfitted", "heuristics", "none"),
                                                         ("specialised", "auto", "robot")}
    assert (out / "base-heuristic-cup-front.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (out / "configurations.json").exists() and (out / "specialisation.md").exists()


@pytest.mark.prolog
def test_the_cli_trains_learns_and_evaluates_over_its_own_services(tmp_path: Path) -> None:
    import json

    from server.cli import app

    robot_memory(tmp_path)
    out = tmp_path / "out"
    r = CliRunner().invoke(app, ["--data-dir", str(tmp_path / "kb-data"), "experiment", "run", "specialisation",
                                 "--runs", "3", "--eval-runs", "1", "--jobs", "1", "--out", str(out)], env=CLI_ENV)
    assert r.exit_code == 0, r.output
    assert "3 robot episodes" in r.output  # kb learn --prefix SpecTrain_
    assert [x.episode for x in read_rows(out / "specialisation-training.csv")] == \
        ["SpecTrain_000", "SpecTrain_001", "SpecTrain_002"]
    summary = json.loads((out / "specialisation.summary.json").read_text())
    assert [p["plan"] for p in summary["plans"]] == ["general", "general-unfitted", "specialised"]
    assert [p["fit"] for p in summary["plans"]] == ["robot", "none", "robot"]
    assert summary["runs"] == {"training": 3, "evaluation": 12} and summary["command"].startswith("kb ")
    assert summary["models"] == str(tmp_path / "kb-data" / "models-specialisation")
    assert any((tmp_path / "kb-data" / "models-specialisation").iterdir())
    assert summary["plans"][1]["total"]["actions"] == 24
