"""The ShapeGrasps experiment: the Panda + 16-DoF hand grasps ten objects in unseen orientations.

1. Demonstrations (SIMULATED VR operator, :mod:`sim.robot.grasplab.operator`): per object
   :data:`DEMOS_PER_OBJECT` episodes with the object standing at the yaws of :func:`demo_yaws`,
   written by :func:`generate_demonstrations` (the caller ingests them with ``kb ingest``). A
   demonstration that does not lift its object is redone with the next seed (the operator tries
   again), at most three times; every attempt is recorded.
2. Practice: per object ``practice`` grasps of the robot's own (:func:`practice_tasks`), the k-th
   beside the k-th demonstrated yaw (:func:`practice_yaws`), at least :data:`MIN_UNSEEN_DEG` from
   every demonstrated orientation and (where they leave room) every trial one, planned from the
   demonstrations alone
   (``experience=false``); each is posted to the memory as a robot episode
   (:mod:`sim.robot.grasplab.triallog`: which demonstration it carried, whether it held). They
   all end before the first trial.
3. Trials: per object ``runs`` yaws drawn from a seeded generator, each at least
   :data:`MIN_UNSEEN_DEG` away from every demonstrated orientation (the minimum angular distance
   is reported per trial); each trial asks ``POST /api/grasps/plan`` and executes the plan
   (:func:`sim.robot.grasplab.trial.run_trial`). The memory (demonstrations and practice) does
   not change while they run.
4. Ablations: the same yaws (the first ``ablation_runs`` per object) with ``registration=whole``,
   with ``motion=line`` and without the practice (``experience=false``), run beside the method's
   trial of each yaw (:func:`trial_tasks`).

Each trial's row is appended to ``results/shape_grasps/trials.jsonl`` (a practice grasp's to
``practice.jsonl``) when it ends; a rerun skips the trials recorded there (delete them to start
over). Results (:func:`write_results`):
``results/shape_grasps/shape_grasps.csv`` (one row per trial),
``table.md`` (per object, like the literature's Table 1), ``summary.json`` (commit, command,
seed, runs, rates, timings) and ``grasp.png`` (one predicted grasp on its cloud).
"""
from __future__ import annotations

import csv
import json
import math
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Sequence

import numpy as np

if TYPE_CHECKING:
    from sim.robot.grasplab.trial import TrialResult

__all__ = ["DEMOS_PER_OBJECT", "MIN_UNSEEN_DEG", "PRACTICE_PER_OBJECT", "VARIANTS", "demo_yaws", "test_yaws",
           "practice_yaws", "generate_demonstrations", "TrialRow", "run_one", "run_practice", "trial_tasks", "practice_tasks",
           "write_results", "LITERATURE", "task_key", "done_rows"]

DEMOS_PER_OBJECT = 4
MIN_UNSEEN_DEG = 10.0
#: The robot's practice grasps per object unless the command says otherwise.
PRACTICE_PER_OBJECT = 4
#: The literature's Table 1 success rates (per object, overall).
LITERATURE = {"overall": 0.97, "cup": 0.90, "scissors": 0.80}
#: (registration, motion, experience, heading): the method first, then its ablations.
VARIANTS = (("clusters", "dmp", True, "clusters + DMP (the method)"),
            ("whole", "dmp", True, "whole-cloud registration"),
            ("clusters", "line", True, "straight-line approach"),
            ("clusters", "dmp", False, "without the practice"))


def demo_yaws(name: str) -> list[float]:
    """The demonstrated yaws of object ``name`` (rad): a quarter turn apart, offset per object."""
    from sim.robot.grasplab.world import object_names

    offset = 0.35 + 0.11 * object_names().index(name)
    return [round((offset + k * math.pi / 2) % (2 * math.pi), 4) for k in range(DEMOS_PER_OBJECT)]


def _yaw_distance(a: float, b: float) -> float:
    d = abs(a - b) % (2 * math.pi)
    return min(d, 2 * math.pi - d)


