"""The table-setting experiments: the summary columns, the result files, real runs against the service.

The real runs use Pr2HrSim (heuristics need only the robot_similar map in the memory),
against the FastAPI app served by uvicorn on a free 127.0.0.1 port in a thread, over a
real Prolog engine; the workers reach it over HTTP like a robot would.
"""
from __future__ import annotations

import json
import math
from collections.abc import Iterator
from pathlib import Path

import httpx
import pytest
from typer.testing import CliRunner

from sim.robot.executive import close_worlds
from sim.experiments.table_setting import (
    EXPERIMENTS,
    Row,
    read_csv,
    read_summary,
    run_experiment,
    summarise,
    summary_markdown,
    write_csv,
    write_results,
)
from tests.robot_memory import robot_memory

pytestmark = [pytest.mark.sim]

TOKEN = "experiments-test-token"
CLI_ENV = {"KB_PROGRESS": "false"}


def row(run: int, obj: str, ok: bool, t: float, *, phase: str = "", p: int = 0, n: int = 0, m: int = 0,
        name: str = "Pr2VrSim") -> Row:
    return Row(name, run, 10 + run, obj, ok, phase, p, n, m, p + n + m, t, "" if ok else f"{phase} gave up, \"x\"")


#: Three runs: run 1 loses the cup while fetching; runs 0 and 2 take 3.5 s and 4.0 s.
HAND_ROWS = [
    row(0, "bowl", True, 1.0, p=1, m=2), row(0, "cup", True, 2.0, n=1), row(0, "spoon", True, 0.5),
    row(1, "bowl", True, 1.5), row(1, "cup", False, 2.5, phase="fetch", m=4), row(1, "spoon", True, 1.0),
    row(2, "bowl", True, 1.25), row(2, "cup", True, 1.25), row(2, "spoon", True, 1.5, p=2),
]


def test_the_experiments_are_the_literatures_rows_and_the_ablations() -> None:
    got = {n: (e.robot, e.kitchen, e.source, e.fit, e.batch) for n, e in EXPERIMENTS.items()}
    assert got == {
        "Pr2HrSim": ("pr2", "robot_similar", "heuristics", "none", None),
        "Pr2HrSimFit": ("pr2", "robot_similar", "heuristics", "robot", None),
        "Pr2VrSim": ("pr2", "robot_similar", "vr", "robot", "3Var"),
        "Pr2VrRawSim": ("pr2", "robot_similar", "vr", "none", "3Var"),
        "Pr2HrSimMod": ("pr2", "robot_modified", "heuristics", "none", None),
        "Pr2HrSimModFit": ("pr2", "robot_modified", "heuristics", "robot", None),
        "Pr2VrSimMod": ("pr2", "robot_modified", "vr", "robot", "3Var"),
        "Pr2VrRawSimMod": ("pr2", "robot_modified", "vr", "none", "3Var"),
        "Pr2VrBasesSim": ("pr2", "robot_similar", "vr-bases", "robot", "3Var"),
        "Pr2VrGraspsSim": ("pr2", "robot_similar", "vr-grasps", "robot", "3Var"),
        "Pr2VrPlacementsSim": ("pr2", "robot_similar", "vr-placements", "robot", "3Var"),
        "Pr2VrBasesSimMod": ("pr2", "robot_modified", "vr-bases", "robot", "3Var"),
        "Pr2VrGraspsSimMod": ("pr2", "robot_modified", "vr-grasps", "robot", "3Var"),
        "Pr2VrPlacementsSimMod": ("pr2", "robot_modified", "vr-placements", "robot", "3Var"),
        "BoxyHrSim": ("boxy", "robot_similar", "heuristics", "none", None),
        "BoxyHrSimFit": ("boxy", "robot_similar", "heuristics", "robot", None),
        "BoxyVrSim": ("boxy", "robot_similar", "vr", "robot", "3Var"),
        "BoxyVrRawSim": ("boxy", "robot_similar", "vr", "none", "3Var"),
        "BoxyHrSimMod": ("boxy", "robot_modified", "heuristics", "none", None),
        "BoxyHrSimModFit": ("boxy", "robot_modified", "heuristics", "robot", None),
        "Pr2VrSimLikeReal": ("pr2", "robot_similar", "vr", "robot", "LikeReal"),
        "Pr2VrSimThird": ("pr2", "robot_similar", "vr", "robot", "3VarThird"),
        "Pr2VrSimLeft": ("pr2", "robot_similar", "vr", "robot", "LeftSide"),
        "Pr2VrSimModLeft": ("pr2", "robot_modified", "vr", "robot", "LeftSide"),
    }


