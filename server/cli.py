"""The ``kb`` command line: ingest VR logs, list episodes, ask queries, open a REPL.

Errors print ``Error: …`` on stderr and exit 1 (2 for usage errors).
"""
from __future__ import annotations

import json
import sys
import time
from pathlib import Path
from typing import Any, List, Optional

import typer
from rich.progress import BarColumn, DownloadColumn, Progress, TextColumn, TimeRemainingColumn
from rich.table import Table

from kb.errors import KBError
from kb.settings import Settings
from queries.params import PARAMETERS
from server._cli_common import _check_names, _engine, _error_line, _fail, _memory, _settings, _State, err, out
from server.cli_experiments import experiment_app
from server.cli_specialisation import learn

__all__ = ["app", "main"]

app = typer.Typer(add_completion=False, no_args_is_help=True,
                  help="episodic-kb: an episodic memory of VR demonstrations and robot runs.")


@app.callback()
def _main(
    data_dir: Optional[Path] = typer.Option(None, "--data-dir", help="Memory directory (default $KB_DATA_DIR or ./kb-data)."),
) -> None:
    kw: dict[str, Any] = {}
    if data_dir is not None:
        kw["data_dir"] = data_dir
    _State.settings = Settings(**kw)


@app.command()
def ingest(
    paths: List[Path] = typer.Argument(..., help="EventData/SemanticMap/RawData files or folders holding them."),
    convention: str = typer.Option("ros", help="Raw pose values: 'ros' (metres, right-handed) or 'unreal' (cm, left-handed)."),
) -> None:
    """Read VR episode logs and store them (all-or-nothing per episode, re-ingest replaces)."""
    from kb.readers import discover, read_episode

    try:
        memory = _memory()
        sources = discover(paths)
    except KBError as e:
        _fail(str(e))
    table = Table(title="Ingested episodes")
    for col in ("episode", "generation", "events", "triples", "pose samples", "tracks", "duration s", "seconds"):
        table.add_column(col, justify="right" if col not in ("episode", "generation") else "left")
    failures = 0
    with Progress(TextColumn("{task.description}"), BarColumn(), DownloadColumn(), TimeRemainingColumn(),
                  console=err, transient=True, disable=not _settings().progress) as progress:
        for src in sources:
            size = sum(f.stat().st_size for f in src.files)
            task = progress.add_task(src.event_file.name, total=size)

            def report(done: int, total: int) -> None:
                progress.update(task, completed=done)

            t0 = time.perf_counter()
            try:
                ep = read_episode(src, convention=convention, progress=report)
                info = memory.ingest(ep)
            except (KBError, ValueError) as e:
                failures += 1
                progress.stop_task(task)
                _error_line(str(e))
                continue
            progress.update(task, completed=size)
            for warning in ep.warnings:
                err.print(f"Warning: {warning}", markup=False, highlight=False)
            table.add_row(info.id, info.generation, str(info.events), str(info.triples), str(info.samples),
                          str(info.tracks), f"{info.duration:.3f}", f"{time.perf_counter() - t0:.2f}")
    if table.row_count:
        out.print(table)
        _precompile(memory)
    if failures:
        raise typer.Exit(1)


def _precompile(memory: Any) -> None:
    """Write and compile the Prolog facts of the ingested episodes now, so the next start is warm."""
    from queries.engine import compile_qlf, qlf_is_fresh
    from queries.mirror import Mirror

    try:
        files = Mirror(memory).files()
        compile_qlf([f for f in files if not qlf_is_fresh(f)])
    except KBError as e:  # the memory is stored; the engine can still compile at start-up
        _error_line(f"could not precompile the Prolog facts ({e}); they are compiled on first use")


@app.command()
def episodes() -> None:
    """List stored episodes with duration and event counts."""
    try:
        memory = _memory()
    except KBError as e:
        _fail(str(e))
    table = Table(title=f"Episodes in {_settings().data_dir}")
    for col in ("episode", "generation", "duration s", "events", "by type", "pose samples"):
        table.add_column(col)
    for info in memory.episodes():
        types = ", ".join(f"{k} {v}" for k, v in info.event_types.items())
        table.add_row(info.id, info.generation, f"{info.duration:.3f}", str(info.events), types, str(info.samples))
    out.print(table)


