"""Benchmark of the simulated VR demonstrator: one episode and a small batch.

Prints, for one LikeReal episode (simulation and writing timed apart) and for a
batch of ``--episodes`` LikeReal episodes generated with ``--jobs`` workers: seconds
per episode, raw pose samples per second (actors and bones), MB written, and the
projected time of the full LikeReal batch (90 episodes) against its 10-minute target.

Usage: python bench/bench_demo.py [--dir /tmp/episodic-kb-demo] [--episodes 6] [--jobs 2]
"""
from __future__ import annotations

import argparse
import shutil
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bench.synth import ok  # noqa: E402
from sim.vr.batches import BATCHES, episode_seed, generate_batch, write_demonstration  # noqa: E402
from sim.vr.demonstrator import demonstrate  # noqa: E402

TARGET_LIKEREAL_S = 600.0
TARGET_EPISODE_S = 3.0


def _size_mb(path: Path) -> float:
    return sum(p.stat().st_size for p in path.rglob("*") if p.is_file()) / 1e6


def _samples(demo) -> int:
    """Raw pose samples the episode's ticks carry before delta encoding (actors + bones)."""
    n = len(demo.times)
    return sum(n * (1 + len(a.bones)) for a in demo.actors if not a.static)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dir", default="/tmp/episodic-kb-demo")
    ap.add_argument("--episodes", type=int, default=6, help="episodes of the small batch")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()
    out = Path(a.dir)
    shutil.rmtree(out, ignore_errors=True)

    tag = "LikeReal_vr_like_real_000"
    t0 = time.perf_counter()
    demo = demonstrate("vr_like_real", tag, episode_seed("LikeReal", "vr_like_real", 0, a.seed))
    t1 = time.perf_counter()
    log_dir = write_demonstration(demo, out / "one" / tag)
    t2 = time.perf_counter()
    mb = _size_mb(log_dir)
    print(f"one episode: {demo.end:.1f} s of demonstration, {len(demo.times)} ticks, {len(demo.events)} events; "
          f"simulate {t1 - t0:.2f} s + write {t2 - t1:.2f} s = {t2 - t0:.2f} s; {_samples(demo) / (t2 - t0):,.0f} samples/s; "
          f"{mb:.1f} MB [target <= {TARGET_EPISODE_S:g} s: {ok(t2 - t0 <= TARGET_EPISODE_S)}]")

    per_kitchen = a.episodes
    t0 = time.perf_counter()
    dirs = generate_batch("LikeReal", out / "batch", seed=a.seed, jobs=a.jobs, limit=per_kitchen)
    dt = time.perf_counter() - t0
    mb = _size_mb(out / "batch")
    s_per = dt / len(dirs)
    projected = s_per * BATCHES["LikeReal"].episodes
    print(f"batch of {len(dirs)} LikeReal episodes, jobs={a.jobs}: {dt:.2f} s, {s_per:.3f} s/episode, "
          f"{mb:.1f} MB ({mb / len(dirs):.2f} MB/episode, {mb / dt:.1f} MB/s)")
    print(f"projected LikeReal (90 episodes): {projected:.0f} s, {mb / len(dirs) * 90:.0f} MB "
          f"[target <= {TARGET_LIKEREAL_S:g} s: {ok(projected <= TARGET_LIKEREAL_S)}]")


if __name__ == "__main__":
    main()
