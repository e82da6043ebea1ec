"""The predictive-grasp experiment: grasp motions generated over HTTP, played with real physics.

At each of 9 box positions (5 demonstrated, 4 between them, :data:`sim.robot.humanoid.demos.POSITIONS`)
x 3 approaches x 2 generations, every method (``lstm``, ``replay``, ``dmp``) is asked for a
whole motion (``POST /api/motions/generate``) and the humanoid plays it
(:func:`sim.robot.humanoid.execute.execute_frames`). Generation ``g`` puts the box down again
with a seeded offset (at most :data:`JITTER` m per axis, :data:`YAW_JITTER` rad) — the same
poses for every method. A run succeeds when the box ends lifted by more than 3 cm, off the desk
and in the hand (no constraint holds it). The tables follow the literature's Table III
(successes per position, trained vs untrained) and Table IV (distance from the robot against the
success rate, with Pearson's correlation).
"""
from __future__ import annotations

import csv
import json
import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import httpx
import numpy as np

from sim.robot.humanoid.body import HumanoidWorld
from sim.robot.humanoid.demos import POSITIONS, TRAINED, UNTRAINED
from sim.robot.humanoid.execute import execute_frames
from sim.robot.humanoid.operator import APPROACHES

__all__ = ["GENERATIONS", "METHODS", "Trial", "box_poses", "box_poses_keys", "plot_paths", "run_trials", "summarise",
           "tables_markdown", "write_results"]

METHODS = ("lstm", "replay", "dmp")
GENERATIONS = 2
JITTER = 0.005
YAW_JITTER = 0.05


@dataclass(frozen=True)
class Trial:
    """One played motion: where, how, by which method, and what happened (lift in metres)."""

    position: str
    trained: bool
    approach: str
    generation: int
    method: str
    distance: float
    box_x: float
    box_y: float
    success: bool
    lift: float


def box_poses(world: HumanoidWorld, seed: int) -> dict[tuple[str, str, int], list[float]]:
    """The box's pose per (position, approach, generation), drawn in that order from ``seed``."""
    rng = np.random.default_rng(seed)
    out = {}
    for p in (*TRAINED, *UNTRAINED):
        for a in APPROACHES:
            for g in range(GENERATIONS):
                dx, dy = rng.uniform(-JITTER, JITTER, 2)
                yaw = float(rng.uniform(-YAW_JITTER, YAW_JITTER))
                x, y = POSITIONS[p]
                out[(p, a, g)] = world.spec.box_pose_at(x + float(dx), y + float(dy), yaw)
    return out


def _trials_at(args: tuple[str, dict[str, str], int, tuple[str, ...], tuple[str, ...]]) -> tuple[list[Trial], dict[Any, Any]]:
    """The trials at the positions ``args[3]`` (one worker process: its own client and world)."""
    url, headers, seed, methods, positions = args
    trials, paths = [], {}
    with HumanoidWorld() as world, httpx.Client(base_url=url, headers=headers, timeout=300) as client:
        for (p, a, g), box in box_poses(world, seed).items():
            if p not in positions:
                continue
            for m in methods:
                r = client.post("/api/motions/generate", json={"box_pose": box, "approach": a, "method": m})
                if r.status_code != 200:
                    raise RuntimeError(f"expected 200 from /api/motions/generate ({m}, {p}, {a}), got "
                                       f"{r.status_code}: {r.text[:300]}")
                body = r.json()
                rec, ok = execute_frames(world, np.asarray(body["frames"], dtype=float), np.asarray(box), int(body["hz"]))
                if g == 0:
                    paths[(p, a, m)] = rec.parts[:, world.spec.parts.index("wrist_l"), :3]
                trials.append(Trial(p, p in TRAINED, a, g, m, round(math.hypot(box[0], box[1]), 4), round(box[0], 4),
                                    round(box[1], 4), bool(ok), round(float(rec.box[-1, 2] - rec.box[0, 2]), 4)))
    return trials, paths


def run_trials(url: str, headers: dict[str, str], seed: int = 0, methods: Sequence[str] = METHODS, jobs: int = 2,
               keep_paths: dict[tuple[str, str, str], np.ndarray] | None = None) -> list[Trial]:
    """Every trial of the experiment, asking the service at ``url`` for each motion; the positions are
    spread over ``jobs`` worker processes (the rows are the same for any number)."""
    from concurrent.futures import ProcessPoolExecutor

    order = (*TRAINED, *UNTRAINED)
    tasks = [(url, headers, seed, tuple(methods), order[i::jobs]) for i in range(max(1, jobs))]
    if jobs > 1:
        import multiprocessing

        with ProcessPoolExecutor(jobs, mp_context=multiprocessing.get_context("spawn")) as pool:
            results = list(pool.map(_trials_at, tasks))
    else:
        results = [_trials_at(t) for t in tasks]
    rank = {(p, a, g, m): i for i, (p, a, g, m) in enumerate(
        (p, a, g, m) for (p, a, g) in sorted(box_poses_keys(), key=lambda k: (order.index(k[0]), k[1:])) for m in methods)}
    trials = sorted((t for ts, _ in results for t in ts), key=lambda t: rank[(t.position, t.approach, t.generation, t.method)])
    if keep_paths is not None:
        for _, paths in results:
            keep_paths.update(paths)
    return trials


