"""The kb CLI and REPL contract."""
from __future__ import annotations

import io
import json
from pathlib import Path
from typing import Any

import pytest
from typer.testing import CliRunner

from server.cli import app
from tests.conftest import ROBCOG_2016, ROBCOG_RVYS

pytestmark = pytest.mark.prolog
runner = CliRunner()


@pytest.fixture(scope="module")
def data_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    d = tmp_path_factory.mktemp("cli") / "kb-data"
    r = runner.invoke(app, ["--data-dir", str(d), "ingest", str(ROBCOG_2016), str(ROBCOG_RVYS)])
    assert r.exit_code == 0, r.output
    return d


def kb(data_dir: Path, *args: str) -> "object":
    return runner.invoke(app, ["--data-dir", str(data_dir), *args])


def test_ingest_prints_summary(tmp_path: Path) -> None:
    r = kb(tmp_path / "d", "ingest", str(ROBCOG_2016))
    assert r.exit_code == 0
    assert "u_0" in r.output and "u_1" in r.output and "68" in r.output and "14" in r.output


def test_ingest_bad_file_exit_1(tmp_path: Path) -> None:
    bad = tmp_path / "EventData_zz.owl"
    bad.write_text("<rdf:RDF")
    r = kb(tmp_path / "d", "ingest", str(bad))
    assert r.exit_code == 1
    assert "Error: " in r.output and "EventData_zz.owl: line 1, column" in r.output


def test_episodes_lists_duration_and_counts(data_dir: Path) -> None:
    r = kb(data_dir, "episodes")
    assert r.exit_code == 0
    lines = [l for l in r.output.splitlines() if "u_0" in l or "u_1" in l or "RvYS" in l]
    assert any("u_0" in l and "75.817" in l and "68" in l for l in lines)
    assert any("u_1" in l and "38.667" in l and "14" in l for l in lines)
    assert any("RvYS" in l and "5.743" in l and "133" in l for l in lines)


def test_query_json(data_dir: Path) -> None:
    r = kb(data_dir, "query", "--json", "occurs(u_1, E, S, T), type(E, 'GraspingSomething'), property(E, objectActedOn, O)")
    assert r.exit_code == 0, r.output
    sols = json.loads(r.stdout)
    assert sorted((s["S"], s["T"], s["O"].split("#")[1]) for s in sols) == [
        (7.099284, 20.299393, "Bowl_2YtSt"),
        (9.992813, 22.116514, "Cup_3blJ"),
        (24.432219, 31.880051, "Bowl_1Zffr"),
    ]


def test_query_json_true_false(data_dir: Path) -> None:
    assert json.loads(kb(data_dir, "query", "--json", "true").stdout) == [{}]
    assert json.loads(kb(data_dir, "query", "--json", "episode(nope)").stdout) == []


def test_query_json_lists_and_numbers(data_dir: Path) -> None:
    r = kb(data_dir, "query", "--json", "actor_pose('RvYS', 'RightHand_uNGy', 0.0, P), X = [1, a, \"s\"]")
    (sol,) = json.loads(r.stdout)
    assert sol["X"] == [1, "a", "s"]
    assert [round(v, 5) for v in sol["P"]] == [-2.77, -1.71, 0.97, -0.68301, 0.18301, -0.68301, 0.18302]


def test_query_syntax_error_exit_1(data_dir: Path) -> None:
    r = kb(data_dir, "query", "occurs(E,")
    assert r.exit_code == 1
    assert r.output.startswith("Error: ") and "Syntax error" in r.output


def test_query_runtime_error_exit_1(data_dir: Path) -> None:
    r = kb(data_dir, "query", "actor_pose(nope, x, 0, P)")
    assert r.exit_code == 1
    assert "Error: " in r.output and "episode" in r.output


def _one_error_line(r: Any) -> str:
    lines = [l for l in r.output.splitlines() if l.strip()]
    assert len(lines) == 1 and lines[0].startswith("Error: "), r.output
    return lines[0]


def test_query_json_past_the_page_budget_gives_every_solution(data_dir: Path) -> None:
    r = kb(data_dir, "query", "--json", "between(1, 9000, X), numlist(1, 150, L)")  # 5.4 MB: two pages
    assert r.exit_code == 0, r.output[-500:]
    sols = json.loads(r.stdout)
    assert len(sols) == 9000 and sols[-1]["X"] == 9000 and len(sols[-1]["L"]) == 150


def test_query_json_at_max_solutions_is_complete(data_dir: Path) -> None:
    r = kb(data_dir, "query", "--json", "between(1, 10000, X)")
    assert r.exit_code == 0 and len(json.loads(r.stdout)) == 10000


@pytest.mark.parametrize("as_json", [True, False])
def test_query_past_max_solutions_fails(data_dir: Path, as_json: bool) -> None:
    r = kb(data_dir, "query", *(["--json"] if as_json else []), "between(1, 10001, X)")
    assert r.exit_code == 1
    line = _one_error_line(r)
    assert "KB_QUERY_MAX_SOLUTIONS" in line and "10000" in line


def test_query_with_its_own_limit_gives_that_many(data_dir: Path) -> None:
    r = kb(data_dir, "query", "--json", "--limit", "3", "between(1, 10001, X)")
    assert r.exit_code == 0 and json.loads(r.stdout) == [{"X": 1}, {"X": 2}, {"X": 3}]


def test_query_with_a_cut_binding_fails(data_dir: Path) -> None:
    r = kb(data_dir, "query", "--json", "numlist(1, 300000, L)")  # 2 MB of JSON in one binding
    assert r.exit_code == 1
    assert "KB_QUERY_MAX_ANSWER_BYTES" in _one_error_line(r)


@pytest.mark.parametrize("goal", ["true. halt.", "X = 1\x00, fail"])
def test_query_text_must_be_one_goal(data_dir: Path, goal: str) -> None:
    r = kb(data_dir, "query", "--json", goal)
    assert r.exit_code == 1
    _one_error_line(r)


def test_query_human_output(data_dir: Path) -> None:
    r = kb(data_dir, "query", "episode_tag(E, u_1)")
    assert r.exit_code == 0
    assert r.stdout.strip() == "E = log:'UnrealExperiment_Shbc'."
    assert kb(data_dir, "query", "fail").stdout.strip() == "false."


def test_repl_session(data_dir: Path) -> None:
    from kb.memory import Memory
    from kb.settings import Settings
    from queries.engine import Engine
    from server.repl import Repl

    engine = Engine(Memory(Settings(data_dir=data_dir, _env_file=None)))
    inputs = iter([
        "help.",
        "occurs(u_1, E, S, T),", "type(E, 'GraspingSomething').", ";", "",
        "foo(.",
        "episode_tag(E, u_0).",
        "halt.",
    ])
    out = io.StringIO()
    try:
        Repl(engine, lambda prompt: next(inputs), out).run()
    finally:
        engine.close()
    text = out.getvalue()
    assert "3 episodes loaded" in text
    assert "actor_pose(+Episode, +Actor, +Time, -Pose)" in text
    assert text.count("E = log:'GraspingSomething_") == 2
    assert "ERROR: Syntax error" in text
    assert "E = log:'UnrealExperiment_xRyo'." in text
