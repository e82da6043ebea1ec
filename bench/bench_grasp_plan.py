"""One grasp plan (recognition, clustering, registration over all candidates, motion) against a baseline.

The baseline, measured in the same run over the same clouds: one plain nearest-neighbour pass,
i.e. for every candidate demonstration one k-d tree query of its cloud (centroid on the
current cloud's centroid, no rotation) against the current cloud — what a plan costs at least
when it looks at every candidate's points once.

Demonstrations: those of ``--data-dir`` (a memory with demonstrations, e.g. the ShapeGrasps
experiment's), else a synthetic set (tests/learners/shape_demos.py: three classes, ``--per-class``
demonstrations each), built in a temporary directory. Queries: every demonstration's own stored
cloud, planned against the other demonstrations (its own episode excluded), so the orientations
are unseen; the printed error is the grasp's position error against the demonstrated grasp of
that cloud. Also printed: the view classifier's leave-one-demonstration-out accuracy.

    .venv/bin/python bench/bench_grasp_plan.py [--data-dir D] [--per-class 4] [--json out.json]
"""
from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402


def synthetic_memory(root: Path, per_class: int) -> object:
    from kb.memory import Memory
    from kb.readers import discover, read_episode
    from kb.settings import Settings
    from learners.shape_grasp import load_hand
    from tests.learners.shape_demos import GRASPS, random_quaternion, write_demo

    hand = load_hand()
    grasps = {**GRASPS, "Wrench": (0.05, 0.0, 0.06, 0.0, 1.0, 0.0, 0.0)}
    rng = np.random.default_rng(7)
    k = 0
    for cls, grasp in grasps.items():
        for j in range(per_class):
            pose = [0.5, 0.1 * j, 0.8, *random_quaternion(rng)]
            write_demo(root / "logs", hand, f"{cls}B{j}", cls, pose, grasp, hand.preshape, [0.8] * 16, seed=k)
            k += 1
    mem = Memory(Settings(data_dir=root / "data", _env_file=None))
    for src in discover([root / "logs"]):
        mem.ingest(read_episode(src))
    return mem


def nearest_neighbour_pass(planner: object, points: np.ndarray, cls: str, exclude: str) -> float:
    from scipy.spatial import cKDTree

    tree = cKDTree(points)
    best = 0.0
    for d in planner.demos:  # type: ignore[attr-defined]
        if d.cls != cls or d.episode == exclude:
            continue
        moved = d.cloud - d.cloud.mean(axis=0) + points.mean(axis=0)
        dist, _ = tree.query(moved, k=1, distance_upper_bound=planner.tolerance)  # type: ignore[attr-defined]
        best = max(best, float(np.mean(np.isfinite(dist))))
    return best


def classifier_accuracy(planner: object) -> float:
    from learners.shape_grasp.recognise import ViewClassifier, cloud_size, view_from_png

    demos = planner.demos  # type: ignore[attr-defined]
    hits = total = 0
    for i, d in enumerate(demos):
        train = [(view_from_png(b), o.cls, cloud_size(o.cloud)) for j, o in enumerate(demos) if j != i for b in o.images]
        if not d.images or len({c for _, c, _ in train}) < 2:
            continue
        clf = ViewClassifier.fit([v for v, _, _ in train], [c for _, c, _ in train], [s for _, _, s in train])
        hits += clf.predict([view_from_png(b) for b in d.images], cloud_size(d.cloud))[0] == d.cls
        total += 1
    return hits / total if total else float("nan")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data-dir", type=Path)
    ap.add_argument("--per-class", type=int, default=4)
    ap.add_argument("--json", type=Path)
    args = ap.parse_args()
    from kb.memory import Memory
    from kb.pose import pose_compose
    from kb.settings import Settings
    from learners.shape_grasp import GraspPlanner

    tmp = tempfile.TemporaryDirectory()
    memory = (Memory(Settings(data_dir=args.data_dir, _env_file=None)) if args.data_dir
              else synthetic_memory(Path(tmp.name), args.per_class))
    planner = GraspPlanner(memory)  # type: ignore[arg-type]
    t = time.perf_counter()
    planner.refresh()
    print(f"demonstrations: {len(planner.demos)} of {len({d.cls for d in planner.demos})} classes, "
          f"read and clustered in {time.perf_counter() - t:.2f} s")
    first = planner.demos[0]
    t = time.perf_counter()
    planner.plan_stored(first.episode, first.obj)  # the process's first plan also imports the libraries
    print(f"first plan of the process (imports included, not counted below): {1000 * (time.perf_counter() - t):.0f} ms")
    rows: dict[str, list[float]] = {"clusters": [], "whole": [], "baseline": []}
    errors: dict[str, list[float]] = {"clusters": [], "whole": []}
    for d in planner.demos:
        points = np.asarray(memory.point_cloud(d.episode, d.obj), dtype=float)  # type: ignore[attr-defined]
        truth = pose_compose(list(d.object_pose), list(d.grasp))
        for mode in ("clusters", "whole"):
            t = time.perf_counter()
            plan = planner.plan_stored(d.episode, d.obj, registration=mode)
            rows[mode].append(time.perf_counter() - t)
            errors[mode].append(float(np.linalg.norm(np.asarray(plan.grasp_pose[:3]) - truth[:3])))
        t = time.perf_counter()
        nearest_neighbour_pass(planner, points, d.cls, d.episode)
        rows["baseline"].append(time.perf_counter() - t)
    out = {}
    for mode, ts in rows.items():
        out[mode] = {"median_s": statistics.median(ts), "max_s": max(ts), "plans": len(ts)}
        err = errors.get(mode)
        extra = (f", grasp within 1 cm: {sum(e < 0.01 for e in err)}/{len(err)}" if err else "")
        label = "one grasp plan, " + mode if mode != "baseline" else "baseline: one nearest-neighbour pass"
        print(f"{label:44s} median {1000 * out[mode]['median_s']:7.1f} ms  max {1000 * max(ts):7.1f} ms{extra}")
    acc = classifier_accuracy(planner)
    out["classifier_leave_one_out_accuracy"] = acc  # type: ignore[assignment]
    print(f"view classifier, leave-one-demonstration-out accuracy: {acc:.3f}")
    print(f"target: one plan <= 1 s: {'met' if out['clusters']['max_s'] <= 1.0 else 'NOT met'}")
    if args.json:
        args.json.write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