@app.command()
def delete(episode: str = typer.Argument(..., help="Episode id or IRI.")) -> None:
    """Remove an episode from the memory."""
    try:
        info = _memory().delete(episode)
    except KBError as e:
        _fail(str(e))
    out.print(f"deleted {info.id}")


@app.command()
def verify() -> None:
    """Check the data dir against the checksums recorded at ingest; exit 1 if anything is wrong."""
    from kb.verify import verify_data_dir

    findings = verify_data_dir(Path(_settings().data_dir))
    for f in findings:
        out.print(str(f), markup=False, highlight=False)
    problems = sum(f.level == "problem" for f in findings)
    out.print(f"{len(findings)} checks, {problems} problems in {_settings().data_dir}", markup=False, highlight=False)
    if problems:
        raise typer.Exit(1)


@app.command()
def compact() -> None:
    """Compile the Prolog facts of every stored episode into one snapshot, which the next start loads faster."""
    from queries.mirror import Mirror
    from queries.snapshot import build

    try:
        t0 = time.perf_counter()
        files = Mirror(_memory()).files()[1:]  # the episodes' files: the TBox file, first, changes with them
        if not files:
            _fail("expected episodes to compact, the memory has none")
        snap = build(files[0].parent, files)
    except KBError as e:
        _fail(str(e))
    out.print(f"snapshot {snap.stem} of {len(snap.covers)} fact files in {time.perf_counter() - t0:.1f} s",
              markup=False, highlight=False)


@app.command()
def export(
    episode: str = typer.Argument(..., help="Episode id or IRI."),
    fmt: Optional[str] = typer.Option(None, "--format", help="turtle|trig|nquads|jsonld (graph; default turtle), "
                                                             "csv|parquet (with --poses; default csv)."),
    poses: bool = typer.Option(False, "--poses", help="Export the pose samples instead of the graph."),
    out_file: Optional[Path] = typer.Option(None, "--out", help="Write to this file instead of stdout."),
    out_dir: Optional[Path] = typer.Option(None, "--dir", help="Write <DIR>/<id>/ (graph.trig, poses, "
                                                               "episode.json), which `kb ingest` reads back."),
) -> None:
    """Export an episode's graph (RDF) or poses (CSV, Parquet), or both as a directory."""
    from kb.export import GRAPH_EXPORTS, POSE_EXPORTS, export_episode_dir, export_graph, export_poses

    offered = POSE_EXPORTS if (poses or out_dir) else GRAPH_EXPORTS
    fmt = fmt or next(iter(offered))
    if fmt not in offered:
        _fail(f"expected --format among {', '.join(offered)}, got {fmt!r}", 2)
    try:
        memory = _memory()
        if out_dir is not None:
            out.print(f"exported {export_episode_dir(memory, episode, out_dir, fmt)}")
            return
        data = export_poses(memory, episode, fmt) if poses else export_graph(memory, episode, fmt)
    except (KBError, ImportError) as e:
        _fail(str(e))
    if out_file is None:
        sys.stdout.buffer.write(data)
        sys.stdout.flush()
    else:
        out_file.write_bytes(data)


@app.command()
def query(
    goal: str = typer.Argument(..., help="A Prolog goal, e.g. \"occurs(E, Ev, S, T)\"."),
    as_json: bool = typer.Option(False, "--json", help="Print a JSON array of solutions."),
    limit: Optional[int] = typer.Option(None, help="At most this many solutions."),
) -> None:
    """Print all solutions of a goal.

    Every solution or an error: when more solutions remain beyond KB_QUERY_MAX_SOLUTIONS
    (without --limit) or a binding is longer than KB_QUERY_MAX_ANSWER_BYTES, nothing is
    printed and the command fails naming the setting to raise.
    """
    from server.format import format_solution

    try:
        engine = _engine(_memory())
        sols = engine.query(goal, limit=limit)
        sols.raise_if_truncated()
    except KBError as e:
        _fail(str(e))
    if as_json:
        sys.stdout.write(json.dumps([{k: v for k, v in s.items() if v is not None} for s in sols]) + "\n")
        return
    if not sols:
        out.print("false.", highlight=False)
        return
    for i, s in enumerate(sols):
        out.print(format_solution(s) + ("." if i == len(sols) - 1 else " ;"), markup=False, highlight=False)


@app.command()
def repl() -> None:
    """Interactive Prolog toplevel over the memory (line editing, history, help.)."""
    from server.repl import run_repl

    try:
        engine = _engine(_memory())
    except KBError as e:
        _fail(str(e))
    run_repl(engine, history=Path(_settings().data_dir) / ".kb_history")


