"""What the console's 3D view needs of an episode, in one answer: every track's samples, the
actors' shapes, the kitchen it happened in and the robot's body.

Poses are ``[x, y, z, qx, qy, qz, qw]`` (metres, map frame, quaternion x-y-z-w), times seconds
since the episode's start, dimensions ``[depth, width, height]`` in metres along the actor's own
axes. A track's samples are flat: ``t`` has n times, ``p`` 7·n numbers. Meshes and robot bodies
are files of ``sim/models/`` served by :data:`MODEL_FILES` name only.
"""
from __future__ import annotations

import json
import re
from functools import lru_cache
from pathlib import Path
from typing import Any, Optional

import numpy as np
from rdflib import URIRef

import ontology
import sim
from kb.inspect import ObjectView, actor_kind, episode_objects
from kb.memory import EpisodeInfo, Memory
from ontology import short_name

__all__ = ["MODELS_DIR", "MODEL_FILES", "model_file", "episode_trajectories"]

#: The project's meshes (unit bounding box, scaled by an object's dimensions) and robot bodies.
MODELS_DIR = Path(sim.__file__).resolve().parent / "models"
#: The files of :data:`MODELS_DIR` the service hands out: meshes to draw and URDFs, no collision hulls.
MODEL_FILES = frozenset(p.name for p in MODELS_DIR.glob("*") if p.suffix in (".obj", ".urdf")
                        and not p.stem.endswith("_hull"))
_ROBOTS_DIR = Path(ontology.__file__).resolve().parent / "robots"
_KR = "http://knowrob.org/kb/knowrob.owl#"
_ROBOT_CLASSES = {"PR2": "pr2", "Boxy": "boxy"}
_ROUND = 5  # decimals of a pose number: 10 µm, 1e-5 of a quaternion


def model_file(name: str) -> Optional[Path]:
    """The path of a served model file, or None for any other name (no directories, no hulls)."""
    return MODELS_DIR / name if name in MODEL_FILES else None


def _mesh_url(obj: Optional[ObjectView], types: list[str]) -> Optional[str]:
    """The served mesh of an object: its CAD model's file stem, else its class, when the project
    has a mesh of that name (``package://robcog/Cup.dae`` and ``knowrob:Cup`` both give cup.obj)."""
    stems = []
    if obj is not None and obj.mesh:
        stems.append(re.split(r"[/\\]", obj.mesh)[-1].rsplit(".", 1)[0])
    stems += [t.split(":")[-1].split("#")[-1] for t in types]
    for stem in stems:
        name = f"{stem.lower()}.obj"
        if name in MODEL_FILES:
            return f"/api/models/{name}"
    return None


@lru_cache(maxsize=None)
def _object_sizes() -> dict[str, list[float]]:
    from sim.vr.objects import OBJECTS

    return {cls: [float(v) for v in model.size] for cls, model in OBJECTS.items()}


@lru_cache(maxsize=None)
def robot_body(name: str) -> Optional[dict[str, Any]]:
    """The robot's data file (``ontology/robots/<name>.json``) with the URL of its URDF."""
    path = _ROBOTS_DIR / f"{name}.json"
    if not re.fullmatch(r"[a-z0-9_]+", name) or not path.is_file():
        return None
    spec = json.loads(path.read_text(encoding="utf-8"))
    urdf = spec.get("urdf")
    return {**spec, "urdf": f"/api/models/{urdf}" if urdf in MODEL_FILES else None}


def _kind(name: str, types: list[str]) -> tuple[str, Optional[str]]:
    """The actor's kind for drawing (hand, head, robot, gripper, object) and its robot or arm."""
    locals_ = [t.split("#")[-1] for t in types]
    for cls in locals_:
        if cls in _ROBOT_CLASSES:
            return "robot", _ROBOT_CLASSES[cls]
    if "Gripper" in locals_:
        side = "left" if "Left" in name.split("_")[0] else "right" if "Right" in name.split("_")[0] else None
        return "gripper", side
    return actor_kind(name, types), None


