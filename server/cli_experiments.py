"""The ``kb experiment`` commands (list, run, report; the specialisation experiment) and ``kb learn``.

``kb learn`` lives here because the specialisation experiment runs it between its training
and its evaluation; :mod:`server.cli` registers both on the ``kb`` root.
"""
from __future__ import annotations

import contextlib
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
    from sim.experiments import HEADERS, summary_table

    table = Table(title=title, caption="NR/R: non-recoverable/recoverable failures per run; "
                                       "time: mean ± sd s of the runs placing all three objects")
    for h in HEADERS:
        table.add_column(h, justify="left" if h in ("experiment", "robot", "kitchen", "source") else "right")
    for row in summary_table(summaries):
        table.add_row(*row)
    return table


@experiment_app.command("list")
def experiment_list() -> None:
    """List the experiments: robot, kitchen, where the motion parameters come from."""
    from sim.experiments import EXPERIMENTS

    table = Table(title="Table-setting experiments")
    for col in ("name", "robot", "kitchen", "source", "batch", "description"):
        table.add_column(col)
    for e in EXPERIMENTS.values():
        table.add_row(e.name, e.robot, e.kitchen, e.source, e.batch or "", e.description)
    table.add_row("specialisation", "pr2", "robot_similar", "heuristics vs learned", "",
                  "general vs specialised plan, models trained on the robot's own runs "
                  "(--variant vr: on its VR-seeded runs)")
    out.print(table)


@experiment_app.command("run")
def experiment_run(
    names: list[str] = typer.Argument(..., help="Experiments (kb experiment list), e.g. Pr2HrSim Pr2VrSim; "
                                                "or specialisation (alone)."),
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
                                  help="specialisation: runs per configuration and object of each plan."),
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
                                                  "one process).")
) -> None:
    """Run table-setting experiments (or the specialisation experiment) against the service and write
    their rows and summaries."""
    import httpx

    if "specialisation" in names:
        if len(names) > 1:
            _fail("expected specialisation alone, got " + " ".join(names), 2)
        _run_specialisation(runs=runs or 500, eval_runs=eval_runs, jobs=jobs, seed=seed,
                            out_dir=out_dir or Path("results/specialisation"), url=url, token=token,
                            skip_training=skip_training, variant=variant, source=specialised_source,
                            vr_prefixes=vr_prefix, log_eval=log_eval)
        return
    runs = runs or 100
    out_dir = out_dir or Path("results/experiments")

    from sim.executive import close_worlds
    from sim.experiments import (
        EXPERIMENTS,
        ExperimentError,
        check_data,
        result_paths,
        run_experiment,
        write_results,
    )

    _check_names("experiments", names, EXPERIMENTS)
    settings = _settings()
    summaries = []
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
                with Progress(TextColumn(name), BarColumn(), TextColumn("{task.completed}/{task.total} runs"),
                              TimeRemainingColumn(), console=err, transient=True,
                              disable=not settings.progress) as progress:
                    task = progress.add_task(name, total=runs)
                    rows = run_experiment(name, url, runs=runs, jobs=jobs, seed=seed, token=token, log=not no_log,
                                          gui=gui,
                                          check=False,
                                          progress=lambda done, total, task=task: progress.update(task, completed=done))
                summaries.append(write_results(rows, out_dir))
                err.print(f"{name}: {runs} runs in {time.perf_counter() - t0:.1f} s; wrote "
                          + ", ".join(str(p) for p in result_paths(out_dir, name).values()), highlight=False)
        except (ExperimentError, ValueError) as e:
            _fail(str(e))
        finally:
            close_worlds()
    out.print(_summaries_table(summaries, f"Table setting, {runs} runs per experiment"))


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

    from sim.specialisation import SpecialisationError, base_distribution, plot_base_distribution

    headers = {"Authorization": f"Bearer {token}"} if token else {}
    try:
        with httpx.Client(base_url=url, headers=headers, timeout=120) as client:
            points = base_distribution(client, source, arm="right", grasp="front", samples=1000, seeds=(0, 1, 2))
    except SpecialisationError as e:
        err.print(f"no {path.name}: {e}", markup=False, highlight=False)
        return None
    return plot_base_distribution(points, path, title)