def box_poses_keys() -> list[tuple[str, str, int]]:
    """The (position, approach, generation) keys of :func:`box_poses`, in its order."""
    return [(p, a, g) for p in (*TRAINED, *UNTRAINED) for a in APPROACHES for g in range(GENERATIONS)]


def _rate(ts: Sequence[Trial]) -> float:
    return round(sum(t.success for t in ts) / len(ts), 4) if ts else 0.0


def summarise(trials: Sequence[Trial]) -> dict[str, Any]:
    """Success rates per method: overall, trained, untrained, per position, and the distance correlation."""
    out: dict[str, Any] = {}
    for m in sorted({t.method for t in trials}, key=METHODS.index):
        ts = [t for t in trials if t.method == m]
        per = {p: {"successes": sum(t.success for t in ts if t.position == p), "runs": sum(t.position == p for t in ts),
                   "distance": round(float(np.mean([t.distance for t in ts if t.position == p])), 4),
                   "trained": p in TRAINED} for p in (*TRAINED, *UNTRAINED)}
        rates = np.array([v["successes"] / v["runs"] for v in per.values()])
        dists = np.array([v["distance"] for v in per.values()])
        corr = float(np.corrcoef(dists, rates)[0, 1]) if rates.std() > 0 else None
        out[m] = {"overall": _rate(ts), "trained": _rate([t for t in ts if t.trained]),
                  "untrained": _rate([t for t in ts if not t.trained]), "runs": len(ts),
                  "per_position": per, "distance_correlation": None if corr is None else round(corr, 3),
                  "per_approach": {a: _rate([t for t in ts if t.approach == a]) for a in APPROACHES}}
    return out


def tables_markdown(summary: dict[str, Any]) -> str:
    """Table III (successes per position) and Table IV (distance against success) as Markdown."""
    methods = list(summary)
    head = "| position | trained | " + " | ".join(methods) + " |\n|---|---|" + "---|" * len(methods) + "\n"
    rows = []
    for p in (*TRAINED, *UNTRAINED):
        cells = [f"{summary[m]['per_position'][p]['successes']}/{summary[m]['per_position'][p]['runs']}" for m in methods]
        rows.append(f"| {p} | {'yes' if p in TRAINED else 'no'} | " + " | ".join(cells) + " |")
    for label in ("trained", "untrained", "overall"):
        rows.append(f"| **{label}** | | " + " | ".join(f"{100 * summary[m][label]:.1f} %" for m in methods) + " |")
    t3 = "Table III — successful grasps per box position (3 approaches x 2 generations)\n\n" + head + "\n".join(rows)
    head4 = "| position | distance (m) | " + " | ".join(methods) + " |\n|---|---|" + "---|" * len(methods) + "\n"
    order = sorted((*TRAINED, *UNTRAINED), key=lambda p: summary[methods[0]]["per_position"][p]["distance"])
    rows4 = [f"| {p} | {summary[methods[0]]['per_position'][p]['distance']:.3f} | " + " | ".join(
        f"{100 * summary[m]['per_position'][p]['successes'] / summary[m]['per_position'][p]['runs']:.0f} %"
        for m in methods) + " |" for p in order]
    rows4.append("| **correlation** | | " + " | ".join(str(summary[m]["distance_correlation"]) for m in methods) + " |")
    t4 = "Table IV — distance of the box from the robot (pelvis, horizontal) against the success rate\n\n" + head4
    return t3 + "\n\n" + t4 + "\n".join(rows4) + "\n"


def plot_paths(paths: dict[tuple[str, str, str], np.ndarray], demos: dict[str, np.ndarray], out: Path) -> Path:
    """Top-view figure: the generated left-wrist paths per method against the demonstrated ones."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(METHODS), figsize=(5 * len(METHODS), 4.5), sharex=True, sharey=True)
    for ax, m in zip(np.atleast_1d(axes), METHODS):
        for tag, path in demos.items():
            ax.plot(path[:, 1], path[:, 0], color="0.75", lw=0.8)
        for (p, a, mm), path in paths.items():
            if mm == m:
                ax.plot(path[:, 1], path[:, 0], lw=1.2, color="tab:blue" if p in TRAINED else "tab:red")
        for p, (x, y) in POSITIONS.items():
            ax.plot(y, x, "s", color="k" if p in TRAINED else "tab:red", ms=5)
        ax.set_title(f"{m}: played left-wrist paths (grey: demonstrations)")
        ax.set_xlabel("y (m, left)")
        ax.invert_xaxis()
    np.atleast_1d(axes)[0].set_ylabel("x (m, forward)")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def write_results(trials: Sequence[Trial], out_dir: Path, meta: dict[str, Any]) -> dict[str, Path]:
    """``trials.csv``, ``summary.json`` (with ``meta``: commit, command, seeds) and ``tables.md`` under ``out_dir``."""
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = {"csv": out_dir / "trials.csv", "summary": out_dir / "summary.json", "tables": out_dir / "tables.md"}
    with paths["csv"].open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(asdict(trials[0])))
        w.writeheader()
        w.writerows(asdict(t) for t in trials)
    summary = summarise(trials)
    paths["summary"].write_text(json.dumps({**meta, "runs": len(trials), "results": summary}, indent=1))
    paths["tables"].write_text(tables_markdown(summary))
    return paths
