"""The committed table-setting results still come from the code: the first runs of three rows rerun.

The first 5 runs of a heuristic row (Pr2HrSimFit), a VR row (Pr2VrSimLeft, whose LeftSide batch
of 9 demonstrations is small enough to generate here) and a Boxy row (BoxyHrSimFit) are rerun
against the service over a memory made the way ``results/regenerate.sh`` makes it, and must give
their committed CSV rows exactly (every column but the wall-clock time).
"""
from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest

from sim.experiments.table_setting import read_csv, run_experiment
from sim.robot.executive import close_worlds
from tests.robot_memory import robot_memory

pytestmark = [pytest.mark.sim, pytest.mark.prolog]

RESULTS = Path(__file__).resolve().parents[2] / "results" / "experiments"
#: Runs rerun per row.
RUNS = 5


@pytest.fixture(scope="module")
def service(tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    """The URL of the service over robot_similar and the LeftSide demonstrations."""
    from kb.settings import Settings
    from server.app import create_app
    from server.live import serving
    from sim.vr.batches import generate_batch

    root = tmp_path_factory.mktemp("committed")
    logs = generate_batch("LeftSide", root / "demo-logs", seed=0, jobs=2)
    data_dir = robot_memory(root, *logs).settings.data_dir
    settings = Settings(data_dir=data_dir, _env_file=None, progress=False)
    with serving(create_app(settings, announce=lambda _msg: None)) as url:
        yield url
    close_worlds()


@pytest.mark.parametrize("name", ["Pr2HrSimFit", "Pr2VrSimLeft", "BoxyHrSimFit"])
def test_the_first_runs_reproduce_the_committed_rows(service: str, name: str) -> None:
    committed = [r for r in read_csv(RESULTS / f"{name}.csv") if r.run < RUNS]
    assert len(committed) == 3 * RUNS, f"expected {RUNS} runs in the committed {name}.csv"
    rerun = run_experiment(name, service, runs=RUNS, jobs=2, log=False)
    assert [r.without_time() for r in rerun] == [r.without_time() for r in committed]