def test_summarise_gives_the_hand_computed_columns() -> None:
    s = summarise(list(reversed(HAND_ROWS)))
    assert (s.experiment, s.robot, s.kitchen, s.source, s.batch) == ("Pr2VrSim", "pr2", "robot_similar", "vr", "3Var")
    assert (s.runs, s.objects, s.successful_runs) == (3, 9, 2)
    assert s.success_rate == 800 / 9
    assert s.object_success == {"bowl": 100.0, "cup": 200 / 3, "spoon": 100.0}
    assert s.all_placed == 200 / 3
    assert s.non_recoverable == {"search": 0.0, "fetch": 1 / 3, "deliver": 0.0}
    assert s.recoverable == {"perception": 1.0, "navigation": 1 / 3, "manipulation": 2.0}
    assert s.time_mean == 3.75
    assert s.time_sd == math.sqrt(0.125)  # sample sd of 3.5 and 4.0
    md = summary_markdown([s])
    assert s.fit == "robot" and s.seeds == "10..12"
    assert ("| Pr2VrSim | pr2 | robot_similar | vr (3Var) | robot | 3 | 88.9 | 100.0 | 66.7 | 100.0 | 66.7 | 0.00 | 0.33 | "
            "0.00 | 1.00 | 0.33 | 2.00 | 3.75 ± 0.35 |") in md.splitlines()


def test_summarise_without_successful_runs_and_misuse() -> None:
    s = summarise([row(0, "bowl", False, 2.0, phase="search", p=3), row(0, "cup", True, 1.0),
                   row(0, "spoon", False, 1.0, phase="deliver", m=1)])
    assert (s.success_rate, s.all_placed, s.time_mean, s.time_sd) == (100 / 3, 0.0, None, None)
    assert s.non_recoverable == {"search": 1.0, "fetch": 0.0, "deliver": 1.0}
    assert summary_markdown([s]).splitlines()[2].endswith("| 3.00 | 0.00 | 1.00 | – |")
    one = summarise([row(4, o, True, 1.0) for o in ("bowl", "cup", "spoon")])
    assert (one.runs, one.time_mean, one.time_sd) == (1, 3.0, 0.0)
    with pytest.raises(ValueError, match="got none"):
        summarise([])
    with pytest.raises(ValueError, match=r"got \['BoxyHrSim', 'Pr2VrSim'\]"):
        summarise([HAND_ROWS[0], row(0, "cup", True, 1.0, name="BoxyHrSim")])


def test_csv_and_summary_files_round_trip(tmp_path: Path) -> None:
    rows = [*HAND_ROWS[:3], row(1, "cup", False, 0.1 + 0.2, phase="deliver", m=1)]
    path = write_csv(rows, tmp_path / "r" / "x.csv")
    assert path.read_text().splitlines()[0] == ("experiment,run,seed,object,success,non_recoverable,perception,"
                                                "navigation,manipulation,retries,time_s,reason")
    assert read_csv(path) == rows
    s = write_results(HAND_ROWS, tmp_path / "out", plot=False)
    assert read_summary(tmp_path / "out" / "Pr2VrSim.summary.json") == s
    assert read_csv(tmp_path / "out" / "Pr2VrSim.csv") == HAND_ROWS
    assert "| Pr2VrSim |" in (tmp_path / "out" / "Pr2VrSim.md").read_text()
    bad = tmp_path / "bad.csv"
    bad.write_text(path.read_text().replace("true", "yes", 1))
    with pytest.raises(ValueError, match=r"bad\.csv: line 2: .*'yes'"):
        read_csv(bad)


def test_the_cli_rejects_an_unknown_experiment() -> None:
    from server.cli import app

    r = CliRunner().invoke(app, ["experiment", "run", "Pr2HrSim", "Pr2FlySim"], env=CLI_ENV)
    assert r.exit_code == 2, r.output
    assert "Error: expected experiments among Pr2HrSim, Pr2HrSimFit," in r.output
    assert "got Pr2FlySim" in r.output


def test_the_cli_lists_the_experiments_that_run_alone_and_runs_each_only_alone() -> None:
    from server.cli import app

    r = CliRunner().invoke(app, ["experiment", "list"], env=CLI_ENV, terminal_width=400)
    assert r.exit_code == 0, r.output
    rows = [name for line in r.output.splitlines() if line.startswith("│") and (name := line.split("│")[1].strip())]
    assert rows[-3:] == ["specialisation", "ShapeGrasps", "PredictiveGrasp"]
    r = CliRunner().invoke(app, ["experiment", "run", "Pr2HrSim", "PredictiveGrasp", "ShapeGrasps"], env=CLI_ENV)
    assert r.exit_code == 2, r.output
    assert "expected PredictiveGrasp alone, got Pr2HrSim PredictiveGrasp ShapeGrasps" in r.output


