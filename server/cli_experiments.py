"""The ``kb experiment`` commands (list, run, report; the specialisation experiment) and ``kb learn``.

``kb learn`` lives here because the specialisation experiment runs it between its training
and its evaluation; :mod:`server.cli` registers both on the ``kb`` root.
"""
from __future__ import annotations

import contextlib
import dataclasses
import json
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any, List, Optional

import typer
from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn
from rich.table import Table

from kb.errors import KBError
from kb.settings import Settings
from server._cli_common import _check_names, _engine, _fail, _memory, _settings, err, out

__all__ = ["experiment_app", "learn"]

experiment_app = typer.Typer(no_args_is_help=True,
                              help="The table-setting experiments: many seeded robot runs asking the service.")


@contextlib.contextmanager
def _local_service(settings: Settings) -> Iterator[tuple[str, str]]:
    """The service over the memory in ``settings.data_dir`` on a free 127.0.0.1 port, in a
    background thread; yields its URL and API token and shuts it down afterwards."""
    import httpx

    from server.app import create_app
    from server.auth import load_or_create_token
    from server.live import free_port, serving

    port = free_port()
    settings = settings.model_copy(update={"host": "127.0.0.1", "port": port})
    token, created = load_or_create_token(Path(settings.data_dir), settings.api_token)
    if created:
        err.print(f"Generated API token (stored in {Path(settings.data_dir) / 'api_token'}): {token}",
                  markup=False, highlight=False)
    app = create_app(settings, announce=lambda msg: err.print(msg, markup=False))
    try:
        with serving(app, port=port, name="kb-experiment-service") as url:
            health = httpx.get(f"{url}/api/health", timeout=30)
            if health.status_code != 200:
                _fail(f"expected {url}/api/health to answer 200, got {health.status_code}: {health.text[:200]}")
            yield url, token
    except RuntimeError as e:
        _fail(f"{e} (the memory in {settings.data_dir})")


def _stored_token(settings: Settings) -> str | None:
    """The configured API token or the one stored in the data dir (none is created)."""
    from server.auth import TOKEN_FILE

    path = Path(settings.data_dir) / TOKEN_FILE
    return settings.api_token or (path.read_text().strip() if path.exists() else None)


def _summaries_table(summaries: list[Any], title: str) -> Table:
    from sim.experiments.table_setting import HEADERS, summary_table

    table = Table(title=title, caption="NR/R: non-recoverable/recoverable failures per run; "
                                       "time: mean ± sd s of the runs placing all three objects")
    for h in HEADERS:
        table.add_column(h, justify="left" if h in ("experiment", "robot", "kitchen", "source", "fit") else "right")
    for row in summary_table(summaries):
        table.add_row(*row)
    return table


@experiment_app.command("list")
def experiment_list() -> None:
    """List the experiments: robot, kitchen, where the motion parameters come from."""
    from sim.experiments.table_setting import EXPERIMENTS

    table = Table(title="Table-setting experiments")
    for col in ("name", "robot", "kitchen", "source", "fit", "batch", "description"):
        table.add_column(col)
    for e in EXPERIMENTS.values():
        table.add_row(e.name, e.robot, e.kitchen, e.source, e.fit, e.batch or "", e.description)
    table.add_row("specialisation", "pr2", "robot_similar", "heuristics vs learned", "robot", "",
                  "general vs specialised plan, models trained on the robot's own runs "
                  "(--variant vr: on its VR-seeded runs)")
    table.add_row("ShapeGrasps", "panda_hand16", "grasp lab", "vr (simulated operator)", "", "",
                  "10 objects x 10 unseen orientations from VR demonstrations; ablations whole / line")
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
) -> None:
    """Run table-setting experiments (or the specialisation experiment) against the service and write
    their rows and summaries."""
    from sim.experiments.table_setting import EXPERIMENTS

    if all_rows == bool(names):
        _fail("expected experiment names or --all, got " + ("both" if names else "neither"), 2)
    names = list(EXPERIMENTS) if all_rows else list(names or [])
    if "ShapeGrasps" in names:
        from server.cli_shape_grasps import run_shape_grasps

        if len(names) > 1:
            _fail("expected ShapeGrasps alone, got " + " ".join(names), 2)
        run_shape_grasps(runs=runs or 10, ablation_runs=eval_runs if eval_runs != 25 else 5, jobs=jobs, seed=seed,
                         out_dir=out_dir or Path("results/shape_grasps"), url=url, token=token)
        return
    if "PredictiveGrasp" in names:  # the humanoid's grasps from teleoperation demonstrations (server/cli_motion.py)
        from server.cli_motion import run_predictive_grasp
        run_predictive_grasp(out_dir=out_dir or Path("results/predictive_grasp"), demos_dir=demos_dir, seed=seed,
                             jobs=jobs, retrain=retrain)
        return
    if "specialisation" in names:
        if len(names) > 1:
            _fail("expected specialisation alone, got " + " ".join(names), 2)
        _run_specialisation(runs=runs or 500, eval_runs=eval_runs, jobs=jobs, seed=seed,
                            out_dir=out_dir or Path("results/specialisation"), url=url, token=token,
                            skip_training=skip_training, variant=variant, source=specialised_source,
                            vr_prefixes=vr_prefix, log_eval=log_eval)
        return
    _run_table_setting(names, runs=runs or 100, jobs=jobs, seed=seed, out_dir=out_dir or Path("results/experiments"),
                       url=url, token=token, log=not no_log, gui=gui)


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