def _actor(name: str, obj: Optional[ObjectView]) -> dict[str, Any]:
    types = obj.types if obj else []
    kind, detail = _kind(name, types)
    dims = obj.dimensions if obj else None
    if dims is None:  # the robot logs name classes only: the project's object models give the size
        dims = next((_object_sizes()[t.split("#")[-1]] for t in types if t.split("#")[-1] in _object_sizes()), None)
    return {"name": name, "iri": obj.iri if obj else None, "types": [short_name(x) for x in types],
            "kind": kind, "robot": detail if kind == "robot" else None, "arm": detail if kind == "gripper" else None,
            "dimensions": dims, "mesh": _mesh_url(obj, types)}


def _tracks(memory: Memory, info: EpisodeInfo, start: Optional[float], end: Optional[float],
            objects: dict[str, ObjectView]) -> list[dict[str, Any]]:
    table = memory.poses(info.id)
    out = []
    for name in table.actors():
        times, poses = table.samples(name)
        if not len(times):
            continue
        a = 0 if start is None else max(0, int(np.searchsorted(times, start, side="right")) - 1)
        b = len(times) if end is None else int(np.searchsorted(times, end, side="right"))
        if b <= a:
            continue
        out.append({**_actor(name, objects.get(name)),
                    "first": float(times[0]), "last": float(times[-1]), "samples": len(times),
                    "t": [float(v) for v in times[a:b]],
                    "p": np.round(np.asarray(poses[a:b], dtype=float), _ROUND).ravel().tolist()})
    return out


def _map_of(memory: Memory, info: EpisodeInfo) -> Optional[EpisodeInfo]:
    """The environment the episode names with ``knowrob:performedInMap``, if it is in the memory."""
    graph = memory.graph(info.id)
    wanted = {str(o) for o in graph.objects(URIRef(info.iri), URIRef(_KR + "performedInMap"))}
    return next((e for e in memory.episodes() if e.generation == "map" and e.iri in wanted), None)


def _backdrop(memory: Memory, env: EpisodeInfo) -> dict[str, Any]:
    """The environment's objects at their poses (t = 0), as static actors."""
    objects = {o.name: o for o in episode_objects(memory.graph(env.id), env.iri)}
    table = memory.poses(env.id)
    actors = []
    for name in table.actors():
        pose = table.pose_at(name, 0.0)
        if pose is not None:
            actors.append({**_actor(name, objects.get(name)), "pose": [round(v, _ROUND) for v in pose]})
    return {"id": env.id, "iri": env.iri, "short": short_name(env.iri), "actors": actors}


def episode_trajectories(memory: Memory, episode: str, start: Optional[float] = None,
                         end: Optional[float] = None) -> dict[str, Any]:
    """Every actor of ``episode`` with its samples in [start, end] (plus the one before start,
    which holds at start), its shape, the episode's map and robot body.

    ``span`` is the episode's time range widened to its first and last sample (a sample may
    come after the logged end time, which is rounded).
    """
    info = memory.info(episode)
    objects = {o.name: o for o in episode_objects(memory.graph(info.id), info.iri)}
    tracks = _tracks(memory, info, start, end, objects)
    env = _map_of(memory, info) if info.generation != "map" else None
    robots = sorted({t["robot"] for t in tracks if t["robot"]})
    first = min((t["first"] for t in tracks), default=info.start)
    last = max((t["last"] for t in tracks), default=info.end)
    return {
        "episode": info.id, "generation": info.generation, "start": info.start, "end": info.end,
        "span": [min(info.start, first), max(info.end, last)], "first_sample": first, "last_sample": last,
        "window": [start, end], "tracks": tracks,
        "map": _backdrop(memory, env) if env is not None else None,
        "robots": {r: robot_body(r) for r in robots},
    }
