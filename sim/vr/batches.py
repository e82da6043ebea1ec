"""Batches of simulated VR episodes and their generation in a process pool.

Each episode is its own legacy USemLog LogDir::

    <out>/<batch>/<tag>/SemanticMap.owl
    <out>/<batch>/<tag>/Episodes/EventData_<tag>/EventData_<tag>.owl
    <out>/<batch>/<tag>/Episodes/RawData_<tag>.json

with ``tag = f"{batch}_{kitchen}_{n:03d}"`` (n from 0). An episode's seed derives
from the batch seed, the batch's seed stream, the kitchen and n, so 3VarThird
repeats exactly the first 10 episodes of each 3Var kitchen under its own tags.
Same seed ⇒ byte-identical files, whatever the number of workers.
"""
from __future__ import annotations

import hashlib
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from datetime import datetime, timedelta
from pathlib import Path
from typing import Callable, Optional

from sim.vr.demonstrator import TASK_CONTEXT, Demonstration, demonstrate
from sim.vr.kitchens import kitchen as kitchen_by_name, semantic_map_owl
from sim.vr.vrlog import event_data_text, raw_data_text

__all__ = ["Batch", "BATCHES", "episode_seed", "episode_tags", "generate_batch", "generate_episode",
           "run_episode", "write_demonstration"]


@dataclass(frozen=True)
class Batch:
    """A batch: ``episodes`` episodes in each of ``kitchens``.

    ``stream`` names the seed stream: batches sharing it share episode seeds.
    """

    name: str
    kitchens: tuple[str, ...]
    episodes: int
    left_handed: bool = False
    stream: str = ""


#: The batches of the table-setting experiments.
BATCHES: dict[str, Batch] = {b.name: b for b in (
    Batch("LikeReal", ("vr_like_real",), 90, False, "LikeReal"),
    Batch("3Var", ("vr_var1", "vr_var2", "vr_var3"), 30, False, "3Var"),
    Batch("3VarThird", ("vr_var1", "vr_var2", "vr_var3"), 10, False, "3Var"),
    Batch("LeftSide", ("vr_var1", "vr_var2", "vr_var3"), 3, True, "LeftSide"),
)}


def episode_seed(stream: str, kitchen_name: str, n: int, seed: int = 0) -> int:
    """The seed of episode ``n`` in ``kitchen_name`` of a seed stream (a 32-bit integer)."""
    digest = hashlib.sha256(f"{stream}|{kitchen_name}|{n}|{seed}".encode()).digest()
    return int.from_bytes(digest[:4], "big")


def episode_tags(name: str, limit: Optional[int] = None) -> list[tuple[str, str, int]]:
    """(tag, kitchen, n) of a batch's episodes, ``limit`` per kitchen at most."""
    batch = _batch(name)
    count = batch.episodes if limit is None else min(batch.episodes, limit)
    return [(f"{batch.name}_{k}_{n:03d}", k, n) for k in batch.kitchens for n in range(count)]


def _batch(name: str) -> Batch:
    try:
        return BATCHES[name]
    except KeyError:
        raise ValueError(f"expected a batch among {sorted(BATCHES)!r}, got {name!r}") from None


def _experiment_name(tag: str, seed: int) -> str:
    """``<tag>_<date>`` like the real logs' experiment names, the date derived from the seed."""
    offset = int.from_bytes(hashlib.sha256(f"{tag}|{seed}".encode()).digest()[:4], "big") % (2 * 365 * 86400)
    return f"{tag}_{(datetime(2018, 1, 1) + timedelta(seconds=offset)):%Y.%m.%d-%H.%M.%S}"


def write_demonstration(demo: Demonstration, log_dir: str | Path) -> Path:
    """Write a demonstration as a legacy USemLog LogDir; returns ``log_dir``."""
    log_dir = Path(log_dir)
    tag = demo.tag
    event_dir = log_dir / "Episodes" / f"EventData_{tag}"
    event_dir.mkdir(parents=True, exist_ok=True)
    seed = demo.summary.get("seed", 0)
    (event_dir / f"EventData_{tag}.owl").write_text(
        event_data_text(tag, demo.events, demo.individuals, demo.end, TASK_CONTEXT, _experiment_name(tag, seed)),
        encoding="utf-8")
    (log_dir / "Episodes" / f"RawData_{tag}.json").write_text(raw_data_text(demo.times, demo.actors), encoding="utf-8")
    furniture_names = {f.name for f in demo.kitchen.furniture}
    extra = tuple(e for e in demo.entities if e.name not in furniture_names)
    (log_dir / "SemanticMap.owl").write_text(semantic_map_owl(demo.kitchen, tag, extra), encoding="utf-8")
    return log_dir


def run_episode(kitchen_name: str, tag: str, seed: int, left_handed: bool = False,
                out_dir: str | Path = ".") -> tuple[Path, dict]:
    """Simulate and write one episode into ``<out_dir>/<tag>``; returns the LogDir and the
    demonstrator's summary (its choices: grasps, hands, faces, placements)."""
    kitchen_by_name(kitchen_name)
    demo = demonstrate(kitchen_name, tag, seed, left_handed)
    return write_demonstration(demo, Path(out_dir) / tag), demo.summary


def generate_episode(kitchen_name: str, tag: str, seed: int, left_handed: bool = False,
                     out_dir: str | Path = ".") -> Path:
    """Simulate and write one episode into ``<out_dir>/<tag>``; returns the LogDir."""
    return run_episode(kitchen_name, tag, seed, left_handed, out_dir)[0]


def _job(args: tuple) -> str:
    return str(generate_episode(*args))


def generate_batch(name: str, out_dir: Path, seed: int = 0, jobs: int = 2, limit: int | None = None,
                   progress: Callable[[int, int], None] | None = None) -> list[Path]:
    """Generate the episodes of batch ``name`` into ``<out_dir>/<name>/<tag>``.

    Parameters
    ----------
    seed : the batch seed; episode seeds derive from it (:func:`episode_seed`).
    jobs : worker processes (1 runs in this process).
    limit : at most this many episodes per kitchen.
    progress : called as ``progress(done, total)`` after each episode.

    Returns
    -------
    The episode LogDirs, in tag order.
    """
    batch = _batch(name)
    if jobs < 1:
        raise ValueError(f"expected jobs >= 1, got {jobs!r}")
    root = Path(out_dir) / batch.name
    work = [(k, tag, episode_seed(batch.stream, k, n, seed), batch.left_handed, root)
            for tag, k, n in episode_tags(name, limit)]
    total = len(work)
    done: list[Path] = []
    if jobs == 1 or total <= 1:
        for w in work:
            done.append(Path(_job(w)))
            if progress:
                progress(len(done), total)
        return done
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        for path in pool.map(_job, work):
            done.append(Path(path))
            if progress:
                progress(len(done), total)
    return done
