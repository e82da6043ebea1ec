"""Where each robot's arms work: grasp success by base-to-object distance (the grasp_distance windows).

For pr2 and boxy in robot_similar, the table-setting objects are spawned on the SinkArea
(seeds 0..N-1, as the executive spawns them), the base is put in front of the counter at
a horizontal distance d from the object (and 0/±0.1 m to the side), facing the object,
and a top grasp is tried with either arm. Prints, per robot and object, the grasps that
succeeded out of the bases that were collision-free, per distance, and the window where
at least 80 % of the attempts succeeded: the ``grasp_distance`` [min, max] of
ontology/robots/<robot>.json (``grasp_distance(Min, Max)`` of robot_body/2) comes from
these numbers.

Usage: python bench/bench_reach.py [--seeds 4]
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from kb.pose import yaw_from_quaternion  # noqa: E402
from sim.robot import actions  # noqa: E402
from sim.robot.executive import spawn_on_sink  # noqa: E402
from sim.vr.kitchens import kitchen  # noqa: E402
from sim.robot.robots import Robot  # noqa: E402
from sim.robot.world import World  # noqa: E402

DISTANCES = (0.55, 0.60, 0.625, 0.65, 0.675, 0.70, 0.725, 0.75, 0.775, 0.80)
LATERAL = (-0.1, 0.0, 0.1)


def measure(robot_name: str, seeds: int) -> dict[str, dict[float, tuple[int, int]]]:
    """object -> distance -> (successful grasps, collision-free bases)."""
    w = World(kitchen("robot_similar"))
    robot = Robot(w, robot_name)
    sink = w.piece("SinkArea")
    yaw = yaw_from_quaternion(sink.pose()[3:])
    front = np.array([math.cos(yaw), math.sin(yaw)])
    side = np.array([-front[1], front[0]])
    out: dict[str, dict[float, tuple[int, int]]] = {}
    for seed in range(seeds):
        names = list(spawn_on_sink(w, seed))
        for name in names:
            for d in DISTANCES:
                for lat in LATERAL:
                    w.reset()
                    o = np.asarray(w.object_pose(name)[:2])
                    b = o + front * d + side * lat
                    ok, n = out.setdefault(name, {}).get(d, (0, 0))
                    if not actions.navigate(robot, w, (b[0], b[1], math.atan2(o[1] - b[1], o[0] - b[0]))).ok:
                        continue
                    n += 1
                    for arm in robot.arms:
                        if actions.grasp(robot, w, name, "top", arm).ok:
                            robot.release(arm)
                            ok += 1
                            break
                    out[name][d] = (ok, n)
    w.close()
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=4)
    args = ap.parse_args()
    print(f"top grasps that succeeded / collision-free bases, by distance (m), lateral {LATERAL}")
    for robot_name in ("pr2", "boxy"):
        table = measure(robot_name, args.seeds)
        print(f"\n{robot_name:5s} " + " ".join(f"{d:>6.3f}" for d in DISTANCES) + "   >=80% window")
        for name, row in table.items():
            cells = [row.get(d, (0, 0)) for d in DISTANCES]
            good = [d for d, (ok, n) in zip(DISTANCES, cells) if n and ok / n >= 0.8]
            window = f"{min(good):.3f}-{max(good):.3f}" if good else "none"
            print(f"{name:5s} " + " ".join(f"{ok:>2d}/{n:<3d}" for ok, n in cells) + f"   {window}")


if __name__ == "__main__":
    main()