def test_yaws(name: str, runs: int, seed: int) -> list[tuple[float, float]]:
    """(yaw, min angular distance to a demonstrated yaw), both rad, for ``runs`` trials of ``name``."""
    from sim.robot.grasplab.world import object_names

    rng = np.random.default_rng([seed, object_names().index(name)])
    seen = demo_yaws(name)
    out: list[tuple[float, float]] = []
    while len(out) < runs:
        yaw = round(float(rng.uniform(0.0, 2 * math.pi)), 4)
        dist = min(_yaw_distance(yaw, s) for s in seen)
        if math.degrees(dist) >= MIN_UNSEEN_DEG:
            out.append((yaw, dist))
    return out


def practice_yaws(name: str, runs: int, seed: int, trials: int) -> list[tuple[float, float]]:
    """(yaw, min angular distance to a demonstrated yaw), both rad, of ``runs`` practice grasps of ``name``.

    The k-th lies beside the (k mod 4)-th demonstrated yaw, :data:`MIN_UNSEEN_DEG` to 45° away on a
    seeded side (every demonstrated orientation gets its neighbour once before any twice; which
    demonstration a practice grasp carries is the planner's choice), and at least
    :data:`MIN_UNSEEN_DEG` from the first ``trials`` test yaws where they leave room on either side
    (else as far from them as the draws come; the summary reports the closest).
    """
    from sim.robot.grasplab.world import object_names

    tested = [y for y, _ in test_yaws(name, trials, seed)]
    seen = demo_yaws(name)
    rng = np.random.default_rng([seed, object_names().index(name), 1])
    return [_beside(rng, seen[k % len(seen)], seen, tested) for k in range(runs)]


def _beside(rng: np.random.Generator, centre: float, seen: Sequence[float], tested: Sequence[float],
            draws: int = 1000) -> tuple[float, float]:
    """A yaw 10-45 degrees beside ``centre`` (either side) and 10 degrees or more from every ``tested``
    yaw: the first of ``draws`` seeded draws that is; when none is (the trial yaws crowd both sides),
    the draw farthest from the trial yaws."""
    best = (0.0, 0.0, -1.0)  # yaw, distance to a demonstrated yaw, distance to a trial yaw
    for _ in range(draws):
        offset = math.radians(rng.uniform(MIN_UNSEEN_DEG, 45.0)) * (1 if rng.uniform() < 0.5 else -1)
        yaw = round((centre + offset) % (2 * math.pi), 4)
        dist = min(_yaw_distance(yaw, s) for s in seen)
        gap = min((_yaw_distance(yaw, t) for t in tested), default=math.pi)
        if math.degrees(min(dist, gap)) >= MIN_UNSEEN_DEG:
            return yaw, dist
        if gap > best[2]:
            best = (yaw, dist, gap)
    return best[0], best[1]


def _demo_job(args: tuple[str, float, int, str, str]) -> dict[str, Any]:
    from sim.robot.grasplab.demos import demonstrate, write_episode

    name, yaw, seed, tag, out_dir = args
    attempts = []
    for attempt in range(3):
        demo = demonstrate(name, yaw, seed + 1000 * attempt, tag)
        attempts.append(round(demo.lifted, 4))
        if demo.lifted > 0.10:
            path = write_episode(demo, Path(out_dir))
            return {"object": name, "yaw": yaw, "tag": tag, "path": str(path), "lifted_m": attempts, "ok": True}
    return {"object": name, "yaw": yaw, "tag": tag, "path": "", "lifted_m": attempts, "ok": False}


def generate_demonstrations(out_dir: Path, seed: int = 0, jobs: int = 1) -> list[dict[str, Any]]:
    """Simulate and write every object's demonstrations into ``out_dir``; one record per demonstration.

    Directories already written with the same tag are kept (the tag holds seed, object and yaw).
    """
    from concurrent.futures import ProcessPoolExecutor
    import multiprocessing

    from sim.robot.grasplab.world import object_names

    manifest = Path(out_dir) / "demonstrations.json"
    if manifest.exists():
        records: list[dict[str, Any]] = json.loads(manifest.read_text(encoding="utf-8"))
        if records and all(Path(r["path"]).is_dir() for r in records if r["ok"]) and \
                {r["tag"] for r in records} == {_tag(n, k, seed) for n in object_names()
                                                for k in range(DEMOS_PER_OBJECT)}:
            return records
    work = [(name, yaw, seed * 100 + k, _tag(name, k, seed), str(out_dir))
            for name in object_names() for k, yaw in enumerate(demo_yaws(name))]
    Path(out_dir).mkdir(parents=True, exist_ok=True)
    if jobs <= 1:
        records = [_demo_job(w) for w in work]
    else:
        with ProcessPoolExecutor(jobs, mp_context=multiprocessing.get_context("spawn")) as pool:
            records = list(pool.map(_demo_job, work))
    manifest.write_text(json.dumps(records, indent=1) + "\n", encoding="utf-8")
    return records


