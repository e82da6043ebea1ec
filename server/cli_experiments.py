"""The ``kb experiment`` commands (list, run, report) and the table-setting experiments' runs.

The specialisation experiment and ``kb learn`` are in :mod:`server.cli_specialisation`, the
grasping experiments in :mod:`server.cli_shape_grasps` and :mod:`server.cli_motion`.
"""
from __future__ import annotations

import contextlib
import time
from pathlib import Path
from typing import Any, List, Optional

import typer
from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn
from rich.table import Table

from server._cli_common import _check_names, _fail, _local_service, _settings, _stored_token, err, out
from sim.experiments.shape_grasps import PRACTICE_PER_OBJECT

__all__ = ["experiment_app", "provenance"]

experiment_app = typer.Typer(no_args_is_help=True,
                              help="The table-setting experiments: many seeded robot runs asking the service.")


def _summaries_table(summaries: list[Any], title: str) -> Table:
    from sim.experiments.table_setting import HEADERS, summary_table

    table = Table(title=title, caption="NR/R: non-recoverable/recoverable failures per run; "
                                       "time: mean ± sd s of the runs placing all three objects")
    for h in HEADERS:
        table.add_column(h, justify="left" if h in ("experiment", "robot", "kitchen", "source", "fit") else "right")
    for row in summary_table(summaries):
        table.add_row(*row)
    return table


# The experiments that run alone, not as table-setting rows: robot, setting, source, fit, description.
_ALONE: dict[str, tuple[str, str, str, str, str]] = {
    "specialisation": ("pr2", "robot_similar", "heuristics vs learned", "robot",
                       "general vs specialised plan, models trained on the robot's own runs "
                       "(--variant vr: on its VR-seeded runs)"),
    "ShapeGrasps": ("panda_hand16", "grasp lab", "vr (simulated operator)", "",
                    "10 objects x 10 unseen orientations from VR demonstrations; ablations whole / line"),
    "PredictiveGrasp": ("humanoid", "desk", "teleoperation (simulated operator)", "",
                        "LSTM grasp motions from teleoperation demonstrations, tested on untrained box positions"),
}


@experiment_app.command("list")
def experiment_list() -> None:
    """List the experiments: robot, kitchen, where the motion parameters come from."""
    from sim.experiments.table_setting import EXPERIMENTS

    table = Table(title="Table-setting experiments")
    for col in ("name", "robot", "kitchen", "source", "fit", "batch", "description"):
        table.add_column(col)
    for e in EXPERIMENTS.values():
        table.add_row(e.name, e.robot, e.kitchen, e.source, e.fit, e.batch or "", e.description)
    for name, (robot, setting, source, fit, description) in _ALONE.items():
        table.add_row(name, robot, setting, source, fit, "", description)
    out.print(table)


