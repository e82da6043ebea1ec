"""``kb experiment run ShapeGrasps``: demonstrations generated and ingested, trials, results.

The CLI side of :mod:`sim.experiments.shape_grasps`: it ingests the simulated demonstrations
into the memory of ``--data-dir`` (as ``kb ingest`` does), starts the service over that memory
(unless ``--url`` names one, whose memory must hold them already: ``kb ingest <data
dir>/shape_grasp_demos``), runs the robot's practice grasps (posted to the memory as robot
episodes) and then the trials, each in ``jobs`` worker processes.
"""
from __future__ import annotations

import contextlib
import json
import subprocess
import sys
import time
from pathlib import Path
from typing import Any, Optional

from rich.table import Table

from server._cli_common import _fail, _settings, err, out

__all__ = ["run_shape_grasps"]


def _commit() -> str:
    try:
        head = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], capture_output=True,
                               text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return head + ("-dirty" if dirty else "")


def _summary_table(summary: dict[str, Any]) -> Table:
    table = Table(title="ShapeGrasps: success rate per object (method: cluster registration + DMP)")
    table.add_column("object")
    table.add_column("success", justify="right")
    for name, rate in summary["success"].items():
        table.add_row(name, f"{100 * rate:.0f} %")
    for name, rate in summary["ablations"].items():
        table.add_row(f"ablation: {name}", f"{100 * rate:.0f} %")
    return table


def _check_practice(url: str, token: Optional[str], recorded: list[str]) -> None:
    """Fail unless the memory behind ``url`` holds the episodes of the practice grasps ``recorded`` as done."""
    from sim.experiments.runner import client

    if not recorded:
        return
    with client(url, token) as c:
        r = c.get("/api/episodes")
    if r.status_code != 200:
        _fail(f"expected the episodes of {url} (HTTP 200), got HTTP {r.status_code}: {r.text[:200]}")
    missing = sorted(set(recorded) - {e["id"] for e in r.json()})
    if missing:
        _fail(f"expected the memory of {url} to hold the {len(recorded)} practice episodes recorded in practice.jsonl, "
              f"it lacks {len(missing)} (e.g. {missing[0]}); delete practice.jsonl and trials.jsonl to start over")


def run_shape_grasps(*, runs: int, ablation_runs: int, jobs: int, seed: int, out_dir: Path, url: Optional[str],
                     token: Optional[str], practice: int, demo_dir: Optional[Path] = None) -> None:
    """Generate and ingest the demonstrations, run ``practice`` grasps per object and the trials, write ``out_dir``."""
    from server.cli import ingest
    from server._cli_common import _local_service, _stored_token
    from sim.experiments.runner import run_tasks
    from sim.experiments.shape_grasps import (done_rows, generate_demonstrations, practice_tasks, run_one, run_practice,
                                              trial_tasks, write_results)

    settings = _settings()
    commit = _commit()  # the code the trials run (files written while they run do not change it)
    demo_dir = demo_dir or Path(settings.data_dir) / "shape_grasp_demos"
    t0 = time.perf_counter()
    records = generate_demonstrations(demo_dir, seed=seed, jobs=jobs)
    failed = [r["tag"] for r in records if not r["ok"]]
    if failed:
        err.print(f"demonstrations that did not lift their object in three attempts (left out): {failed}")
    err.print(f"{len(records)} demonstrations in {demo_dir} ({time.perf_counter() - t0:.0f} s)", highlight=False)
    out_dir.mkdir(parents=True, exist_ok=True)
    log, practice_log = out_dir / "trials.jsonl", out_dir / "practice.jsonl"
    drills = practice_tasks(practice, runs, seed, practice_log)
    tasks = trial_tasks(runs, seed, ablation_runs, log)
    err.print(f"{len(drills)} practice grasps and {len(tasks)} trials to run ({len(done_rows(practice_log))} and "
              f"{len(done_rows(log))} recorded in {out_dir} already)", highlight=False)
    with contextlib.ExitStack() as stack:
        if url is None:
            ingest([Path(r["path"]) for r in records if r["ok"]], convention="ros")
            url, token = stack.enter_context(_local_service(settings))
        elif token is None:
            token = _stored_token(settings)
        _check_practice(url, token, [t[3] for t in practice_tasks(practice, runs, seed, practice_log, done=True)])
        t1 = time.perf_counter()
        run_tasks(run_practice, drills, url, token=token, jobs=jobs)  # all of it before the first trial
        t2 = time.perf_counter()
        run_tasks(run_one, tasks, url, token=token, jobs=jobs)
    rows = done_rows(log)
    if not rows:
        _fail("expected trials to run, got none")
    plan_file = out_dir / "grasp_plan.json"
    captured = json.loads(plan_file.read_text(encoding="utf-8")) if plan_file.exists() else {}
    command = "kb experiment run ShapeGrasps " + " ".join(sys.argv[sys.argv.index("ShapeGrasps") + 1:]) \
        if "ShapeGrasps" in sys.argv else "kb experiment run ShapeGrasps"
    meta = {"experiment": "ShapeGrasps", "commit": commit, "command": command, "seed": seed,
            "runs_per_object": runs, "ablation_runs_per_object": ablation_runs, "practice_per_object": practice,
            "jobs": jobs, "practice_wall_seconds": round(t2 - t1, 1),
            "trials_wall_seconds": round(time.perf_counter() - t2, 1),
            "simulated": "the VR operator (grasp choices, motion, variability) and the whole world are simulated"}
    summary = write_results(rows, records, captured, out_dir, meta, done_rows(practice_log))
    err.print(f"wrote {out_dir}/shape_grasps.csv, table.md, summary.json, grasp.png", highlight=False)
    out.print(_summary_table(summary))
