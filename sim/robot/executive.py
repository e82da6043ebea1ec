"""The robot's plan executive: transporting = searching -> fetching -> delivering.

The robot asks the service for every motion parameter over HTTP only
(``GET /api/params/{parameter}``) and acts in a :class:`sim.robot.world.World` with the
primitives of :mod:`sim.robot.actions`. Each parameter comes as a ranked list of
candidates (:mod:`sim.robot.decisions`); a recoverable failure (an
:class:`~sim.robot.actions.Outcome` with a navigation, perception or manipulation
:class:`~sim.robot.actions.Failure`) takes the next candidate, at most ``max_retries`` times per asked parameter.
Running out of candidates (or retries) is the non-recoverable failure of that
phase, and the object is given up (:mod:`sim.robot._run` runs the phases).

Poses are ``[x, y, z, qx, qy, qz, qw]``, metres, in the kitchen's map frame.
The ``client`` is any ``httpx.Client``-like object with a base URL (an
``httpx.Client(base_url=...)`` or a ``fastapi.testclient.TestClient``).
"""
from __future__ import annotations

import math
import random
from collections.abc import Sequence
from typing import Any

from sim.robot._run import Run
from sim.robot.decisions import FAILURE_KINDS, PHASES, Decision, RunResult, ask
from sim.robot.robotlog import EpisodeRecorder, upload
from sim.robot.robots import Robot
from sim.robot.world import World
from sim.vr.kitchens import kitchen as kitchen_by_name
from sim.vr.objects import OBJECTS

__all__ = ["FAILURE_KINDS", "PHASES", "TABLE_SETTING", "Decision", "RunResult",
           "ask", "close_worlds", "spawn_on_sink", "table_setting", "transporting", "use_gui", "world_for"]

#: Objects of a table-setting run, in the order they are carried (the bowl first: the
#: other placements are relative to it).
TABLE_SETTING = ("Bowl", "Cup", "Spoon")
#: Default retries per asked parameter (so at most ``1 + DEFAULT_RETRIES`` candidates each).
DEFAULT_RETRIES = 3
#: Depth behind the SinkArea's front edge the table-setting objects are spawned in, metres
#: (a PR2 standing at the counter reaches about this far; humans reach the whole top).
FRONT_BAND = 0.30


def transporting(client: Any, world: World, robot: Robot, object_type: str, *, environment: str, source: str,
                 batch: str | None = None, seed: int = 0, max_retries: int = DEFAULT_RETRIES,
                 object_name: str | None = None, reference_pose: Sequence[float] | None = None,
                 recorder: EpisodeRecorder | None = None, arm: str | None = None,
                 target_pose: Sequence[float] | None = None,
                 location: Sequence[float] | None = None, fit: str = "robot") -> RunResult:
    """Transport one object: searching -> fetching -> delivering.

    Parameters
    ----------
    client : httpx.Client-like with a base URL of the service.
    world, robot : the simulation the robot acts in (the robot belongs to ``world``).
    object_type : the type asked for (``"bowl"``, ``"Cup"`` …; sent lower-case).
    environment : the robot's semantic map id in the memory, e.g. ``"robot_similar"``.
    source : ``vr``, ``heuristics``, ``learned``, ``auto`` or a per-parameter mix
        (:data:`sim.robot.decisions.MIXES`).
    fit : ``robot`` (the service applies the robot's body to every source's candidates) or
        ``none``.
    batch : only VR episodes of this batch.
    seed : the heuristics' sampling seed, passed with every query.
    max_retries : next candidates taken per asked parameter after a failure (>= 0).
    object_name : the world object to act on; default the single object of that class.
    reference_pose : where the bowl was put (for the other objects' placements).
    recorder : records the actions into this robot episode (:mod:`sim.robot.robotlog`).
    arm : use this arm (the arm is then not asked).
    target_pose : put the object here (the placement is then not asked), metres, map.
    location : look for the object here (the likely location is then not asked).

    Returns the :class:`RunResult`; raises ValueError for misuse (no such object).
    """
    if max_retries < 0:
        raise ValueError(f"expected max_retries >= 0, got {max_retries!r}")
    cls = next((c for c in OBJECTS if c.lower() == object_type.lower()), None)
    if object_name is None:
        names = [n for n, o in world.objects.items() if cls is not None and o.model.cls == cls]
        if len(names) != 1:
            raise ValueError(f"expected one {object_type} in the world (or an object_name), got {names!r}")
        object_name = names[0]
    world.object(object_name)
    run = Run(client, world, robot, object_name, object_type.lower(), environment=environment, source=source,
              batch=batch, seed=seed, max_retries=max_retries, reference_pose=reference_pose, recorder=recorder,
              arm=arm, target_pose=target_pose, location=location, fit=fit)
    return run.run()


