"""Benchmark of kb.readers.rawdata.read_raw_log on a synthetic legacy USemLog log.

Writes, into a temporary directory, a tab-indented concatenation of tick
documents shaped like RawData_RvYS.json (two hands with 17 bones each and
moving objects, all written every tick), reads it a few times and prints the
best samples/s and MB/s.

Usage: python bench/bench_rawdata.py [--seconds 30] [--rate 60] [--objects 20] [--repeat 3]
"""
from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from kb.readers.rawdata import read_raw_log  # noqa: E402

BONES = ["armature", "palm"] + [f"{f}_0{i}" for f in ("index", "middle", "ring", "pinky", "thumb") for i in (1, 2, 3)]


def _pose(rng: np.random.Generator) -> tuple[dict, dict]:
    # float32 values printed with 17 digits, as USemLog does.
    p = rng.normal(size=3).astype(np.float32)
    q = rng.normal(size=4)
    q = (q / np.linalg.norm(q)).astype(np.float32)
    pos = {k: float(v) for k, v in zip("xyz", p)}
    rot = {k: float(v) for k, v in zip("wxyz", q)}
    return pos, rot


def write_log(path: Path, seconds: float, rate: float, objects: int, seed: int = 0) -> int:
    """Write the synthetic log; returns its number of pose samples."""
    rng = np.random.default_rng(seed)
    samples = 0
    with path.open("w") as f:
        for tick in range(int(seconds * rate)):
            actors = []
            for hand, side in (("RightHand_uNGy", "r"), ("LeftHand_xyrY", "l")):
                pos, rot = _pose(rng)
                bones = []
                for b in BONES:
                    bp, br = _pose(rng)
                    bones.append({"name": f"{b}_{side}", "pos": bp, "rot": br})
                actors.append({"name": hand, "pos": pos, "rot": rot, "bones": bones})
            for k in range(objects):
                pos, rot = _pose(rng)
                actors.append({"name": f"Object{k}_abcd", "pos": pos, "rot": rot})
            samples += sum(1 + len(a.get("bones", [])) for a in actors)
            f.write(json.dumps({"timestamp": tick / rate, "actors": actors}, indent="\t"))
    return samples


def main() -> None:
    """Generate, read and report."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=30.0)
    parser.add_argument("--rate", type=float, default=60.0)
    parser.add_argument("--objects", type=int, default=20)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "RawData_bench.json"
        samples = write_log(path, args.seconds, args.rate, args.objects)
        size = path.stat().st_size
        best = float("inf")
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            table = read_raw_log(path)
            best = min(best, time.perf_counter() - t0)
        assert len(table) == samples, (len(table), samples)
        print(f"file: {size / 1e6:.1f} MB, {samples:,} samples, {len(table.tracks)} tracks")
        print(f"best of {args.repeat}: {best:.3f} s = {samples / best:,.0f} samples/s, {size / 1e6 / best:.1f} MB/s")


if __name__ == "__main__":
    main()