def _tag(name: str, k: int, seed: int) -> str:
    return f"ShapeGraspDemo_{name}_{seed}_{k}"


@dataclass
class TrialRow:
    """One trial: what was asked, what came back, what happened (times wall seconds)."""

    object: str
    yaw: float
    min_demo_distance_deg: float
    registration: str
    motion: str
    success: bool
    held_s: float
    lifted_m: float
    recognised: str
    class_probability: float
    match_rate: float
    episode: str
    approach_error_m: float
    plan_s: float
    trial_s: float
    error: str
    experience: bool = True


def task_key(name: str, yaw: float, registration: str, motion: str, experience: bool = True) -> str:
    """The identity of a trial in ``trials.jsonl`` (object, yaw, registration, motion, experience)."""
    return f"{name}|{yaw:.4f}|{registration}|{motion}" + ("" if experience else "|no-experience")


def done_rows(path: Path) -> list[TrialRow]:
    """The rows already recorded in ``path`` (one JSON object per line); none if it does not exist.

    ValueError naming the file and line for a row without ``experience`` (written before the
    practice existed: it would pass for a trial with the practice)."""
    if not path.exists():
        return []
    rows = []
    for k, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
        if line.strip():
            fields = json.loads(line)
            if "experience" not in fields:
                raise ValueError(f"expected trial rows with 'experience' in {path}, got one without it at line {k}; "
                                 "delete the file to start over")
            rows.append(TrialRow(**fields))
    return rows


def _recorded(log: Path) -> set[str]:
    """The :func:`task_key` of every row recorded in ``log``."""
    return {task_key(r.object, r.yaw, r.registration, r.motion, r.experience) for r in done_rows(log)}


def _row(name: str, yaw: float, dist: float, registration: str, motion: str, experience: bool,
         result: "TrialResult", plan_s: float, t0: float) -> TrialRow:
    p = result.plan
    return TrialRow(name, yaw, round(math.degrees(dist), 2), registration, motion, result.success,
                    result.held_seconds, round(result.lifted_m, 4), str(p.get("class", "")),
                    round(float(p.get("class_probability", 0.0)), 4), round(float(p.get("match_rate", 0.0)), 4),
                    str(p.get("episode", "")), round(result.approach_error_m, 4), round(plan_s, 4),
                    round(time.perf_counter() - t0, 3), result.error, experience)


def _append(log: str, row: TrialRow) -> None:
    with open(log, "a", encoding="utf-8") as f:
        f.write(json.dumps(asdict(row)) + "\n")


def run_one(name: str, yaw: float, dist: float, registration: str, motion: str, experience: bool, keep_plan: bool,
            log: str, client: Any) -> tuple[TrialRow, dict[str, Any]]:
    """One trial (a task of :func:`sim.experiments.runner.run_tasks`); the row and, if ``keep_plan``,
    the cloud and plan for the figure. The row is appended to the JSON-lines file ``log`` as soon
    as it is known (so an interrupted experiment resumes), the figure's data to ``grasp_plan.json``
    beside it."""
    from sim.robot.grasplab.trial import PlanClient, run_trial

    t0 = time.perf_counter()
    planner = PlanClient(client=client)
    captured: dict[str, Any] = {}
    plan_fn = planner.plan

    def plan(points: np.ndarray, *args: Any, **kw: Any) -> dict[str, Any]:
        out = plan_fn(points, *args, **kw)
        if keep_plan:
            captured.update({"points": np.asarray(points).tolist(), "plan": out})
        return out

    planner.plan = plan  # type: ignore[method-assign]
    result = run_trial(name, yaw, planner, registration=registration, motion=motion, experience=experience)
    row = _row(name, yaw, dist, registration, motion, experience, result, planner.seconds, t0)
    _append(log, row)
    if captured:
        (Path(log).parent / "grasp_plan.json").write_text(json.dumps(captured) + "\n", encoding="utf-8")
    return row, captured


