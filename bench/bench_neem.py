"""Benchmark of the KnowRob-2 NEEM reader (kb.readers.neem) on a synthetic NEEM.

Writes, into a temporary directory, a NEEM whose ``tf/roslog/tf.bson`` holds ``--docs`` tf
documents shaped as KnowRob 2's tf logger writes them (a frame tree map -> odom -> base_link
-> gripper plus objects under the map and two under the gripper, one document per frame per
tick), then prints, best of ``--repeat``:

* the parsing floor: plain ``bson.decode_all`` of the same file (dicts only, nothing composed);
* ``read_neem``: documents read, composed into map-frame tracks, as tf documents/s (target
  >= 200,000);
* ``read_neem`` + ``Memory.ingest`` (the embedded pose store) as tf documents/s.

Usage: python bench/bench_neem.py [--docs 500000] [--objects 46] [--repeat 3]
"""
from __future__ import annotations

import argparse
import math
import sys
import tempfile
import time
from pathlib import Path

import bson
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from kb.memory import Memory  # noqa: E402
from kb.readers.neem import read_neem  # noqa: E402
from kb.settings import Settings  # noqa: E402

T0_MS = 1_700_000_000_000


def _frames(objects: int) -> list[tuple[str, str]]:
    """(parent, child) of every frame, parents first."""
    chain = [("map", "odom"), ("odom", "base_link"), ("base_link", "gripper")]
    held = [("gripper", "tool_a"), ("gripper", "tool_b")]
    return chain + held + [("map", f"object_{k:02d}") for k in range(objects)]


def write_neem(root: Path, docs: int, objects: int, seed: int = 0) -> Path:
    """Write the synthetic NEEM under ``root``; returns its directory."""
    rng = np.random.default_rng(seed)
    frames = _frames(objects)
    d = root / "synthetic_neem" / "tf" / "roslog"
    d.mkdir(parents=True)
    xyz = rng.normal(size=(docs, 3))
    yaw = rng.uniform(-math.pi, math.pi, size=docs)
    with open(d / "tf.bson", "wb") as f:
        for k in range(docs):
            parent, child = frames[k % len(frames)]
            stamp = bson.DatetimeMS(T0_MS + 10 * (k // len(frames)))
            f.write(bson.encode({
                "_id": bson.ObjectId(f"{k:024x}"),
                "header": {"seq": k, "stamp": stamp, "frame_id": parent},
                "child_frame_id": child,
                "transform": {"translation": {"x": float(xyz[k, 0]), "y": float(xyz[k, 1]), "z": float(xyz[k, 2])},
                              "rotation": {"x": 0.0, "y": 0.0, "z": math.sin(yaw[k] / 2), "w": math.cos(yaw[k] / 2)}},
                "__recorded": stamp, "__topic": "/tf",
            }))
    (d / "tf.metadata.json").write_text('{"options": {}, "indexes": [], "collectionName": "tf"}\n')
    return d.parent.parent


def _best(repeat: int, fn) -> float:
    best = math.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--docs", type=int, default=500_000)
    ap.add_argument("--objects", type=int, default=46)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        neem = write_neem(Path(tmp), args.docs, args.objects)
        tf = neem / "tf" / "roslog" / "tf.bson"
        size = tf.stat().st_size
        print(f"synthetic NEEM: {args.docs:,} tf documents, {len(_frames(args.objects))} frames, "
              f"{size / 1e6:.1f} MB, written in {time.perf_counter() - t0:.1f} s")
        floor = _best(args.repeat, lambda: bson.decode_all(tf.read_bytes()))
        episode = read_neem(neem)
        read = _best(args.repeat, lambda: read_neem(neem))
        counter = iter(range(10**6))

        def ingest() -> None:
            memory = Memory(Settings(data_dir=Path(tmp) / f"kb-{next(counter)}", _env_file=None))
            memory.ingest(read_neem(neem))

        both = _best(args.repeat, ingest)
    print(f"pose samples composed: {len(episode.poses):,} over {len(episode.poses.tracks)} tracks")
    print(f"baseline bson.decode_all (parsing floor): {args.docs / floor:12,.0f} tf documents/s  ({floor:.2f} s)")
    print(f"read_neem (tf -> map-frame tracks):      {args.docs / read:12,.0f} tf documents/s  ({read:.2f} s)"
          f"  target >= 200,000  {'ok' if args.docs / read >= 200_000 else 'MISSED'}")
    print(f"read_neem + Memory.ingest:               {args.docs / both:12,.0f} tf documents/s  ({both:.2f} s)")


if __name__ == "__main__":
    main()
