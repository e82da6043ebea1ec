"""Benchmark of the predictive motion model (targets: training ≤ 10 min on 2 cores, one motion ≤ 1 s).

Reads the training demonstrations (53 of 75) from a memory that holds the teleoperation
episodes (``kb experiment run PredictiveGrasp`` writes and ingests them), then times, in the same
run, training the LSTM ensemble as the experiment does (``server.cli_motion.MEMBERS`` LSTMs with
the default settings, seeds from ``TRAIN_SEED``) beside the DMP baseline's "training" (imitating
every training demonstration's wrist path), and generating one whole motion with each (median of
``--repeat``; the ensemble's first call, which compiles, is reported apart).

Usage: nice -n 10 python bench/bench_motion.py --data-dir kb-data [--repeat 11]
"""
from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bench.synth import ok  # noqa: E402

TRAIN_TARGET_S = 600.0
GENERATE_TARGET_S = 1.0
BOX = [0.38, 0.22, 0.76, 0.0, 0.0, 0.0, 1.0]


def main() -> None:
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--data-dir", type=Path, required=True)
    ap.add_argument("--repeat", type=int, default=11)
    args = ap.parse_args()
    from kb.memory import Memory
    from kb.settings import Settings
    from learners.motion import baselines
    from learners.motion.dataset import read_demonstrations, split
    from learners.motion.ensemble import MotionEnsemble
    from learners.motion.model import TrainConfig
    from queries.engine import Engine
    from server.cli_motion import MEMBERS, TRAIN_SEED

    engine = Engine(Memory(Settings(data_dir=args.data_dir, _env_file=None)))
    try:
        train, _ = split(read_demonstrations(engine))
    finally:
        engine.close()
    print(f"{len(train)} training demonstrations, {os.cpu_count()} cores, load {os.getloadavg()[0]:.1f}")
    t0 = time.perf_counter()
    model = MotionEnsemble.fit(train, TrainConfig(seed=TRAIN_SEED), MEMBERS, origin=(0.0, 0.0, 0.72))
    lstm_train = time.perf_counter() - t0
    t0 = time.perf_counter()
    for d in train:
        baselines.dmp([d], d.box[0], d.approach)
    dmp_train = time.perf_counter() - t0
    print(f"training   {MEMBERS} LSTMs {lstm_train:7.1f} s   DMP baseline (imitate {len(train)} wrist paths) {dmp_train:6.2f} s   "
          f"{ok(lstm_train <= TRAIN_TARGET_S)} target ≤ {TRAIN_TARGET_S:.0f} s")
    t0 = time.perf_counter()
    model.generate(BOX, "above")
    first = time.perf_counter() - t0
    lstm, dmp = [], []
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        model.generate(BOX, "above")
        lstm.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        baselines.dmp(train, BOX, "above")
        dmp.append(time.perf_counter() - t0)
    med = statistics.median(lstm)
    print(f"generating {MEMBERS} LSTMs {1000 * med:7.1f} ms (first call {first:.2f} s, compiles)   DMP baseline "
          f"{1000 * statistics.median(dmp):6.1f} ms   {ok(med <= GENERATE_TARGET_S)} target ≤ {GENERATE_TARGET_S:.0f} s")


if __name__ == "__main__":
    main()
