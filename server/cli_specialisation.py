"""The specialisation experiment behind ``kb experiment run specialisation``, and ``kb learn``.

``kb learn`` lives here because the experiment runs it between its training and its
evaluation; :mod:`server.cli` registers it on the ``kb`` root, and
:mod:`server.cli_experiments` hands the experiment's options to :func:`run_specialisation`.
"""
from __future__ import annotations

import dataclasses
import json
import time
from pathlib import Path
from typing import Any, List, Optional

import typer
from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn
from rich.table import Table

from kb.errors import KBError
from server._cli_common import _engine, _fail, _memory, _settings, err, out
from server._cli_common import _local_service, _stored_token
from server.cli_experiments import provenance

__all__ = ["SPEC_TRAIN_PREFIX", "learn", "run_specialisation"]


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


def run_specialisation(*, runs: int, eval_runs: int, jobs: int, seed: int, out_dir: Path, url: Optional[str],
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
