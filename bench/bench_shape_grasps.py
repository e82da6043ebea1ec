"""Benchmark of one shape-grasp trial (DIRECT mode) and of the grasp-plan request.

Prints, measured in the same run:

* one whole trial's wall time (perceive, plan over HTTP, execute, lift, 10 s hold), median of
  ``--repeat`` trials of ``--object`` at seeded unseen yaws, against the 10 s target;
* the baseline: a plain ``stepSimulation`` loop of the same number of physics steps in the same
  world (robot, table, object; no perception, IK or control), so the trial's own overhead shows,
  and the same loop for the same simulated time at 240 Hz (the lab's earlier time step);
* the load average (the machine is shared: compare the trial with its baselines, not with 10 s alone);
* the plan request's wall time (``POST /api/grasps/plan``), median of the trials' requests,
  against the 1 s target, and the service's own timing breakdown of the last one.

Needs a service whose memory holds the ShapeGrasps demonstrations (``kb experiment run
ShapeGrasps`` ingests them into ``--data-dir``; then ``kb serve``).

Usage: python bench/bench_shape_grasps.py --url http://127.0.0.1:8000 [--object hammer] [--repeat 3]
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from kb.pose import quaternion_from_yaw  # noqa: E402
from sim.experiments.shape_grasps import test_yaws  # noqa: E402
from sim.robot.grasplab.trial import OBJECT_POSITION, PlanClient, run_trial  # noqa: E402
from sim.robot.grasplab.world import TIME_STEP, GraspLab, settle  # noqa: E402

TARGET_TRIAL_S, TARGET_PLAN_S = 10.0, 1.0


def baseline(name: str, yaw: float, steps: int, time_step: float = TIME_STEP) -> float:
    """Wall seconds of ``steps`` bare physics steps of ``time_step`` in a trial's world (built outside the timing)."""
    with GraspLab(robot=True) as lab:
        body = lab.add_object(name, [*OBJECT_POSITION, 0.002, *quaternion_from_yaw(yaw).tolist()])
        settle(lab, body)
        lab.p.setPhysicsEngineParameter(fixedTimeStep=time_step, physicsClientId=lab.client)
        t0 = time.perf_counter()
        for _ in range(steps):
            lab.p.stepSimulation(physicsClientId=lab.client)
        return time.perf_counter() - t0


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--url", required=True)
    ap.add_argument("--object", default="hammer")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--json", type=Path)
    args = ap.parse_args(argv)
    client = PlanClient(args.url)
    trials, plans, bases, old, ok = [], [], [], [], 0
    timings: dict[str, object] = {}
    for yaw, _ in test_yaws(args.object, args.repeat, args.seed):
        t0 = time.perf_counter()
        result = run_trial(args.object, yaw, client)
        trials.append(time.perf_counter() - t0)
        plans.append(client.seconds)
        ok += result.success
        timings = dict(result.plan.get("timings", {}))
        bases.append(baseline(args.object, yaw, int(round(result.sim_seconds / TIME_STEP))))
        old.append(baseline(args.object, yaw, int(round(result.sim_seconds * 240)), 1.0 / 240.0))
        print(f"  yaw {yaw:.3f}: trial {trials[-1]:.2f} s (sim {result.sim_seconds:.1f} s, success {result.success}), "
              f"plan {plans[-1]:.3f} s, bare step loop {bases[-1]:.2f} s ({1 / TIME_STEP:.0f} Hz), "
              f"{old[-1]:.2f} s (240 Hz)", flush=True)
    load = os.getloadavg()[0]
    out = {"object": args.object, "trials": len(trials), "successes": ok, "load_average_1min": load,
           "time_step_s": TIME_STEP, "trial_s_median": statistics.median(trials),
           "baseline_step_loop_s_median": statistics.median(bases),
           "baseline_step_loop_240hz_s_median": statistics.median(old),
           "plan_s_median": statistics.median(plans), "service_timings_last": timings}
    print(f"one trial (DIRECT): {out['trial_s_median']:.2f} s median "
          f"(target <= {TARGET_TRIAL_S:.0f} s: {'ok' if out['trial_s_median'] <= TARGET_TRIAL_S else 'MISSED'}); "
          f"baseline, the same steps bare: {out['baseline_step_loop_s_median']:.2f} s; the same simulated time "
          f"at 240 Hz bare: {out['baseline_step_loop_240hz_s_median']:.2f} s; load average {load:.1f}")
    print(f"plan request: {out['plan_s_median']:.3f} s median "
          f"(target <= {TARGET_PLAN_S:.0f} s: {'ok' if out['plan_s_median'] <= TARGET_PLAN_S else 'MISSED'}); "
          f"service timings {json.dumps(timings)}")
    if args.json:
        args.json.write_text(json.dumps(out, indent=1) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