# -- against the real service ------------------------------------------------------------------

def _memory_with_kitchen(root: Path) -> Path:
    return robot_memory(root).settings.data_dir


@pytest.fixture(scope="module")
def service(tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    """The URL of the service over a memory holding the robot_similar map."""
    from kb.settings import Settings
    from server.app import create_app
    from server.live import serving

    data_dir = _memory_with_kitchen(tmp_path_factory.mktemp("experiments"))
    settings = Settings(data_dir=data_dir, api_token=TOKEN, _env_file=None, progress=False)
    with serving(create_app(settings, announce=lambda _msg: None)) as url:
        yield url
    close_worlds()  # the worlds the in-process (jobs=1) runs built


@pytest.mark.prolog
def test_runs_are_the_same_for_one_and_two_workers_and_the_cli_writes_the_results(service: str,
                                                                                   tmp_path: Path) -> None:
    from server.cli import app

    out = tmp_path / "results"
    r = CliRunner().invoke(app, ["experiment", "run", "Pr2HrSim", "--runs", "2", "--jobs", "1", "--seed", "5",
                                 "--url", service, "--no-log", "--out", str(out)], env=CLI_ENV)
    assert r.exit_code == 0, r.output
    assert "Pr2HrSim" in r.output and "heuristics" in r.output
    one = read_csv(out / "Pr2HrSim.csv")
    assert [(x.run, x.seed, x.object) for x in one] == [(0, 5, "bowl"), (0, 5, "cup"), (0, 5, "spoon"),
                                                         (1, 6, "bowl"), (1, 6, "cup"), (1, 6, "spoon")]
    for x in one:
        assert x.success == (x.non_recoverable == "") == (x.reason == "")
        assert x.non_recoverable in ("", "search", "fetch", "deliver") and x.time_s > 0
    summary = json.loads((out / "Pr2HrSim.summary.json").read_text())
    assert summary["runs"] == 2 and summary["objects"] == 6
    assert (out / "Pr2HrSim.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"

    calls: list[tuple[int, int]] = []
    two = run_experiment("Pr2HrSim", service, runs=2, jobs=2, seed=5, token=TOKEN, log=False,
                         progress=lambda done, total: calls.append((done, total)))
    assert [x.without_time() for x in two] == [x.without_time() for x in one]
    assert calls == [(1, 2), (2, 2)]

    r = CliRunner().invoke(app, ["experiment", "report", "--out", str(out)], env=CLI_ENV)
    assert r.exit_code == 0, r.output
    assert "| Pr2HrSim | pr2 | robot_similar | heuristics | none | 2 |" in (out / "summary.md").read_text()
    assert (out / "experiments.png").stat().st_size > 0


@pytest.mark.prolog
def test_logged_runs_become_robot_episodes(service: str) -> None:
    rows = run_experiment("Pr2HrSim", service, runs=1, jobs=1, seed=7, token=TOKEN, log=True)
    assert [x.object for x in rows] == ["bowl", "cup", "spoon"]
    episodes = {e["id"]: e for e in httpx.get(f"{service}/api/episodes", timeout=30).json()}
    assert "Pr2HrSim_000" in episodes, sorted(episodes)
    assert episodes["Pr2HrSim_000"]["events"] > 0


@pytest.mark.prolog
def test_missing_environment_and_batch_name_the_commands_that_add_them(tmp_path: Path) -> None:
    from server.cli import app

    data_dir = _memory_with_kitchen(tmp_path)  # the CLI starts its own service over it
    r = CliRunner().invoke(app, ["--data-dir", str(data_dir), "experiment", "run", "Pr2HrSimMod", "Pr2VrSim",
                                 "--runs", "1", "--out", str(tmp_path / "out")], env=CLI_ENV)
    assert r.exit_code == 1, r.output
    assert ("Error: expected the environment(s) robot_modified and VR demonstrations of the batch(es) 3Var in the "
            "memory, found none (add them with `kb demo-data kitchens --ingest` and "
            "`kb demo-data generate 3Var --ingest`)") in r.output
    assert not (tmp_path / "out").exists()
    r = CliRunner().invoke(app, ["--data-dir", str(data_dir), "experiment", "run", "Pr2VrSimModLeft"], env=CLI_ENV)
    assert r.exit_code == 1, r.output
    assert "(add them with `kb demo-data kitchens --ingest` and `kb demo-data generate LeftSide --ingest`)" in r.output