def run_practice(name: str, yaw: float, dist: float, tag: str, log: str, client: Any) -> TrialRow:
    """One practice grasp (a task of :func:`sim.experiments.runner.run_tasks`): planned from the
    demonstrations alone, posted to ``POST /api/episodes`` as the robot episode ``tag``, its row
    appended to ``log``."""
    from sim.robot.grasplab.triallog import GraspTrialLog
    from sim.robot.grasplab.trial import PlanClient, run_trial
    from sim.robot.robotlog import upload

    t0 = time.perf_counter()
    planner = PlanClient(client=client)
    result = run_trial(name, yaw, planner, experience=False)
    upload(client, GraspTrialLog(tag, _cls(name), result, "ShapeGrasps practice"), None)
    row = _row(name, yaw, dist, "clusters", "dmp", False, result, planner.seconds, t0)
    _append(log, row)
    return row


def practice_tasks(practice: int, runs: int, seed: int, log: Path, done: bool = False) -> list[tuple[Any, ...]]:
    """The practice grasps (``practice`` per object, away from the ``runs`` trial yaws), less those
    recorded in ``log`` (``done``: only those; a task's fourth item is its episode's tag)."""
    from sim.robot.grasplab.world import object_names

    recorded = _recorded(log)
    tasks = [(name, yaw, dist, f"ShapeGraspPractice_{name}_{seed}_{k}", str(log))
             for name in object_names() for k, (yaw, dist) in enumerate(practice_yaws(name, practice, seed, runs))]
    return [t for t in tasks if (task_key(t[0], t[1], "clusters", "dmp", False) in recorded) == done]


def trial_tasks(runs: int, seed: int, ablation_runs: int, log: Path) -> list[tuple[Any, ...]]:
    """The tasks of the experiment, less those already recorded in ``log``: the k-th yaw of every
    object, k = 0, 1, ..., each with the method and then (for the first ``ablation_runs`` yaws)
    the ablations of :data:`VARIANTS`, so that an experiment cut short has compared them on the same yaws."""
    from sim.robot.grasplab.world import object_names

    tasks: list[tuple[Any, ...]] = []
    yaws = {name: test_yaws(name, runs, seed) for name in object_names()}
    for k in range(runs):
        for name in object_names():
            yaw, dist = yaws[name][k]
            for n, (registration, motion, experience, _) in enumerate(VARIANTS):
                if n and k >= ablation_runs:
                    continue
                keep = n == 0 and k == 0 and name == object_names()[0]
                tasks.append((name, yaw, dist, registration, motion, experience, keep, str(log)))
    done = _recorded(log)
    return [t for t in tasks if task_key(t[0], t[1], t[3], t[4], t[5]) not in done]


def _rate(rows: Sequence[TrialRow]) -> float:
    return sum(r.success for r in rows) / len(rows) if rows else float("nan")


def _variant(rows: Sequence[TrialRow], registration: str, motion: str, experience: bool) -> list[TrialRow]:
    return [r for r in rows if (r.registration, r.motion, r.experience) == (registration, motion, experience)]


def _table(rows: Sequence[TrialRow], names: Sequence[str]) -> str:
    out = ["| object | " + " | ".join(v[3] for v in VARIANTS) + " | literature |",
           "|" + "---|" * (len(VARIANTS) + 2)]
    for name in [*names, "overall"]:
        cells = []
        for reg, mot, exp, _ in VARIANTS:
            sel = [r for r in _variant(rows, reg, mot, exp) if name == "overall" or r.object == name]
            cells.append(f"{100 * _rate(sel):.0f} % ({sum(r.success for r in sel)}/{len(sel)})" if sel else "—")
        lit = LITERATURE.get(name, 1.0 if name != "overall" else 0.97)
        out.append(f"| {name} | " + " | ".join(cells) + f" | {100 * lit:.0f} % |")
    return "\n".join(out) + "\n"


