"""The specialisation experiment: the general plan (heuristics) against the plan specialised by learned models.

The robot (a PR2 in ``robot_similar``) carries one object per run between the SinkArea and
the IslandArea with :func:`sim.robot.executive.transporting`, asking the service over HTTP only.

* **Training** (:func:`run_training`): run ``i`` carries a fork, a cup or a bowl in turn,
  from the SinkArea to the IslandArea for three runs and back for the next three, spawned at
  a seeded random pose in the front band of the source top (where an arm reaches) and put
  at a seeded random pose in the front band of the other top. Arm, grasp and bases are
  asked (the heuristics choose them at random); the likely location is the spawn pose (the
  search is not studied). Each run is logged as the robot episode ``<prefix>_<i:03d>``.
* **Evaluation** (:func:`run_evaluation`): :func:`configurations` fixes, once per seed, 4
  configurations (the arm, and per object its spawn and goal pose); each runs bowl and
  spoon from the SinkArea to the IslandArea and the cup back, ``runs`` times, differing only
  in the seed sent to the service; once per plan (``general``: heuristics with the robot
  fit, ``general-unfitted``: the literature's heuristics without it, ``specialised``:
  ``auto`` or ``learned``). The spoon is not in the training data.
* **Summary** (:func:`summarise`): the literature's columns per plan and per object —
  successful fetches, successful deliveries, successful actions of all (a fetch and a
  delivery per run), retries (recoverable failures followed by another attempt, in
  fetching and delivering) and retries per action.
* **Heatmaps** (:mod:`sim.experiments.specialisation_plot`): where the service puts the
  base to grasp a cup from the front with a fixed arm, in the cup's frame.

Poses are ``[x, y, z, qx, qy, qz, qw]``, metres, map frame; poses on a surface are given as
``(u, v, yaw)``: metres from the top's centre along the piece's own x (+x is its front) and
y, and the object's yaw relative to the piece, radians. Times are wall-clock seconds.
"""
from __future__ import annotations

import json
import math
import random
from collections import Counter
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any

from sim.experiments import _csv
from sim.experiments.runner import run_tasks
from sim.robot.executive import FRONT_BAND, PHASES, RunResult, transporting, world_for
from sim.robot.robotlog import EpisodeRecorder, upload
from sim.robot.robots import Robot
from sim.robot.world import SPAWN_CLEARANCE
from sim.vr.kitchens import Furniture
from sim.vr.kitchens import kitchen as kitchen_by_name
from sim.vr.objects import OBJECTS

__all__ = ["ACTIONS_PER_RUN", "EVALUATION_TASKS", "HEADERS", "KITCHEN", "LEGEND", "PLANS", "ROBOT",
           "TRAINING_OBJECTS", "Configuration", "Placement", "PlanSummary", "SpecRow", "SpecialisationError",
           "Tally", "Transport", "configurations", "evaluation_seed", "evaluation_tasks",
           "phase_retries", "read_rows", "row_of", "run_evaluation",
           "run_training", "run_transports", "summarise", "summary_markdown", "summary_table", "surface_pose",
           "training_tasks", "write_results", "write_rows"]

KITCHEN = "robot_similar"
ROBOT = "pr2"
SURFACES = ("SinkArea", "IslandArea")
#: Classes of the training runs, carried in turn.
TRAINING_OBJECTS = ("Fork", "Cup", "Bowl")
#: The evaluation's transports: (class, from, to), in carrying order.
EVALUATION_TASKS = (("Bowl", "SinkArea", "IslandArea"), ("Spoon", "SinkArea", "IslandArea"),
                    ("Cup", "IslandArea", "SinkArea"))
#: The plans compared, in table order.
PLANS = ("general", "general-unfitted", "specialised")
#: Actions per run: a fetch and a delivery.
ACTIONS_PER_RUN = 2
#: Arm of each evaluation configuration.
CONFIG_ARMS = ("left", "left", "right", "right")
#: Half the width of the tops' middle part the evaluation poses are drawn from, metres.
CONFIG_HALF_WIDTH = 0.55
#: Depth behind a top's front edge the evaluation poses' centres are drawn within, metres
#: (shallower than the training's :data:`sim.robot.executive.FRONT_BAND`: poses the arm reaches).
CONFIG_BAND = 0.22

