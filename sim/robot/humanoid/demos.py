"""The teleoperation demonstrations: 5 box positions x 3 approaches x 5 takes, as episodes.

Box positions lie on a 3 x 3 grid on the desk in front of the left shoulder
(:data:`POSITIONS`, x forward, y left, metres, map): the corners and the centre (``P1`` …
``P5``) are demonstrated; the four edge midpoints (``U1`` … ``U4``) lie between them and are
only used to test generalisation. Demonstration ``k`` of (position, approach) uses the seed
``seed + 1000 * i + k`` (i its index); a take in which the operator did not lift the box is
retaken with the next draw of the same generator, as a person would repeat it, and the
number of retakes is reported. Episode tags are ``Teleop_<position>_<approach>_<k>``.
"""
from __future__ import annotations

import json
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

from sim.robot.humanoid.body import HumanoidWorld
from sim.robot.humanoid.episode import write_episode
from sim.robot.humanoid.operator import APPROACHES, Recording, plan_demonstration, run_track

__all__ = ["POSITIONS", "TRAINED", "UNTRAINED", "TAKES", "demo_tag", "generate_demonstrations", "lifted",
           "record_demonstration"]

#: Box positions (x, y) on the desk, metres, map.
POSITIONS: dict[str, tuple[float, float]] = {
    "P1": (0.30, 0.12), "P2": (0.30, 0.32), "P3": (0.38, 0.22), "P4": (0.46, 0.12), "P5": (0.46, 0.32),
    "U1": (0.30, 0.22), "U2": (0.38, 0.12), "U3": (0.38, 0.32), "U4": (0.46, 0.22),
}
TRAINED = ("P1", "P2", "P3", "P4", "P5")
UNTRAINED = ("U1", "U2", "U3", "U4")
#: Demonstrations per (position, approach).
TAKES = 5
#: How high the box must be above its start (m) at the end, off the desk and in the hand.
LIFT_THRESHOLD = 0.03
MAX_RETAKES = 20


def demo_tag(position: str, approach: str, k: int) -> str:
    """The episode tag of demonstration ``k`` at ``position`` from ``approach``."""
    return f"Teleop_{position}_{approach}_{k}"


def lifted(rec: Recording) -> bool:
    """Whether the box ends lifted: above its start by :data:`LIFT_THRESHOLD`, off the desk, in the hand."""
    return bool(rec.box[-1, 2] - rec.box[0, 2] > LIFT_THRESHOLD and not rec.desk_contact[-1] and rec.hand_contact[-1])


def record_demonstration(world: HumanoidWorld, position: str, approach: str, seed: int) -> tuple[Recording, int]:
    """One successful take (and how many takes before it failed) at ``position`` from ``approach``."""
    rng = np.random.default_rng(seed)
    box = np.array(world.spec.box_pose_at(*POSITIONS[position]))
    for retakes in range(MAX_RETAKES):
        world.reset(box)
        rec = run_track(world, plan_demonstration(world, box, approach, rng), box)
        if lifted(rec):
            return rec, retakes
    raise RuntimeError(f"expected the operator to lift the box at {position} from {approach} within "
                       f"{MAX_RETAKES} takes, got none (seed {seed})")


def _group(args: tuple[str, str, int, int, str]) -> list[dict[str, Any]]:
    position, approach, index, seed, out = args
    rows = []
    with HumanoidWorld() as world:
        for k in range(TAKES):
            tag = demo_tag(position, approach, k)
            rec, retakes = record_demonstration(world, position, approach, seed + 1000 * index + k)
            write_episode(Path(out), tag, world.spec, rec, approach, position)
            rows.append({"tag": tag, "position": position, "approach": approach, "take": k, "retakes": retakes,
                         "frames": len(rec.times), "seed": seed + 1000 * index + k})
    return rows


def generate_demonstrations(out: Path, seed: int = 0, jobs: int = 2) -> dict[str, Any]:
    """Write the 75 demonstrations under ``out`` (one directory per episode) and ``out/demonstrations.json``."""
    out.mkdir(parents=True, exist_ok=True)
    tasks = [(p, a, i * len(APPROACHES) + j, seed, str(out))
             for i, p in enumerate(TRAINED) for j, a in enumerate(APPROACHES)]
    if jobs > 1:
        with ProcessPoolExecutor(jobs) as pool:
            groups = list(pool.map(_group, tasks))
    else:
        groups = [_group(t) for t in tasks]
    rows = [r for g in groups for r in g]
    summary = {"seed": seed, "demonstrations": len(rows), "retakes": sum(r["retakes"] for r in rows),
               "positions": {p: POSITIONS[p] for p in TRAINED}, "rows": rows,
               "note": "simulated operator (sim/robot/humanoid/operator.py), not a person"}
    (out / "demonstrations.json").write_text(json.dumps(summary, indent=1), encoding="utf-8")
    return summary