def _figure(captured: dict[str, Any], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from kb.pose import matrix_from_pose

    pts = np.asarray(captured["points"])
    plan = captured["plan"]
    traj = np.asarray(plan["trajectory"])[:, 1:4]
    m = matrix_from_pose(plan["grasp_pose"])
    fig = plt.figure(figsize=(6, 5))
    ax = fig.add_subplot(projection="3d")
    ax.scatter(pts[:, 0], pts[:, 1], pts[:, 2], s=1, c="tab:orange", label="merged cloud (3 wrist captures)")
    ax.plot(traj[:, 0], traj[:, 1], traj[:, 2], "k-", lw=1, label=f"approach ({plan.get('motion', 'dmp')})")
    for k, colour in enumerate(("r", "g", "b")):
        end = m[:3, 3] + 0.05 * m[:3, k]
        ax.plot([m[0, 3], end[0]], [m[1, 3], end[1]], [m[2, 3], end[2]], colour, lw=2)
    ax.set_title(f"{plan.get('class', '?')}: grasp pose (tool frame x/y/z = r/g/b), match {plan.get('match_rate', 0):.2f}",
                 fontsize=9)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def write_results(rows: Sequence[TrialRow], demos: Sequence[dict[str, Any]], captured: dict[str, Any], out_dir: Path,
                  meta: dict[str, Any], practice: Sequence[TrialRow] = ()) -> dict[str, Any]:
    """Write the experiment's files into ``out_dir``; returns the summary (``practice``: its rows)."""
    from sim.robot.grasplab.world import object_names

    out_dir.mkdir(parents=True, exist_ok=True)
    rows = sorted(rows, key=lambda r: (r.registration, r.motion, not r.experience, object_names().index(r.object),
                                       r.yaw))
    with open(out_dir / "shape_grasps.csv", "w", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, fieldnames=list(asdict(rows[0])))
        w.writeheader()
        w.writerows(asdict(r) for r in rows)
    names = object_names()
    (out_dir / "table.md").write_text(_table(rows, names), encoding="utf-8")
    main = _variant(rows, "clusters", "dmp", True)
    ablations = {"whole": _variant(rows, "whole", "dmp", True), "line": _variant(rows, "clusters", "line", True),
                 "no_practice": _variant(rows, "clusters", "dmp", False)}
    summary = {
        **meta, "objects": names, "demonstrations": list(demos),
        "runs": {"method": len(main), **{k: len(v) for k, v in ablations.items()}, "practice": len(practice)},
        "success": {"overall": _rate(main), **{n: _rate([r for r in main if r.object == n]) for n in names}},
        "ablations": {k: _rate(v) for k, v in ablations.items()},
        "practice": {"success": _rate(practice), "min_demo_distance_deg": min(
            (r.min_demo_distance_deg for r in practice), default=None),
            "min_trial_distance_deg": _closest_trial(practice, rows),
            "failed": sorted(f"{r.object} {r.yaw:.4f} {r.episode}" for r in practice if not r.success)},
        "recognition_accuracy": sum(r.recognised.lower() == _cls(r.object).lower() for r in main) / max(1, len(main)),
        "min_demo_distance_deg": {"min": min(r.min_demo_distance_deg for r in main),
                                  "median": float(np.median([r.min_demo_distance_deg for r in main]))},
        "plan_seconds_median": float(np.median([r.plan_s for r in rows])),
        "trial_seconds_median": float(np.median([r.trial_s for r in rows])),
        "bars": {"overall": 0.97, "per_object": 0.90}, "literature": LITERATURE,
    }
    (out_dir / "summary.json").write_text(json.dumps(summary, indent=1) + "\n", encoding="utf-8")
    if captured:
        _figure(captured, out_dir / "grasp.png")
    return summary


def _closest_trial(practice: Sequence[TrialRow], rows: Sequence[TrialRow]) -> float | None:
    """Degrees from the practice yaw closest to a trial yaw of its object to that trial yaw."""
    gaps = [_yaw_distance(p.yaw, r.yaw) for p in practice for r in rows if r.object == p.object]
    return round(math.degrees(min(gaps)), 2) if gaps else None


def _cls(name: str) -> str:
    from sim.robot.grasplab.world import OBJECTS

    return str(OBJECTS[name]["class"])