_PHASE_OF = {"object_likely_location": "search", "base_location_for_perceiving": "search",
             "arm": "fetch", "grasp": "fetch", "base_location_for_grasping": "fetch",
             "object_placement_location": "deliver", "base_location_for_placing": "deliver"}


class SpecialisationError(RuntimeError):
    """The experiment cannot go on: the service refused a question or an episode upload."""


# -- what is run -----------------------------------------------------------------------------

@dataclass(frozen=True)
class Placement:
    """Where one object starts and where it goes: ``(u, v, yaw)`` on the named tops."""

    object: str
    origin: str
    destination: str
    spawn: tuple[float, float, float]
    goal: tuple[float, float, float]


@dataclass(frozen=True)
class Configuration:
    """One fixed evaluation configuration: the arm and a :class:`Placement` per object."""

    index: int
    arm: str
    placements: tuple[Placement, ...]

    def as_json(self, kitchen: str = KITCHEN) -> dict[str, Any]:
        """The configuration with the spawn and goal poses in the map too."""
        k = kitchen_by_name(kitchen)
        return {"index": self.index, "arm": self.arm, "placements": [
            {**asdict(p), "spawn_pose": surface_pose(k.surface(p.origin), p.object.title(), *p.spawn),
             "goal_pose": surface_pose(k.surface(p.destination), p.object.title(), *p.goal)}
            for p in self.placements]}


@dataclass(frozen=True)
class Transport:
    """One run: carry one object of ``cls`` from ``origin`` to ``destination``.

    ``plan`` is ``training``, ``general`` or ``specialised``; ``config`` the evaluation
    configuration (-1 in training); ``seed`` the seed sent to the service; ``arm`` the
    fixed arm or None (asked); ``episode`` the tag to log the run as, or None; ``fit`` the
    robot fit asked for (``robot`` or ``none``).
    """

    plan: str
    source: str
    config: int
    run: int
    seed: int
    cls: str
    origin: str
    destination: str
    spawn: tuple[float, float, float]
    goal: tuple[float, float, float]
    arm: str | None = None
    episode: str | None = None
    fit: str = "robot"


def surface_pose(piece: Furniture, cls: str, u: float, v: float, yaw: float) -> list[float]:
    """The pose of an upright ``cls`` resting on ``piece``'s top at ``(u, v, yaw)`` (as
    :meth:`sim.robot.world.World.pose_on`), metres, map."""
    xy = piece.from_local([u, v])
    a = piece.yaw + yaw
    z = piece.top_z + OBJECTS[cls].size[2] / 2 + SPAWN_CLEARANCE
    return [float(xy[0]), float(xy[1]), float(z), 0.0, 0.0, math.sin(a / 2), math.cos(a / 2)]


def _front_pose(piece: Furniture, cls: str, rng: random.Random, half_width: float | None = None,
                band: float = FRONT_BAND) -> tuple[float, float, float]:
    """A random ``(u, v, yaw)`` in the front band of the top, +x away from the front within 25 degrees."""
    r = OBJECTS[cls].radius
    mu, mv = piece.size[0] / 2 - r - 0.05, piece.size[1] / 2 - r - 0.05
    if half_width is not None:
        mv = min(mv, half_width)
    lo = max(-mu, min(mu, piece.size[0] / 2 - band))
    return (rng.uniform(lo, mu), rng.uniform(-mv, mv), math.pi + rng.uniform(-1, 1) * math.radians(25))