@experiment_app.command("run")
def experiment_run(
    names: Optional[List[str]] = typer.Argument(None, help="Experiments (kb experiment list), e.g. Pr2HrSim "
                                                           "Pr2VrSim; or specialisation (alone)."),
    all_rows: bool = typer.Option(False, "--all", help="Every table-setting experiment of `kb experiment list`, "
                                                       "in its order."),
    runs: Optional[int] = typer.Option(None, min=1, help="Table-setting runs per experiment (run i uses seed + i; "
                                                         "default 100); specialisation: training runs (default 500)."),
    jobs: int = typer.Option(2, min=1, help="Worker processes running the simulation."),
    seed: int = typer.Option(0, help="Seed of the first run."),
    out_dir: Optional[Path] = typer.Option(None, "--out", help="Where <name>.csv, .summary.json, .md and .png go "
                                                               "(default results/experiments; specialisation: "
                                                               "results/specialisation)."),
    url: str | None = typer.Option(None, help="A running service (default: start one over --data-dir); "
                                              "specialisation: evaluate it only (no training, no learning)."),
    token: str | None = typer.Option(None, help="API token of --url (default $KB_API_TOKEN or the data dir's)."),
    no_log: bool = typer.Option(False, "--no-log", help="Do not record the runs as robot episodes in the memory "
                                                        "(specialisation: its training runs are always recorded)."),
    eval_runs: int = typer.Option(25, "--eval-runs", min=1,
                                  help="specialisation: runs per configuration and object of each plan; "
                                       "ShapeGrasps: trials per object of each ablation (default 5)."),
    skip_training: bool = typer.Option(False, "--skip-training",
                                       help="specialisation: the training episodes are in the memory already."),
    variant: str = typer.Option("heuristic", help="specialisation: models from the heuristic training runs "
                                                  "(heuristic), from the VR experiments' robot runs (vr), or both."),
    specialised_source: str = typer.Option("auto", "--specialised-source",
                                           help="specialisation: source of the specialised plan, auto or learned."),
    vr_prefix: Optional[List[str]] = typer.Option(
        None, "--vr-prefix", help="specialisation: tag prefixes of the VR variant's robot episodes "
                                  "(repeatable; default those of the PR2 VR experiments)."),
    log_eval: bool = typer.Option(False, "--log", help="specialisation: record the evaluation runs too."),
    gui: bool = typer.Option(False, "--gui", help="Show the robot in PyBullet's GUI window (needs a display; "
                                                  "one process)."),
    demos_dir: Path = typer.Option(Path("kb-data-demos/teleop"), "--demos",
                                   help="PredictiveGrasp: where the teleoperation demonstrations are written."),
    retrain: bool = typer.Option(False, "--retrain", help="PredictiveGrasp: train the LSTM even if one is stored."),
    practice: int = typer.Option(PRACTICE_PER_OBJECT, "--practice", min=0,
                                 help="ShapeGrasps: the robot's practice grasps per object before the trials, "
                                      "recorded in the memory as robot episodes (0: none)."),
) -> None:
    """Run table-setting experiments against the service and write their rows and summaries, or one
    experiment that runs alone (specialisation, ShapeGrasps, PredictiveGrasp)."""
    from sim.experiments.table_setting import EXPERIMENTS

    if all_rows == bool(names):
        _fail("expected experiment names or --all, got " + ("both" if names else "neither"), 2)
    names = list(EXPERIMENTS) if all_rows else list(names or [])
    alone = [n for n in names if n in _ALONE]
    if alone:
        if len(names) > 1:
            _fail(f"expected {alone[0]} alone, got " + " ".join(names), 2)
        _run_alone(alone[0], runs=runs, eval_runs=eval_runs, jobs=jobs, seed=seed, out_dir=out_dir, url=url,
                   token=token, skip_training=skip_training, variant=variant, source=specialised_source,
                   vr_prefixes=vr_prefix, log_eval=log_eval, demos_dir=demos_dir, retrain=retrain, practice=practice)
        return
    _run_table_setting(names, runs=runs or 100, jobs=jobs, seed=seed, out_dir=out_dir or Path("results/experiments"),
                       url=url, token=token, log=not no_log, gui=gui)


def _run_alone(name: str, *, runs: Optional[int], eval_runs: int, jobs: int, seed: int, out_dir: Optional[Path],
               url: Optional[str], token: Optional[str], skip_training: bool, variant: str, source: str,
               vr_prefixes: Optional[List[str]], log_eval: bool, demos_dir: Path, retrain: bool,
               practice: int = PRACTICE_PER_OBJECT) -> None:
    """Run one of the experiments of ``_ALONE`` with the options of ``kb experiment run`` that it reads."""
    if name == "ShapeGrasps":
        from server.cli_shape_grasps import run_shape_grasps

        run_shape_grasps(runs=runs or 10, ablation_runs=eval_runs if eval_runs != 25 else 5, jobs=jobs, seed=seed,
                         out_dir=out_dir or Path("results/shape_grasps"), url=url, token=token, practice=practice)
    elif name == "PredictiveGrasp":  # the humanoid's grasps from teleoperation demonstrations
        from server.cli_motion import run_predictive_grasp

        run_predictive_grasp(out_dir=out_dir or Path("results/predictive_grasp"), demos_dir=demos_dir, seed=seed,
                             jobs=jobs, retrain=retrain)
    else:
        from server.cli_specialisation import run_specialisation

        run_specialisation(runs=runs or 500, eval_runs=eval_runs, jobs=jobs, seed=seed,
                           out_dir=out_dir or Path("results/specialisation"), url=url, token=token,
                           skip_training=skip_training, variant=variant, source=source,
                           vr_prefixes=vr_prefixes, log_eval=log_eval)