def _spec_table(summaries: list[Any], title: str) -> Table:
    from sim.specialisation import HEADERS, LEGEND, summary_table

    table = Table(title=title, caption=LEGEND)
    for h in HEADERS:
        table.add_column(h, justify="left" if h in ("plan", "source", "object") else "right")
    for row in summary_table(summaries):
        table.add_row(*row)
    return table


def _run_specialisation(*, runs: int, eval_runs: int, jobs: int, seed: int, out_dir: Path, url: Optional[str],
                        token: Optional[str], skip_training: bool, variant: str, source: str,
                        vr_prefixes: Optional[List[str]], log_eval: bool) -> None:
    """The specialisation experiment: logged training runs -> `kb learn` -> general vs specialised -> tables, heatmaps.

    Each variant's models go to their own directory beside the settings' models directory
    (``<models>-specialisation``, ``<models>-specialisation-vr``), and each is evaluated by a
    service started over it (the service reads its models directory at start). The general
    plan (heuristics) is run once and compared with each variant's specialised plan.
    """
    import httpx

    from sim.executive import close_worlds
    from sim.experiments import EXPERIMENTS, ExperimentError, check_data
    from sim.specialisation import SpecialisationError, configurations, run_evaluation, run_training, write_results

    variants = {"heuristic": ["heuristic"], "vr": ["vr"], "both": ["heuristic", "vr"]}.get(variant)
    if variants is None:
        _fail(f"expected --variant heuristic, vr or both, got {variant!r}", 2)
    if source not in ("auto", "learned"):
        _fail(f"expected --specialised-source auto or learned, got {source!r}", 2)
    if url is not None and len(variants) != 1:
        _fail("expected one --variant with --url (the service there has one set of models), got both", 2)
    settings = _settings()
    vr = list(vr_prefixes or [f"{e.name}_" for e in EXPERIMENTS.values() if e.source == "vr" and e.robot == "pr2"])
    prefixes = {"heuristic": [f"{SPEC_TRAIN_PREFIX}_"], "vr": vr}
    base = settings.models_path
    models = {"heuristic": base.with_name(f"{base.name}-specialisation"),
              "vr": base.with_name(f"{base.name}-specialisation-vr")}
    configs = configurations(seed)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "configurations.json").write_text(json.dumps([c.as_json() for c in configs], indent=1) + "\n")
    log_prefix = "SpecEval" if log_eval else None
    timings: dict[str, float] = {}
    n_eval = eval_runs * len(configs) * 3

    def evaluate(plan: str, src: str, service: str, key: str, tok: Optional[str]) -> list[Any]:
        rows, secs = _spec_runs(f"{plan} ({src})", lambda progress: run_evaluation(
            service, plans={plan: src}, configs=configs, runs=eval_runs, jobs=jobs, seed=seed, token=tok,
            log_prefix=log_prefix, progress=progress), n_eval)
        timings[f"{key}_s_per_run"] = secs / n_eval
        return rows

    general: list[Any] = []
    specialised: dict[str, list[Any]] = {}
    models_used: dict[str, str] = {}
    try:
        if url is not None:  # evaluate the running service only
            token = token or _stored_token(settings)
            with httpx.Client(base_url=url, timeout=60,
                              headers={"Authorization": f"Bearer {token}"} if token else {}) as client:
                check_data(client, ["Pr2HrSim"])
            general = evaluate("general", "heuristics", url, "general", token)
            specialised[variants[0]] = evaluate("specialised", source, url, "specialised", token)
            _spec_heatmap(url, token, "heuristics", out_dir / "base-heuristic-cup-front.png",
                          _HEATMAP_TITLE.format("general plan (heuristics)"))
            _spec_heatmap(url, token, "learned", out_dir / f"base-learned{'-vr' if variants[0] == 'vr' else ''}"
                          "-cup-front.png", _HEATMAP_TITLE.format("specialised plan (learned)"))
        else:
            with _local_service(settings) as (service, tok):
                with httpx.Client(base_url=service, timeout=60) as client:
                    check_data(client, ["Pr2HrSim"])  # the robot_similar kitchen
                    if "vr" in variants:
                        ids = [e["id"] for e in client.get("/api/episodes").json()]
                        if not any(i.startswith(p) for i in ids for p in vr):
                            _fail(f"expected robot episodes with a tag starting {' or '.join(vr)} for --variant "
                                  "vr, found none (run `kb experiment run Pr2VrSim` first, e.g. with "
                                  "`kb demo-data generate 3Var --ingest` before it)")
                if not skip_training:
                    train, secs = _spec_runs("training", lambda progress: run_training(
                        service, runs=runs, jobs=jobs, seed=seed, token=tok, prefix=SPEC_TRAIN_PREFIX,
                        progress=progress), runs)
                    timings["training_s_per_run"] = secs / runs
                    write_results(train, out_dir, "specialisation-training", title="Training runs (heuristics)")
                    err.print(f"training: {runs} runs in {secs:.1f} s, logged as {SPEC_TRAIN_PREFIX}_000…",
                              highlight=False)
                general = evaluate("general", "heuristics", service, "general", tok)
                _spec_heatmap(service, tok, "heuristics", out_dir / "base-heuristic-cup-front.png",
                              _HEATMAP_TITLE.format("general plan (heuristics)"))
            for v in variants:
                # `kb learn --prefix ... --models DIR`: the same code path as the command
                learn(prefix=prefixes[v], models=models[v], rules=0)
                models_used[v] = str(models[v])
                with _local_service(settings.model_copy(update={"models_dir": models[v]})) as (service, tok):
                    specialised[v] = evaluate("specialised", source, service, f"specialised_{v}", tok)
                    vr_tail = ("-vr", ", VR-seeded") if v == "vr" else ("", "")
                    _spec_heatmap(service, tok, "learned", out_dir / f"base-learned{vr_tail[0]}-cup-front.png",
                                  _HEATMAP_TITLE.format(f"specialised plan (learned{vr_tail[1]})"))
    except (ExperimentError, SpecialisationError, ValueError) as e:
        _fail(str(e))
    finally:
        close_worlds()
    for v, rows in specialised.items():
        name = "specialisation" if v == "heuristic" else "specialisation-vr"
        what = (f"{runs} heuristic training runs ({SPEC_TRAIN_PREFIX}_…)" if v == "heuristic"
                else f"the robot episodes {', '.join(p + '…' for p in prefixes[v])}")
        notes = [(f"Models trained on {what}; {len(configs)} configurations × {eval_runs} run(s) of bowl and "
                  f"spoon (SinkArea → IslandArea) and cup (IslandArea → SinkArea) per plan; specialised source "
                  f"`{source}`; seed {seed}."),
                 "", (f"`kb experiment run specialisation --runs {runs} --eval-runs {eval_runs} --seed {seed}`"
                      if v == "heuristic" else
                      f"`kb experiment run specialisation --variant vr --skip-training --eval-runs {eval_runs} "
                      f"--seed {seed}` (after `kb experiment run {' '.join(p.rstrip('_') for p in prefixes[v])}`)")]
        summaries = write_results([*general, *rows], out_dir, name,
                                  title="General vs specialised plan" + (" (VR-seeded models)" if v == "vr" else ""),
                                  notes=notes, extra={"variant": v, "source": source, "seed": seed,
                                                      "training_runs": runs, "eval_runs": eval_runs,
                                                      "prefixes": prefixes[v], "models": models_used.get(v, ""),
                                                      "timings": timings})
        out.print(_spec_table(summaries, f"General vs specialised plan ({v} models)"))
    err.print(f"wrote {out_dir}: " + ", ".join(sorted(p.name for p in out_dir.iterdir())), highlight=False)


@experiment_app.command("report")
def experiment_report(
    out_dir: Path = typer.Option(Path("results/experiments"), "--out", help="Where the experiments' results are."),
) -> None:
    """Print all experiment summaries side by side; write summary.md and experiments.png beside them."""
    from sim.experiments import (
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