@app.command()
def serve(
    host: Optional[str] = typer.Option(None, help="Address to bind (default $KB_HOST or 127.0.0.1)."),
    port: Optional[int] = typer.Option(None, help="Port (default $KB_PORT or 8000)."),
    workers: int = typer.Option(1, "--workers", min=1, max=64,
                                help="Service processes behind the port, over the one data directory."),
) -> None:
    """Run the HTTP service and browser console."""
    import uvicorn

    from server.app import create_app

    settings = _settings()
    updates: dict[str, Any] = {}
    if host is not None:
        updates["host"] = host
    if port is not None:
        updates["port"] = port
    settings = settings.model_copy(update=updates)
    if workers > 1:
        _serve_workers(settings, workers)
        return
    try:
        app_ = create_app(settings, announce=lambda msg: err.print(msg, markup=False, highlight=False))
    except KBError as e:
        _fail(str(e))
    out.print(f"episodic-kb console on http://{settings.host}:{settings.port}/ (API docs at /docs)")
    uvicorn.run(app_, host=settings.host, port=settings.port, log_level="warning")


def _serve_workers(settings: Settings, workers: int) -> None:
    """``kb serve --workers N``: the facts compiled and the token made once, then N processes (server/workers.py)."""
    import os

    import uvicorn

    from server.auth import load_or_create_token

    try:
        _precompile(_memory())  # once here, not raced by N processes at start-up
        token, created = load_or_create_token(Path(settings.data_dir), settings.api_token)
    except KBError as e:
        _fail(str(e))
    if created:
        err.print(f"Generated API token (stored in {Path(settings.data_dir) / 'api_token'}): {token}",
                  markup=False, highlight=False)
    os.environ.update({"KB_DATA_DIR": str(Path(settings.data_dir).resolve()), "KB_HOST": settings.host,
                       "KB_PORT": str(settings.port)})
    out.print(f"episodic-kb console on http://{settings.host}:{settings.port}/ (API docs at /docs), {workers} processes")
    uvicorn.run("server.workers:worker_app", factory=True, workers=workers, host=settings.host, port=settings.port,
                log_level="warning")


demo_data = typer.Typer(no_args_is_help=True, help="The simulated VR demonstrator: kitchens, batches, plots.")
app.add_typer(demo_data, name="demo-data")


@demo_data.command("generate")
def demo_generate(
    batches: List[str] = typer.Argument(..., help="Batches: LikeReal, 3Var, 3VarThird, LeftSide."),
    out_dir: Path = typer.Option(Path("demo-logs"), "--out", help="Where the episode LogDirs go (<out>/<batch>/<tag>)."),
    seed: int = typer.Option(0, help="Batch seed; the same seed writes the same files."),
    jobs: int = typer.Option(2, help="Worker processes."),
    limit: Optional[int] = typer.Option(None, help="At most this many episodes per kitchen."),
    ingest_too: bool = typer.Option(False, "--ingest", help="Ingest the episodes into the memory afterwards."),
) -> None:
    """Simulate people setting the table in VR kitchens and write their logs (EventData, RawData, SemanticMap)."""
    from sim.vr.batches import BATCHES, generate_batch

    _check_names("batches", batches, BATCHES)
    table = Table(title=f"Demonstrations in {out_dir}")
    for col in ("batch", "episodes", "MB", "seconds"):
        table.add_column(col, justify="left" if col == "batch" else "right")
    dirs: list[Path] = []
    for name in batches:
        t0 = time.perf_counter()
        with Progress(TextColumn(name), BarColumn(), TextColumn("{task.completed}/{task.total}"),
                      TimeRemainingColumn(), console=err, transient=True,
                      disable=not _settings().progress) as progress:
            task = progress.add_task(name, total=None)
            made = generate_batch(name, out_dir, seed=seed, jobs=jobs, limit=limit,
                                  progress=lambda done, total: progress.update(task, completed=done, total=total))
        size = sum(f.stat().st_size for d in made for f in d.rglob("*") if f.is_file())
        table.add_row(name, str(len(made)), f"{size / 1e6:.1f}", f"{time.perf_counter() - t0:.1f}")
        dirs.extend(made)
    out.print(table)
    if ingest_too:
        ingest(dirs, convention="ros")