#: Tag prefix of the specialisation experiment's training episodes (what `kb learn --prefix` is given).
SPEC_TRAIN_PREFIX = "SpecTrain"
_HEATMAP_TITLE = "{}\nbase locations to grasp a cup from the front, right arm"


def _spec_progress(label: str, total: int) -> Any:
    return Progress(TextColumn(label), BarColumn(), TextColumn("{task.completed}/{task.total} runs"),
                    TimeRemainingColumn(), console=err, transient=True, disable=not _settings().progress)


def _spec_runs(label: str, run: Any, total: int) -> tuple[list[Any], float]:
    """``run(progress=...)`` under a progress bar; its rows and seconds."""
    t0 = time.perf_counter()
    with _spec_progress(label, total) as progress:
        task = progress.add_task(label, total=total)
        rows = run(progress=lambda done, _total: progress.update(task, completed=done))
    return rows, time.perf_counter() - t0


def _spec_heatmap(url: str, token: str | None, source: str, path: Path, title: str) -> Optional[Path]:
    """The base-location heatmap of ``source`` for the cup grasped from the front (right arm), or
    None with a note when the service has no answer (e.g. no learned model for that combination)."""
    import httpx

    from sim.experiments.specialisation import SpecialisationError
    from sim.experiments.specialisation_plot import base_distribution, plot_base_distribution

    headers = {"Authorization": f"Bearer {token}"} if token else {}
    try:
        with httpx.Client(base_url=url, headers=headers, timeout=120) as client:
            points = base_distribution(client, source, arm="right", grasp="front", samples=1000, seeds=(0, 1, 2))
    except SpecialisationError as e:
        err.print(f"no {path.name}: {e}", markup=False, highlight=False)
        return None
    return plot_base_distribution(points, path, title)


def _spec_table(summaries: list[Any], title: str) -> Table:
    from sim.experiments.specialisation import HEADERS, LEGEND, summary_table

    table = Table(title=title, caption=LEGEND)
    for h in HEADERS:
        table.add_column(h, justify="left" if h in ("plan", "source", "object") else "right")
    for row in summary_table(summaries):
        table.add_row(*row)
    return table


