"""``kb experiment run PredictiveGrasp``: demonstrations, training, then the grasp trials over HTTP.

1. If the memory holds no ``Teleop_`` episodes, the simulated operator records the 75
   demonstrations (:mod:`sim.robot.humanoid.demos`) into ``--demos`` and they are ingested as
   ``kb ingest`` does.
2. The training demonstrations (53 of 75, :func:`learners.motion.dataset.split`) are read back
   from the memory with ``bone_pose/5`` and ``actor_trajectory/5``, an ensemble of
   :data:`MEMBERS` LSTMs is trained (seeds :data:`TRAIN_SEED` onwards,
   :class:`learners.motion.ensemble.MotionEnsemble`) and stored as ``<models>/motion/lstm.json``
   (skipped when one is stored and ``--retrain`` is not given).
3. A local service answers ``POST /api/motions/generate``; the trials run
   (:mod:`sim.experiments.predictive_grasp`) and the results go to ``--out``.
"""
from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

from server._cli_common import _engine, _fail, _memory, _settings, err, out

__all__ = ["run_predictive_grasp"]

#: The first member's training seed; the ensemble's LSTMs have the seeds TRAIN_SEED .. TRAIN_SEED + MEMBERS - 1.
TRAIN_SEED = 1
#: LSTMs in the ensemble, their predicted changes averaged at every closed-loop step.
MEMBERS = 3


def _ensure_demonstrations(demos_dir: Path, seed: int, jobs: int) -> None:
    from kb.readers import discover, read_episode

    memory = _memory()
    if any(i.id.startswith("Teleop_") for i in memory.episodes()):
        return
    from sim.robot.humanoid.demos import generate_demonstrations

    t0 = time.perf_counter()
    summary = generate_demonstrations(demos_dir, seed=seed, jobs=jobs)
    err.print(f"{summary['demonstrations']} demonstrations ({summary['retakes']} retakes) in "
              f"{time.perf_counter() - t0:.0f} s into {demos_dir}", highlight=False)
    for src in discover([demos_dir]):  # as `kb ingest` reads and stores them
        memory.ingest(read_episode(src))


def _train(models: Path, retrain: bool) -> dict[str, Any]:
    from learners.motion.dataset import read_demonstrations, split
    from learners.motion.ensemble import MotionEnsemble
    from learners.motion.model import TrainConfig
    from learners.motion.store import DEFAULT_KEY, save_motion_model
    from learners.store import MOTION_KIND, ModelStore

    store = ModelStore(models)
    if store.path(MOTION_KIND, DEFAULT_KEY).exists() and not retrain:
        return {"trained": False}
    demos = read_demonstrations(_engine(_memory()))
    train, test = split(demos)
    t0 = time.perf_counter()
    config = TrainConfig(seed=TRAIN_SEED)
    model = MotionEnsemble.fit(train, config, MEMBERS, origin=_origin())
    seconds = time.perf_counter() - t0
    info = save_motion_model(store, model, train, extra={"test_episodes": sorted(d.tag for d in test),
                                                         "train_seconds": round(seconds, 1)})
    err.print(f"trained {MEMBERS} LSTMs on {len(train)} demonstrations in {seconds:.0f} s (final loss "
              f"{model.losses[-1]:.4f}) into {info.path}", highlight=False)
    return {"trained": True, "train_seconds": round(seconds, 1), "final_loss": model.losses[-1],
            "config": config.__dict__, "members": MEMBERS, "train": len(train), "test": len(test)}


def _origin() -> tuple[float, float, float]:
    from sim.robot.humanoid.body import load_spec

    x, y, z = load_spec().base_position
    return (x, y, z)


def run_predictive_grasp(*, out_dir: Path, demos_dir: Path, seed: int, jobs: int, retrain: bool) -> None:
    """The whole experiment (see the module docstring); prints Tables III and IV."""
    import httpx

    from server._cli_common import _local_service
    from sim.experiments.predictive_grasp import plot_paths, run_trials, tables_markdown, write_results

    settings = _settings()
    _ensure_demonstrations(demos_dir, seed, jobs)
    training = _train(settings.models_path, retrain)
    paths: dict[Any, Any] = {}
    t0 = time.perf_counter()
    with _local_service(settings) as (url, token):
        headers = {"Authorization": f"Bearer {token}"}
        httpx.post(f"{url}/api/motions/generate", headers=headers, timeout=600,  # warm the service's caches
                   json={"box_pose": [0.38, 0.22, 0.76, 0, 0, 0, 1], "approach": "above", "method": "dmp"})
        trials = run_trials(url, headers, seed=seed, jobs=jobs, keep_paths=paths)
    try:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        commit = "unknown"
    meta = {"experiment": "PredictiveGrasp", "commit": commit, "command": " ".join(["kb", *sys.argv[1:]]),
            "seeds": {"demonstrations": seed, "training": list(range(TRAIN_SEED, TRAIN_SEED + MEMBERS)),
                      "box_poses": seed},
            "training": training, "trial_seconds": round(time.perf_counter() - t0, 1),
            "note": "the operator and the humanoid are simulated (PyBullet); success = box lifted > 3 cm, "
                    "off the desk, in the hand at the end"}
    written = write_results(trials, out_dir, meta)
    demos = _demo_paths()
    plot_paths(paths, demos, out_dir / "paths.png")
    out.print(tables_markdown(json.loads(written["summary"].read_text())["results"]), highlight=False, markup=False)
    err.print("wrote " + ", ".join(str(p) for p in (*written.values(), out_dir / "paths.png")), highlight=False)


def _demo_paths() -> dict[str, Any]:
    from learners.motion.dataset import BONES, read_demonstrations

    k = BONES.index("wrist_l")
    return {d.tag: d.parts[:, k, :3] for d in read_demonstrations(_engine(_memory()))}
