"""Benchmark of the robot's PyBullet world and primitive actions.

Prints, for a PR2 in the robot_similar kitchen (DIRECT client, no GUI):

* world build time (kitchen + PR2 + bowl, cup, spoon) and ``World.reset()`` time;
* navigate / perceive / grasp / place timings, median and p90 over ``--repeat`` runs
  (each run: reset, navigate to the sink, perceive, grasp the bowl from the top,
  navigate to the table, place it);
* a scripted transport of bowl, cup and spoon from the SinkArea to the DiningTable with
  hand-chosen base poses, grasps, arms and placements (three trips), its wall time
  against the 5 s target of a whole table-setting run, and where each object ended.

Usage: python bench/bench_sim.py [--repeat 20] [--gui] [--json out.json]
"""
from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bench.synth import ok  # noqa: E402
from sim.robot import actions  # noqa: E402
from sim.vr.kitchens import kitchen  # noqa: E402
from sim.robot.robots import Robot  # noqa: E402
from sim.robot.world import World  # noqa: E402

TARGET_RUN_S = 5.0
TARGET_PRIMITIVE_MS = 50.0

#: (object class, (u, v, yaw) on the SinkArea, grasp, arm, (u, v, yaw) on the DiningTable).
PLAN = [
    ("Bowl", (0.12, -0.2, 0.0), "top", "left", (0.0, 0.12, 0.0)),
    ("Cup", (0.12, 0.2, 0.0), "top", "right", (-0.25, 0.2, 0.0)),
    ("Spoon", (0.15, 0.0, 0.0), "top", "left", (0.15, 0.2, math.pi / 2)),
]


def build(gui: bool = False) -> World:
    """robot_similar with a PR2 and the plan's objects on the SinkArea."""
    w = World(kitchen("robot_similar"), gui=gui)
    Robot(w, "pr2")
    for cls, (u, v, yaw), *_ in PLAN:
        w.spawn(cls, w.pose_on("SinkArea", cls, u, v, yaw))
    w.settle()
    return w


def base_poses(w: World, robot: Robot, gap: float = 0.12) -> tuple[tuple, tuple]:
    """Facing the sink's front and the table's seat side, ``gap`` metres off."""
    sink, table = w.piece("SinkArea"), w.piece("DiningTable")
    half = robot.spec.footprint[0] / 2
    at_sink = (sink.position[0] + sink.size[0] / 2 + half + gap, sink.position[1], math.pi)
    at_table = (table.position[0], table.position[1] + table.size[1] / 2 + half + gap, -math.pi / 2)
    return at_sink, at_table


def timed(f, *args):
    t0 = time.perf_counter()
    out = f(*args)
    return out, (time.perf_counter() - t0) * 1000


def summary(ts: list[float]) -> dict:
    return {"median_ms": statistics.median(ts), "p90_ms": float(np.percentile(ts, 90)), "max_ms": max(ts)}


def transport(w: World, robot: Robot) -> tuple[float, list[str]]:
    """The scripted three-trip transport; returns (wall seconds, one line per object)."""
    at_sink, at_table = base_poses(w, robot)
    lines = []
    t0 = time.perf_counter()
    for cls, _, grasp, arm, (u, v, yaw) in PLAN:
        name = cls.lower()
        target = w.pose_on("DiningTable", cls, u, v, yaw)
        steps = [("navigate", actions.navigate, (robot, w, at_sink)),
                 ("perceive", actions.perceive, (robot, w, name)),
                 ("grasp", actions.grasp, (robot, w, name, grasp, arm)),
                 ("park", actions.park_arms, (robot, w)),
                 ("navigate", actions.navigate, (robot, w, at_table)),
                 ("place", actions.place, (robot, w, name, target, arm)),
                 ("park", actions.park_arms, (robot, w))]
        failed = None
        for label, step, args in steps:
            result = step(*args)
            if result.failure is not None:
                failed = f"{label}: {result.failure.reason}"
                break
        support = w.supports(name)
        lines.append(f"{name:6s} {grasp}/{arm:5s} -> " + (failed or f"on {support.name if support else None} at "
                                                         f"{np.round(w.object_pose(name)[:3], 3).tolist()}"))
    return time.perf_counter() - t0, lines


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=20)
    ap.add_argument("--gui", action="store_true", help="open PyBullet's GUI (needs a display)")
    ap.add_argument("--json", help="also write the results to this file")
    a = ap.parse_args()
    gui = a.gui and bool(os.environ.get("DISPLAY"))
    if a.gui and not gui:
        print("no DISPLAY: running DIRECT")

    builds = []
    for _ in range(a.repeat):
        t0 = time.perf_counter()
        w = build()
        builds.append((time.perf_counter() - t0) * 1000)
        w.close()
    w = build(gui)
    robot = w.robots["pr2"]
    at_sink, at_table = base_poses(w, robot)
    bowl_on_table = w.pose_on("DiningTable", "Bowl", *PLAN[0][4])
    res: dict = {"build": summary(builds)}
    times: dict[str, list[float]] = {k: [] for k in ("reset", "navigate", "perceive", "grasp", "place")}
    fails: dict[str, int] = {k: 0 for k in times}
    for _ in range(a.repeat):
        for label, f, args in (("reset", w.reset, ()), ("navigate", actions.navigate, (robot, w, at_sink)),
                               ("perceive", actions.perceive, (robot, w, "bowl")),
                               ("grasp", actions.grasp, (robot, w, "bowl", "top", "left")),
                               ("navigate", actions.navigate, (robot, w, at_table)),
                               ("place", actions.place, (robot, w, "bowl", bowl_on_table, "left"))):
            out, ms = timed(f, *args)
            times[label].append(ms)
            if out is not None and out.failure is not None:
                fails[label] += 1
    for k, ts in times.items():
        res[k] = {**summary(ts), "failures": fails[k]}

    w.reset()
    wall, lines = transport(w, robot)
    res["transport_s"] = wall

    print(f"robot_similar, pr2, {a.repeat} repeats (ms: median / p90 / max)")
    for k in ("build", "reset", "navigate", "perceive", "grasp", "place"):
        r = res[k]
        mark = "" if k == "build" else f"  [{ok(r['median_ms'] <= TARGET_PRIMITIVE_MS)} <= {TARGET_PRIMITIVE_MS:g} ms]"
        failed = f"  failures {r['failures']}" if r.get("failures") else ""
        print(f"  {k:9s} {r['median_ms']:8.3f} / {r['p90_ms']:8.3f} / {r['max_ms']:8.3f}{mark}{failed}")
    print(f"transport bowl+cup+spoon sink -> table: {wall:.3f} s  [{ok(wall <= TARGET_RUN_S)} <= {TARGET_RUN_S:g} s]")
    for line in lines:
        print("  " + line)
    if a.json:
        Path(a.json).write_text(json.dumps(res, indent=1))
    w.close()


if __name__ == "__main__":
    main()