@dataclasses.dataclass
class _Spec:
    """One specialisation experiment's settings and what its steps collect."""

    runs: int
    eval_runs: int
    jobs: int
    seed: int
    out_dir: Path
    source: str
    variants: list[str]
    prefixes: dict[str, list[str]]
    models: dict[str, Path]
    configs: list[Any]
    log_prefix: Optional[str]
    timings: dict[str, float] = dataclasses.field(default_factory=dict)
    general: list[Any] = dataclasses.field(default_factory=list)
    unfitted: list[Any] = dataclasses.field(default_factory=list)
    specialised: dict[str, list[Any]] = dataclasses.field(default_factory=dict)
    models_used: dict[str, str] = dataclasses.field(default_factory=dict)

    @property
    def n_eval(self) -> int:
        """Evaluation runs per plan: per configuration and object."""
        return self.eval_runs * len(self.configs) * 3

    def evaluate(self, plan: str, src: str, service: str, key: str, tok: Optional[str], fit: str = "robot") -> list[Any]:
        """The evaluation rows of ``plan`` with source ``src`` (and ``fit``) at ``service``; times it as ``key``."""
        from sim.experiments.specialisation import run_evaluation

        rows, secs = _spec_runs(f"{plan} ({src})", lambda progress: run_evaluation(
            service, plans={plan: src}, configs=self.configs, runs=self.eval_runs, jobs=self.jobs, seed=self.seed,
            token=tok, log_prefix=self.log_prefix, progress=progress, fits={plan: fit}), self.n_eval)
        self.timings[f"{key}_s_per_run"] = secs / self.n_eval
        return rows


def _spec_setup(*, runs: int, eval_runs: int, jobs: int, seed: int, out_dir: Path, url: Optional[str],
                variant: str, source: str, vr_prefixes: Optional[List[str]], log_eval: bool) -> _Spec:
    """Check the options; the experiment's models directories, prefixes and configurations
    (written to ``configurations.json``)."""
    from sim.experiments.specialisation import configurations
    from sim.experiments.table_setting import EXPERIMENTS

    variants = {"heuristic": ["heuristic"], "vr": ["vr"], "both": ["heuristic", "vr"]}.get(variant)
    if variants is None:
        _fail(f"expected --variant heuristic, vr or both, got {variant!r}", 2)
    if source not in ("auto", "learned"):
        _fail(f"expected --specialised-source auto or learned, got {source!r}", 2)
    if url is not None and len(variants) != 1:
        _fail("expected one --variant with --url (the service there has one set of models), got both", 2)
    vr = list(vr_prefixes or [f"{e.name}_" for e in EXPERIMENTS.values() if e.source == "vr" and e.robot == "pr2"])
    base = _settings().models_path
    models = {"heuristic": base.with_name(f"{base.name}-specialisation"),
              "vr": base.with_name(f"{base.name}-specialisation-vr")}
    configs = configurations(seed)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "configurations.json").write_text(json.dumps([c.as_json() for c in configs], indent=1) + "\n")
    return _Spec(runs, eval_runs, jobs, seed, out_dir, source, variants,
                 {"heuristic": [f"{SPEC_TRAIN_PREFIX}_"], "vr": vr}, models, configs,
                 "SpecEval" if log_eval else None)


def _spec_remote(spec: _Spec, url: str, token: Optional[str]) -> None:
    """Evaluate both plans at the running service ``url`` (no training, no learning)."""
    import httpx

    from sim.experiments.table_setting import check_data

    token = token or _stored_token(_settings())
    with httpx.Client(base_url=url, timeout=60, headers={"Authorization": f"Bearer {token}"} if token else {}) as client:
        check_data(client, ["Pr2HrSim"])
    spec.general = spec.evaluate("general", "heuristics", url, "general", token)
    spec.unfitted = spec.evaluate("general-unfitted", "heuristics", url, "general_unfitted", token, fit="none")
    spec.specialised[spec.variants[0]] = spec.evaluate("specialised", spec.source, url, "specialised", token)
    _spec_heatmap(url, token, "heuristics", spec.out_dir / "base-heuristic-cup-front.png",
                  _HEATMAP_TITLE.format("general plan (heuristics)"))
    _spec_heatmap(url, token, "learned", spec.out_dir / f"base-learned{'-vr' if spec.variants[0] == 'vr' else ''}"
                  "-cup-front.png", _HEATMAP_TITLE.format("specialised plan (learned)"))