def _run_table_setting(names: list[str], *, runs: int, jobs: int, seed: int, out_dir: Path, url: Optional[str],
                       token: Optional[str], log: bool, gui: bool) -> None:
    """Run the table-setting experiments ``names`` one after the other; write and print their summaries."""
    import httpx

    from sim.experiments.table_setting import EXPERIMENTS, ExperimentError, check_data, result_paths, write_results
    from sim.robot.executive import close_worlds

    _check_names("experiments", names, EXPERIMENTS)
    settings = _settings()
    summaries = []
    commit, command = provenance()
    with contextlib.ExitStack() as stack:
        if url is None:
            url, token = stack.enter_context(_local_service(settings))
        elif token is None:
            token = _stored_token(settings)
        headers = {"Authorization": f"Bearer {token}"} if token else {}
        try:
            with httpx.Client(base_url=url, headers=headers, timeout=60) as client:
                check_data(client, names)
            for name in names:
                t0 = time.perf_counter()
                rows = _experiment_rows(name, url, token, runs=runs, jobs=jobs, seed=seed, log=log, gui=gui,
                                        show=settings.progress)
                summaries.append(write_results(rows, out_dir, commit=commit, command=command))
                err.print(f"{name}: {runs} runs in {time.perf_counter() - t0:.1f} s; wrote "
                          + ", ".join(str(p) for p in result_paths(out_dir, name).values()), highlight=False)
        except (ExperimentError, ValueError) as e:
            _fail(str(e))
        finally:
            close_worlds()
    out.print(_summaries_table(summaries, f"Table setting, {runs} runs per experiment"))


def provenance() -> tuple[str, str]:
    """The git commit of the code (``+dirty`` with uncommitted changes; "" outside a checkout)
    and this process's command line, as recorded in the summaries."""
    import shlex
    import subprocess
    import sys

    root = Path(__file__).resolve().parents[1]
    try:
        head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=root, capture_output=True, text=True, check=True)
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no", "--", ".", ":!results"], cwd=root,
                               capture_output=True, text=True, check=True)
    except (OSError, subprocess.CalledProcessError):
        commit = ""
    else:
        commit = head.stdout.strip() + ("+dirty" if dirty.stdout.strip() else "")
    return commit, shlex.join(["kb", *sys.argv[1:]])


def _experiment_rows(name: str, url: str, token: Optional[str], *, runs: int, jobs: int, seed: int, log: bool,
                     gui: bool, show: bool) -> list[Any]:
    """The rows of experiment ``name`` (data already checked), under a progress bar."""
    from sim.experiments.table_setting import run_experiment

    with Progress(TextColumn(name), BarColumn(), TextColumn("{task.completed}/{task.total} runs"),
                  TimeRemainingColumn(), console=err, transient=True, disable=not show) as progress:
        task = progress.add_task(name, total=runs)
        return run_experiment(name, url, runs=runs, jobs=jobs, seed=seed, token=token, log=log, gui=gui,
                              check=False, progress=lambda done, total: progress.update(task, completed=done))


@experiment_app.command("report")
def experiment_report(
    out_dir: Path = typer.Option(Path("results/experiments"), "--out", help="Where the experiments' results are."),
) -> None:
    """Print all experiment summaries side by side; write summary.md and experiments.png beside them."""
    from sim.experiments.table_setting import (
        EXPERIMENTS,
        plot_summaries,
        read_summary,
        summary_markdown,
    )

    order = {n: i for i, n in enumerate(EXPERIMENTS)}
    try:
        summaries = sorted((read_summary(p) for p in Path(out_dir).glob("*.summary.json")),
                           key=lambda s: (order.get(s.experiment, len(order)), s.experiment))
    except ValueError as e:
        _fail(str(e))
    if not summaries:
        _fail(f"expected experiment summaries (*.summary.json) in {out_dir}, found none "
              f"(run `kb experiment run NAME --out {out_dir}` first)")
    out.print(_summaries_table(summaries, f"Table-setting experiments in {out_dir}"))
    md = Path(out_dir) / "summary.md"
    md.write_text("# Table-setting experiments\n\n" + summary_markdown(summaries))
    png = plot_summaries(summaries, Path(out_dir) / "experiments.png")
    out.print(f"wrote {md}, {png}", highlight=False)