# -- table setting ---------------------------------------------------------------------------

_WORLDS: dict[str, World] = {}
_GUI = {"on": False}


def use_gui(on: bool = True) -> None:
    """Build the worlds :func:`table_setting` makes from now on with PyBullet's GUI (needs a
    display; one GUI per process) instead of DIRECT."""
    _GUI["on"] = on


def world_for(kitchen_name: str) -> World:
    """The process's world of a kitchen, built once and reused (:func:`close_worlds` ends them)."""
    w = _WORLDS.get(kitchen_name)
    if w is None or w.client is None or w.client < 0:
        w = _WORLDS[kitchen_name] = World(kitchen_by_name(kitchen_name), gui=_GUI["on"])
    return w


def close_worlds() -> None:
    """Disconnect the worlds :func:`table_setting` built and forget them."""
    while _WORLDS:
        _WORLDS.popitem()[1].close()


def spawn_on_sink(world: World, seed: int, classes: Sequence[str] = TABLE_SETTING,
                  front_band: float | None = FRONT_BAND) -> dict[str, list[float]]:
    """Put one object of each class at a random (seeded) resting pose on the SinkArea top,
    apart from each other, +x away from the counter's front within 25 degrees. Earlier
    objects of those classes are removed. Returns name -> spawn pose.

    ``front_band`` (metres) keeps the objects' centres within that depth behind the
    counter's front edge (where a robot arm reaches); None uses the whole top.
    """
    for name in [n for n, o in world.objects.items() if o.model.cls in classes]:
        world.remove(name)
    rng = random.Random(seed)
    sink = world.piece("SinkArea")
    spots: list[tuple[float, float, float]] = []
    out: dict[str, list[float]] = {}
    for cls in classes:
        r = OBJECTS[cls].radius
        mu, mv = sink.size[0] / 2 - r - 0.05, sink.size[1] / 2 - r - 0.05
        lo = -mu if front_band is None else max(-mu, min(mu, sink.size[0] / 2 - front_band))
        for _ in range(500):
            u, v = rng.uniform(lo, mu), rng.uniform(-mv, mv)
            if all(math.hypot(u - a, v - b) >= r + rb + 0.04 for a, b, rb in spots):
                break
        else:
            raise RuntimeError(f"expected room for a {cls} on {sink.name}")
        spots.append((u, v, r))
        pose = world.pose_on(sink, cls, u, v, math.pi + rng.uniform(-1, 1) * math.radians(25))
        world.spawn(cls, pose, name=cls.lower())
        out[cls.lower()] = pose
    world.settle()
    for name in out:  # reset() returns to the settled pose
        obj = world.objects[name]
        obj.spawn_pose = world.object_pose(name)
    return out


def table_setting(client: Any, kitchen_name: str, robot_name: str, source: str, seed: int,
                  batch: str | None = None, *, max_retries: int = DEFAULT_RETRIES,
                  world: World | None = None, front_band: float | None = FRONT_BAND,
                  log_episode: str | None = None, token: str | None = None,
                  experiment_name: str = "", fit: str = "robot") -> list[RunResult]:
    """Set the breakfast table: bowl, cup and spoon from the SinkArea to the DiningTable.

    The world of ``kitchen_name`` is built once per process and reused (or ``world`` is
    used); the objects are respawned at poses drawn with ``seed``, the robot is reset.
    The bowl goes first, the cup and spoon are placed relative to where it was put.
    ``source`` and ``fit`` are sent with every question (:func:`transporting`). Returns one :class:`RunResult` per object, in carrying order.

    With ``log_episode`` (an episode id) the run is recorded as a robot episode of that
    id (:mod:`sim.robot.robotlog`) and posted to ``POST /api/episodes`` with ``token``; a
    refused upload raises RuntimeError.
    """
    w = world if world is not None else world_for(kitchen_name)
    robot = Robot.in_world(w, robot_name)
    spawn_on_sink(w, seed, front_band=front_band)
    w.reset()
    rec = None
    if log_episode is not None:
        rec = EpisodeRecorder(log_episode, w, robot, task="table setting", experiment_name=experiment_name,
                              source=source, batch=batch, seed=seed)
    results: list[RunResult] = []
    bowl_pose: list[float] | None = None
    for cls in TABLE_SETTING:
        res = transporting(client, w, robot, cls.lower(), environment=kitchen_name, source=source, batch=batch,
                           seed=seed, max_retries=max_retries, object_name=cls.lower(), reference_pose=bowl_pose,
                           recorder=rec, fit=fit)
        if cls == "Bowl" and res.success:
            bowl_pose = res.final_pose
        results.append(res)
    if rec is not None:
        rec.close()
        upload(client, rec, token)
    return results