def _spec_general(spec: _Spec, skip_training: bool) -> None:
    """Over a local service: check the data, run the training (unless skipped) and the general plan."""
    import httpx

    from sim.experiments.specialisation import run_training, write_results
    from sim.experiments.table_setting import check_data

    vr = spec.prefixes["vr"]
    with _local_service(_settings()) as (service, tok):
        with httpx.Client(base_url=service, timeout=60) as client:
            check_data(client, ["Pr2HrSim"])  # the robot_similar kitchen
            if "vr" in spec.variants:
                ids = [e["id"] for e in client.get("/api/episodes").json()]
                if not any(i.startswith(p) for i in ids for p in vr):
                    _fail(f"expected robot episodes with a tag starting {' or '.join(vr)} for --variant "
                          "vr, found none (run `kb experiment run Pr2VrSim` first, e.g. with "
                          "`kb demo-data generate 3Var --ingest` before it)")
        if not skip_training:
            train, secs = _spec_runs("training", lambda progress: run_training(
                service, runs=spec.runs, jobs=spec.jobs, seed=spec.seed, token=tok, prefix=SPEC_TRAIN_PREFIX,
                progress=progress), spec.runs)
            spec.timings["training_s_per_run"] = secs / spec.runs
            write_results(train, spec.out_dir, "specialisation-training", title="Training runs (heuristics)")
            err.print(f"training: {spec.runs} runs in {secs:.1f} s, logged as {SPEC_TRAIN_PREFIX}_000…",
                      highlight=False)
        spec.general = spec.evaluate("general", "heuristics", service, "general", tok)
        spec.unfitted = spec.evaluate("general-unfitted", "heuristics", service, "general_unfitted", tok, fit="none")
        _spec_heatmap(service, tok, "heuristics", spec.out_dir / "base-heuristic-cup-front.png",
                      _HEATMAP_TITLE.format("general plan (heuristics)"))


def _spec_specialised(spec: _Spec) -> None:
    """Per variant: `kb learn` its models, then evaluate the specialised plan over a service started on them."""
    settings = _settings()
    for v in spec.variants:
        # `kb learn --prefix ... --models DIR`: the same code path as the command
        learn(prefix=spec.prefixes[v], models=spec.models[v], rules=0)
        spec.models_used[v] = str(spec.models[v])
        with _local_service(settings.model_copy(update={"models_dir": spec.models[v]})) as (service, tok):
            spec.specialised[v] = spec.evaluate("specialised", spec.source, service, f"specialised_{v}", tok)
            vr_tail = ("-vr", ", VR-seeded") if v == "vr" else ("", "")
            _spec_heatmap(service, tok, "learned", spec.out_dir / f"base-learned{vr_tail[0]}-cup-front.png",
                          _HEATMAP_TITLE.format(f"specialised plan (learned{vr_tail[1]})"))


def _spec_write(spec: _Spec) -> None:
    """Per variant: the general and its specialised rows as CSV, JSON and Markdown; the table printed."""
    from sim.experiments.specialisation import write_results

    runs, eval_runs, seed, source, prefixes = spec.runs, spec.eval_runs, spec.seed, spec.source, spec.prefixes
    commit, command = provenance()
    for v, rows in spec.specialised.items():
        name = "specialisation" if v == "heuristic" else "specialisation-vr"
        what = (f"{runs} heuristic training runs ({SPEC_TRAIN_PREFIX}_…)" if v == "heuristic"
                else f"the robot episodes {', '.join(p + '…' for p in prefixes[v])}")
        notes = [(f"Models trained on {what}; {len(spec.configs)} configurations × {eval_runs} run(s) of bowl and "
                  f"spoon (SinkArea → IslandArea) and cup (IslandArea → SinkArea) per plan; specialised source "
                  f"`{source}`; seed {seed}."),
                 "", (f"`kb experiment run specialisation --runs {runs} --eval-runs {eval_runs} --seed {seed}`"
                      if v == "heuristic" else
                      f"`kb experiment run specialisation --variant vr --skip-training --eval-runs {eval_runs} "
                      f"--seed {seed}` (after `kb experiment run {' '.join(p.rstrip('_') for p in prefixes[v])}`)")]
        summaries = write_results([*spec.general, *spec.unfitted, *rows], spec.out_dir, name,
                                  title="General vs specialised plan" + (" (VR-seeded models)" if v == "vr" else ""),
                                  notes=notes, extra={"variant": v, "source": source, "seed": seed,
                                                      "fit": {"general": "robot", "general-unfitted": "none",
                                                              "specialised": "robot"},
                                                      "commit": commit, "command": command,
                                                      "runs": {"training": runs,
                                                               "evaluation": spec.n_eval},
                                                      "eval_runs": eval_runs,
                                                      "prefixes": prefixes[v], "models": spec.models_used.get(v, ""),
                                                      "timings": spec.timings})
        out.print(_spec_table(summaries, f"General vs specialised plan ({v} models)"))