@demo_data.command("kitchens")
def demo_kitchens(
    out_dir: Path = typer.Option(Path("demo-logs/kitchens"), "--out", help="Where <kitchen>/SemanticMap.owl go."),
    names: Optional[List[str]] = typer.Option(None, "--kitchen", help="Kitchens (default: the robot's two)."),
    ingest_too: bool = typer.Option(False, "--ingest", help="Ingest the maps as environments afterwards."),
) -> None:
    """Write the robot's kitchens (robot_similar, robot_modified) as semantic maps."""
    from sim.vr.kitchens import KITCHENS, write_kitchen_map

    chosen = list(names or ["robot_similar", "robot_modified"])
    _check_names("kitchens", chosen, KITCHENS)
    paths = [write_kitchen_map(KITCHENS[k], out_dir) for k in chosen]
    for p in paths:
        out.print(f"wrote {p}", highlight=False)
    if ingest_too:
        ingest(paths, convention="ros")


@demo_data.command("plot-placements")
def demo_plot_placements(
    out_file: Path = typer.Option(Path("spoon-placements.png"), "--out", help="PNG file to write."),
    batches: Optional[List[str]] = typer.Option(None, "--batch", help="Batches to compare (default 3Var, LeftSide)."),
    object_type: str = typer.Option("spoon", "--object", help="Object whose placements are drawn."),
) -> None:
    """Plot where people put an object relative to the bowl, per batch (the literature's spoon figure)."""
    from server.plots import placements_relative_to_reference, plot_placements

    chosen = list(batches or ["3Var", "LeftSide"])
    try:
        engine = _engine(_memory())
        series = [(b, placements_relative_to_reference(engine, object_type, b)) for b in chosen]
    except KBError as e:
        _fail(str(e))
    empty = [b for b, pts in series if not pts]
    if len(empty) == len(series):
        _fail(f"expected {object_type} placements in the batches {', '.join(chosen)}, got none (ingest them first)")
    path = plot_placements(series, out_file, object_type)
    for b, pts in series:
        if pts:
            lat = sorted(-p[1] for p in pts)
            out.print(f"{b}: {len(pts)} placements, median {lat[len(lat) // 2]:+.3f} m to the person's right of the bowl",
                      highlight=False)
    out.print(f"wrote {path}", highlight=False)


app.add_typer(experiment_app, name="experiment")
app.command()(learn)  # kb learn: in server.cli_specialisation, beside the experiment that runs it


@app.command()
def params(
    parameter: str = typer.Argument(..., help=", ".join(PARAMETERS)),
    object_type: str = typer.Option(..., "--object", help="Object type, e.g. bowl."),
    environment: str = typer.Option(..., "--env", help="The robot's environment, e.g. robot_similar."),
    robot: str = typer.Option("pr2", help="pr2 or boxy."),
    source: str = typer.Option("vr", help="vr, heuristics, learned or auto."),
    fit: str = typer.Option("robot", help="robot (the robot's reach and footprint applied) or none."),
    batch: Optional[str] = typer.Option(None, help="Only VR episodes of this batch."),
    top: int = typer.Option(5, help="Show this many candidates."),
    as_json: bool = typer.Option(False, "--json", help="Print all candidates as JSON."),
) -> None:
    """Ask for one motion parameter and print its ranked candidates."""
    from queries.params import motion_parameter

    try:
        cands = motion_parameter(_engine(_memory()), parameter, object_type, environment, robot=robot,
                                 source=source, fit=fit, batch=batch)
    except KBError as e:
        _fail(str(e))
    except ValueError as e:
        _fail(str(e), 2)
    if as_json:
        sys.stdout.write(json.dumps([c.as_json() for c in cands]) + "\n")
        return
    table = Table(title=f"{parameter} of {object_type} in {environment} ({source}, {len(cands)} candidates)")
    for col in ("rank", "value", "score", "evidence"):
        table.add_column(col)
    for c in cands[:top]:
        value = c.value if isinstance(c.value, str) else "[" + ", ".join(f"{v:.3f}" for v in c.value) + "]"
        table.add_row(str(c.rank), value, f"{c.score:.3f}", json.dumps(c.evidence) if isinstance(c.evidence, dict)
                      else c.evidence)
    out.print(table)


def main() -> None:
    """Console-script entry point."""
    try:
        app()
    except KBError as e:  # anything not translated by a command
        _error_line(str(e))
        sys.exit(1)


if __name__ == "__main__":
    main()