def training_tasks(runs: int, *, seed: int = 0, source: str = "heuristics", prefix: str = "SpecTrain",
                   log: bool = True, kitchen: str = KITCHEN) -> list[Transport]:
    """The training runs: run ``i`` carries :data:`TRAINING_OBJECTS` ``[i % 3]``, from the
    SinkArea to the IslandArea when ``i // 3`` is even and back otherwise, seed ``seed + i``."""
    k = kitchen_by_name(kitchen)
    out = []
    for i in range(runs):
        cls = TRAINING_OBJECTS[i % len(TRAINING_OBJECTS)]
        origin, destination = SURFACES if (i // len(TRAINING_OBJECTS)) % 2 == 0 else SURFACES[::-1]
        rng = random.Random(f"specialisation-training-{seed}-{i}")
        spawn = _front_pose(k.surface(origin), cls, rng)
        goal = _front_pose(k.surface(destination), cls, rng)
        out.append(Transport("training", source, -1, i, seed + i, cls, origin, destination, spawn, goal, None,
                             f"{prefix}_{i:03d}" if log else None))
    return out


def configurations(seed: int = 0, *, count: int = len(CONFIG_ARMS), kitchen: str = KITCHEN) -> list[Configuration]:
    """The fixed evaluation configurations of ``seed``: arms :data:`CONFIG_ARMS` in turn, and
    per object of :data:`EVALUATION_TASKS` a spawn and goal pose drawn in the tops' front bands
    (:data:`CONFIG_BAND` deep, within :data:`CONFIG_HALF_WIDTH` of their middles). The same seed gives the same ones."""
    k = kitchen_by_name(kitchen)
    out = []
    for c in range(count):
        rng = random.Random(f"specialisation-configuration-{seed}-{c}")
        placements = tuple(Placement(cls.lower(), a, b,
                                     _front_pose(k.surface(a), cls, rng, CONFIG_HALF_WIDTH, CONFIG_BAND),
                                     _front_pose(k.surface(b), cls, rng, CONFIG_HALF_WIDTH, CONFIG_BAND))
                           for cls, a, b in EVALUATION_TASKS)
        out.append(Configuration(c, CONFIG_ARMS[c % len(CONFIG_ARMS)], placements))
    return out


def evaluation_seed(seed: int, config: int, run: int) -> int:
    """The seed sent to the service in ``run`` of ``config`` (apart from the training seeds)."""
    return seed + 10_000 + 1_000 * config + run


def evaluation_tasks(plans: Mapping[str, str], configs: Sequence[Configuration], runs: int, *, seed: int = 0,
                     log_prefix: str | None = None, fits: Mapping[str, str] | None = None) -> list[Transport]:
    """The evaluation runs: per plan (name -> source), configuration, object and run one
    :class:`Transport`; logged as ``<log_prefix><Plan>_<config>_<object>_<run:02d>`` if given.
    ``fits`` maps a plan to its fit (default ``robot``)."""
    out = []
    for plan, source in plans.items():
        for cfg in configs:
            for p in cfg.placements:
                for j in range(runs):
                    tag = f"{log_prefix}{plan.title()}_{cfg.index}_{p.object}_{j:02d}" if log_prefix else None
                    out.append(Transport(plan, source, cfg.index, j, evaluation_seed(seed, cfg.index, j),
                                         p.object.title(), p.origin, p.destination, p.spawn, p.goal, cfg.arm, tag,
                                         (fits or {}).get(plan, "robot")))
    return out


# -- rows ------------------------------------------------------------------------------------

@dataclass(frozen=True)
class SpecRow:
    """The outcome of one run.

    Attributes
    ----------
    plan, source, config, run, seed, fit : as in :class:`Transport`.
    object, origin, destination : what was carried from where to where.
    arm : the fixed arm, ``""`` when it was asked.
    fetched : the object was picked up (the delivery started); delivered : it stands at its goal.
    fetch_retries, deliver_retries : recoverable failures in that phase followed by another attempt.
    retries : all of them, searching included.
    fetch_attempts, deliver_attempts : bases navigated to for grasping / placing.
    perception, navigation, manipulation : recoverable failures of that kind.
    arm_used, grasp_used : what picked the object up, ``""`` if nothing did.
    non_recoverable : the phase that gave up, ``""`` on success; reason : why.
    time_s : seconds of wall-clock time; episode : the logged episode or ``""``.
    """

    plan: str
    source: str
    config: int
    run: int
    seed: int
    object: str
    origin: str
    destination: str
    arm: str
    fetched: bool
    delivered: bool
    fetch_retries: int
    deliver_retries: int
    retries: int
    fetch_attempts: int
    deliver_attempts: int
    perception: int
    navigation: int
    manipulation: int
    arm_used: str
    grasp_used: str
    non_recoverable: str
    time_s: float
    reason: str
    episode: str
    fit: str = "robot"

    def key(self) -> tuple[Any, ...]:
        """Sort key: plan, configuration, carrying order, run."""
        order = [c.lower() for c, _, _ in EVALUATION_TASKS] + [c.lower() for c in TRAINING_OBJECTS]
        return (PLANS.index(self.plan) if self.plan in PLANS else -1, self.config,
                order.index(self.object) if self.object in order else len(order), self.run)

    def without_time(self) -> tuple[Any, ...]:
        """Every field but ``time_s`` (what the seeds determine)."""
        return tuple(getattr(self, f.name) for f in fields(self) if f.name != "time_s")


def phase_retries(result: RunResult) -> dict[str, int]:
    """Retries per phase of a run: its recoverable failures there, less the last one when the
    phase gave up (that failure was not followed by another attempt)."""
    fails = Counter(_PHASE_OF.get(param, "fetch") for _, param, _ in result.failure_reasons)
    return {p: fails[p] - (1 if result.non_recoverable == p and fails[p] else 0) for p in PHASES}


def row_of(t: Transport, r: RunResult) -> SpecRow:
    """The :class:`SpecRow` of a finished run."""
    retries = phase_retries(r)

    def tried(parameter: str) -> int:
        return sum(len(d.tried) for d in r.log if d.parameter == parameter)

    def chosen(parameter: str) -> str:
        return next((str(d.chosen_value) for d in r.log if d.parameter == parameter and d.chosen is not None), "")

    fetched = r.success or r.non_recoverable == "deliver"
    return SpecRow(t.plan, t.source, t.config, t.run, t.seed, t.cls.lower(), t.origin, t.destination, t.arm or "",
                   fetched, bool(r.success), retries["fetch"], retries["deliver"], int(r.retries),
                   tried("base_location_for_grasping"), tried("base_location_for_placing"),
                   int(r.failures.get("perception", 0)), int(r.failures.get("navigation", 0)),
                   int(r.failures.get("manipulation", 0)),
                   (t.arm or chosen("arm")) if fetched else "", chosen("grasp") if fetched else "",
                   r.non_recoverable or "", float(r.wall_time), r.reason or "", r.episode or "", t.fit)


def write_rows(rows: Iterable[SpecRow], path: Path) -> Path:
    """Write the rows as CSV with a header line; returns the path."""
    return _csv.write_rows(rows, SpecRow, path)


def read_rows(path: Path) -> list[SpecRow]:
    """The rows of a file :func:`write_rows` wrote; ValueError naming the file and line otherwise."""
    return _csv.read_rows(path, SpecRow)


# -- running ---------------------------------------------------------------------------------

def _run_one(t: Transport, token: str | None, c: Any) -> SpecRow:
    """Respawn the world for ``t``, carry the object and (with ``t.episode``) upload the episode, over client ``c``."""
    world = world_for(KITCHEN)
    robot = Robot.in_world(world, ROBOT)
    for name in list(world.objects):
        world.remove(name)
    name = t.cls.lower()
    world.spawn(t.cls, world.pose_on(t.origin, t.cls, *t.spawn), name=name)
    world.settle()
    world.objects[name].spawn_pose = world.object_pose(name)
    world.reset()
    start = world.object_pose(name)
    goal = world.pose_on(t.destination, t.cls, *t.goal)
    rec = None
    if t.episode is not None:
        rec = EpisodeRecorder(t.episode, world, robot, task="transporting", experiment_name=t.episode.rsplit("_", 1)[0],
                              source=t.source, seed=t.seed)
    res = transporting(c, world, robot, name, environment=KITCHEN, source=t.source, seed=t.seed, object_name=name,
                       recorder=rec, arm=t.arm, target_pose=goal, location=start, fit=t.fit)
    if rec is not None:
        rec.close()
        try:
            upload(c, rec, token)
        except RuntimeError as e:
            raise SpecialisationError(f"expected the episode of {t.plan} run {t.run} to be stored, got: {e}") from None
    return row_of(t, res)


def run_transports(base_url: str, tasks: Sequence[Transport], *, jobs: int = 2, token: str | None = None,
                   progress: Callable[[int, int], None] | None = None) -> list[SpecRow]:
    """Run ``tasks`` against the service at ``base_url`` in ``jobs`` spawned worker processes
    (1: in this process, whose world stays open: ``sim.robot.executive.close_worlds()``).

    Returns the rows sorted by :meth:`SpecRow.key`, the same for any ``jobs`` (but ``time_s``).
    """
    rows = run_tasks(_run_one, [(t, token) for t in tasks], base_url, token=token, jobs=jobs, progress=progress)
    return sorted(rows, key=SpecRow.key)


def run_training(base_url: str, *, runs: int = 500, jobs: int = 2, seed: int = 0, token: str | None = None,
                 source: str = "heuristics", prefix: str = "SpecTrain",
                 progress: Callable[[int, int], None] | None = None) -> list[SpecRow]:
    """The training runs (:func:`training_tasks`), each logged as robot episode ``<prefix>_<i:03d>``."""
    if runs < 1:
        raise ValueError(f"expected runs >= 1, got {runs!r}")
    tasks = training_tasks(runs, seed=seed, source=source, prefix=prefix)
    return sorted(run_transports(base_url, tasks, jobs=jobs, token=token, progress=progress), key=lambda r: r.run)


def run_evaluation(base_url: str, *, plans: Mapping[str, str] | None = None,
                   configs: Sequence[Configuration] | None = None, runs: int = 25, jobs: int = 2, seed: int = 0,
                   token: str | None = None, log_prefix: str | None = None,
                   progress: Callable[[int, int], None] | None = None,
                   fits: Mapping[str, str] | None = None) -> list[SpecRow]:
    """The evaluation runs of :func:`evaluation_tasks`.

    ``plans`` maps plan name to source (default general: heuristics, specialised: auto),
    ``fits`` plan name to fit (default ``robot``); ``configs`` defaults to
    :func:`configurations` of ``seed``.
    """
    if runs < 1:
        raise ValueError(f"expected runs >= 1, got {runs!r}")
    plans = dict(plans if plans is not None else {"general": "heuristics", "specialised": "auto"})
    configs = list(configs if configs is not None else configurations(seed))
    tasks = evaluation_tasks(plans, configs, runs, seed=seed, log_prefix=log_prefix, fits=fits)
    return run_transports(base_url, tasks, jobs=jobs, token=token, progress=progress)


# -- summaries -------------------------------------------------------------------------------

@dataclass
class Tally:
    """The literature's columns over some runs (each a fetch and a delivery)."""

    runs: int = 0
    fetches: int = 0
    deliveries: int = 0
    retries: int = 0

    @property
    def actions(self) -> int:
        """Fetch and delivery actions: :data:`ACTIONS_PER_RUN` per run."""
        return ACTIONS_PER_RUN * self.runs

    @property
    def successful_actions(self) -> int:
        """Successful fetches and deliveries."""
        return self.fetches + self.deliveries

    @property
    def retries_per_action(self) -> float:
        """Retries per action (0 without runs)."""
        return self.retries / self.actions if self.runs else 0.0

    def add(self, r: SpecRow) -> None:
        self.runs += 1
        self.fetches += r.fetched
        self.deliveries += r.delivered
        self.retries += r.fetch_retries + r.deliver_retries

    def as_json(self) -> dict[str, Any]:
        return {"runs": self.runs, "fetches": self.fetches, "deliveries": self.deliveries, "actions": self.actions,
                "successful_actions": self.successful_actions, "retries": self.retries,
                "retries_per_action": self.retries_per_action}


@dataclass
class PlanSummary:
    """One plan's :class:`Tally` over all its runs and per object."""

    plan: str
    source: str
    fit: str = "robot"
    total: Tally = field(default_factory=Tally)
    objects: dict[str, Tally] = field(default_factory=dict)

    def as_json(self) -> dict[str, Any]:
        return {"plan": self.plan, "source": self.source, "fit": self.fit, "total": self.total.as_json(),
                "objects": {o: t.as_json() for o, t in self.objects.items()}}


def summarise(rows: Iterable[SpecRow]) -> list[PlanSummary]:
    """Per plan (in :data:`PLANS` order, then others) the totals and per-object tallies
    (objects in carrying order); ValueError for no rows or a plan with several sources."""
    by_plan: dict[str, PlanSummary] = {}
    order = [c.lower() for c, _, _ in EVALUATION_TASKS] + [c.lower() for c in TRAINING_OBJECTS]
    for r in sorted(rows, key=lambda r: (r.key(), r.object)):
        s = by_plan.setdefault(r.plan, PlanSummary(r.plan, r.source, r.fit))
        if s.source != r.source:
            raise ValueError(f"expected one source per plan, got {s.source!r} and {r.source!r} for {r.plan!r}")
        s.total.add(r)
        s.objects.setdefault(r.object, Tally()).add(r)
    if not by_plan:
        raise ValueError("expected rows of runs, got none")
    for s in by_plan.values():
        s.objects = dict(sorted(s.objects.items(), key=lambda kv: order.index(kv[0]) if kv[0] in order else 99))
    return sorted(by_plan.values(), key=lambda s: PLANS.index(s.plan) if s.plan in PLANS else len(PLANS))


#: Columns of the summary table.
HEADERS = ["plan", "source", "fit", "object", "successful fetches", "successful deliveries", "#actions", "#retries",
           "retries per action"]
#: What the table's columns mean.
LEGEND = ("#actions: successful fetches and deliveries of all (a fetch and a delivery per run); #retries: "
          "recoverable failures in fetching and delivering followed by another attempt.")


def summary_table(summaries: Sequence[PlanSummary]) -> list[list[str]]:
    """The text cells (columns :data:`HEADERS`): per plan a row for all objects, then one per object."""
    cells = []
    for s in summaries:
        for obj, t in [("all", s.total), *s.objects.items()]:
            cells.append([s.plan, s.source, s.fit, obj, f"{t.fetches}/{t.runs}", f"{t.deliveries}/{t.runs}",
                          f"{t.successful_actions}/{t.actions}", str(t.retries), f"{t.retries_per_action:.2f}"])
    return cells


def summary_markdown(summaries: Sequence[PlanSummary], title: str = "General vs specialised plan",
                     notes: Sequence[str] = ()) -> str:
    """The Markdown table with a title, note lines and the legend."""
    lines = [f"# {title}", "", *notes, *([""] if notes else []),
             "| " + " | ".join(HEADERS) + " |", "|---|---|---|---|" + "---:|" * (len(HEADERS) - 4)]
    lines += ["| " + " | ".join(row) + " |" for row in summary_table(summaries)]
    return "\n".join([*lines, "", LEGEND]) + "\n"


def write_results(rows: Sequence[SpecRow], out_dir: Path, name: str = "specialisation", *,
                  title: str = "General vs specialised plan", notes: Sequence[str] = (),
                  extra: Mapping[str, Any] | None = None) -> list[PlanSummary]:
    """Write ``<name>.csv``, ``<name>.summary.json`` (with ``extra``) and ``<name>.md``; returns the summaries."""
    out_dir = Path(out_dir)
    summaries = summarise(rows)
    write_rows(rows, out_dir / f"{name}.csv")
    doc = {"plans": [s.as_json() for s in summaries], **(extra or {})}
    (out_dir / f"{name}.summary.json").write_text(json.dumps(doc, indent=1) + "\n")
    (out_dir / f"{name}.md").write_text(summary_markdown(summaries, title, notes))
    return summaries