def _run_specialisation(*, runs: int, eval_runs: int, jobs: int, seed: int, out_dir: Path, url: Optional[str],
                        token: Optional[str], skip_training: bool, variant: str, source: str,
                        vr_prefixes: Optional[List[str]], log_eval: bool) -> None:
    """The specialisation experiment: training runs (logged) -> `kb learn` -> general vs specialised -> tables,
    heatmaps.

    Each variant's models go to their own directory beside the settings' models directory
    (``<models>-specialisation``, ``<models>-specialisation-vr``), and each is evaluated by a
    service started over it (the service reads its models directory at start). The general
    plan (heuristics) is run once and compared with each variant's specialised plan.
    """
    from sim.experiments.specialisation import SpecialisationError
    from sim.experiments.table_setting import ExperimentError
    from sim.robot.executive import close_worlds

    spec = _spec_setup(runs=runs, eval_runs=eval_runs, jobs=jobs, seed=seed, out_dir=out_dir, url=url,
                       variant=variant, source=source, vr_prefixes=vr_prefixes, log_eval=log_eval)
    try:
        if url is not None:
            _spec_remote(spec, url, token)
        else:
            _spec_general(spec, skip_training)
            _spec_specialised(spec)
    except (ExperimentError, SpecialisationError, ValueError) as e:
        _fail(str(e))
    finally:
        close_worlds()
    _spec_write(spec)
    err.print(f"wrote {spec.out_dir}: " + ", ".join(sorted(p.name for p in spec.out_dir.iterdir())), highlight=False)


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


def learn(
    prefix: Optional[List[str]] = typer.Option(None, "--prefix", help="Only robot episodes whose tag starts with "
                                                                      "this (repeatable); default all."),
    models: Optional[Path] = typer.Option(None, "--models", help="Model directory (default $KB_MODELS_DIR or "
                                                                  "<data-dir>/models)."),
    rules: int = typer.Option(8, help="Print the grasp model's strongest rules."),
) -> None:
    """(Re)train the grasp and base-location models from the robot's own episodes."""
    from learners.features import extract_logged_attempts
    from learners.store import ModelStore

    settings = _settings()
    try:
        memory = _memory()
        ids = [i.id for i in memory.episodes() if i.generation == "robot"
               and (not prefix or any(i.id.startswith(p) for p in prefix))]
        if not ids:
            _fail(f"expected robot episodes{' with a tag starting ' + ' or '.join(prefix) if prefix else ''} "
                  "in the memory, found none (run `kb experiment run ...` first)")
        t0 = time.perf_counter()
        logged = extract_logged_attempts(_engine(memory), ids)
    except KBError as e:
        _fail(str(e))
    attempts = [a.attempt for a in logged]
    store = ModelStore(models or settings.models_path)
    changed = store.update(attempts, grasp_records=[a.attempt for a in logged if a.phase == "fetch"])
    fetches = sum(1 for a in logged if a.phase == "fetch")
    out.print(f"{len(ids)} robot episodes: {fetches} fetch and {len(logged) - fetches} deliver attempts, "
              f"{sum(a.success for a in attempts)} successful; {len(changed)} models (re)trained in "
              f"{time.perf_counter() - t0:.1f} s into {store.directory}", highlight=False)
    table = Table(title="Models")
    for col in ("kind", "key", "version", "success", "failure"):
        table.add_column(col)
    for info in store.list():
        table.add_row(info.kind, info.key, str(info.version), str(info.counts.get("success", "")),
                      str(info.counts.get("failure", "")))
    out.print(table)
    if rules and any(i.kind == "grasp" for i in store.list()):
        for line in store.grasp_model().rules(top=rules):
            out.print(f"  {line}", highlight=False)
