"""Demonstrations read back from the memory (never from the simulator).

A demonstration is one ``knowrob:GraspingSomething`` event of a stored episode whose
``knowrob:objectActedOn`` has a stored point cloud. From the memory alone
(:meth:`kb.memory.Memory.graph`, :meth:`~kb.memory.Memory.poses` — the Python side of
``actor_pose/4`` and ``bone_pose/5`` — and :meth:`~kb.memory.Memory.point_clouds`):

* the object's class (its ``rdf:type``) and its pose at t = 0 (the latest sample at or before 0,
  else its first);
* the cloud moved into the object's frame: ``p_obj = inv(object2map(0)) · p_map``;
* the hand: the actor with a ``palm`` bone (named ``Hand`` by the lab); its tool frame is the palm
  bone composed with hand16.json's palm → tool frame;
* the grasp pose: the tool frame at the grasp event's start, in the object frame;
* the approach: the tool frame's samples from the episode's start to the grasp's start (the palm
  bone's own sample times), in the object frame;
* the pre-shape: the joint angles at the grasp's start; the closure: at its end;
* the squeeze: the grasp event's ``knowrob:squeezeDepth`` (16 radians, the hand's joint order, one
  space-separated string): how far the operator's tracked finger targets went past the closure;
  None when the event has none.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional, Sequence

import numpy as np
import rdflib
from rdflib import URIRef

from kb.memory import Memory
from kb.model import BONE_SEPARATOR, PoseTable
from kb.pose import matrix_from_pose, pose_compose, pose_invert, poses_relative
from kb.readers.eventdata import time_from_timepoint
from learners.shape_grasp.hand import Hand

__all__ = ["Demonstration", "read_demonstrations", "hand_actor", "cloud_in_frame", "squeeze_of"]

_KR = "http://knowrob.org/kb/knowrob.owl#"


@dataclass
class Demonstration:
    """One demonstrated grasp (object frame = the object's frame at t = 0).

    Attributes
    ----------
    episode, obj, cls : episode id, object local name, class local name (``Hammer``)
    object_pose : the object's map pose at t = 0, (7,)
    cloud : the object's cloud in its frame, shape (N, 3), metres
    grasp : the tool frame's pose in the object frame at the grasp's start, (7,)
    approach_t : seconds from the episode's start, shape (M,), ending at the grasp's start
    approach : the tool frame's poses in the object frame at those times, shape (M, 7)
    preshape, closure : joint angles (16,), radians, at the grasp's start and end
    images : the object's PNG views (bytes), by view index order
    squeeze : the squeeze depth per joint (16,), radians, or None when not logged
    """

    episode: str
    obj: str
    cls: str
    object_pose: np.ndarray
    cloud: np.ndarray
    grasp: np.ndarray
    approach_t: np.ndarray
    approach: np.ndarray
    preshape: np.ndarray
    closure: np.ndarray
    images: list[bytes] = field(default_factory=list)
    squeeze: Optional[np.ndarray] = None


def cloud_in_frame(points: np.ndarray, frame2map: Sequence[float]) -> np.ndarray:
    """Points (N, 3) of the map in a frame whose map pose is ``frame2map`` (7,)."""
    m = matrix_from_pose(pose_invert(frame2map))
    return np.asarray(points, dtype=float) @ m[:3, :3].T + m[:3, 3]


def hand_actor(poses: PoseTable, palm: str) -> Optional[str]:
    """The actor with a ``palm`` bone track (``Hand`` first if several), or None."""
    found = [a for a in poses.actors() if poses.track_index(f"{a}{BONE_SEPARATOR}{palm}") is not None]
    found.sort(key=lambda a: (a != "Hand", a))
    return found[0] if found else None


def _times(graph: rdflib.Graph, ev: URIRef) -> tuple[Optional[float], Optional[float]]:
    out: list[Optional[float]] = []
    for p in ("startTime", "endTime"):
        ts = [time_from_timepoint(o) for o in graph.objects(ev, URIRef(_KR + p))]
        vals = [t for t in ts if t is not None]
        out.append(min(vals) if vals else None)
    return out[0], out[1]


def _class_of(graph: rdflib.Graph, obj: URIRef) -> Optional[str]:
    for c in graph.objects(obj, rdflib.RDF.type):
        text = str(c)
        if text.startswith(_KR):
            return text[len(_KR):]
    return None


def _first_pose(poses: PoseTable, track: str, t: float) -> Optional[list[float]]:
    pose = poses.pose_at(track, t)
    if pose is None:
        _, ps = poses.samples(track)
        pose = [float(v) for v in ps[0]] if len(ps) else None
    return pose


def _bones_at(poses: PoseTable, actor: str, hand: Hand, t: float) -> dict[str, list[float]]:
    out = {}
    for link in hand.links:
        p = _first_pose(poses, f"{actor}{BONE_SEPARATOR}{link}", t)
        if p is not None:
            out[link] = p
    return out


def _approach(poses: PoseTable, track: str, hand: Hand, obj2map: Sequence[float], t_grasp: float
              ) -> tuple[np.ndarray, np.ndarray]:
    ts, ps = poses.samples(track)
    keep = ts < t_grasp
    times = np.concatenate([ts[keep], [t_grasp]])
    palm = np.vstack([ps[keep].astype(float), [_first_pose(poses, track, t_grasp) or ps[0]]])
    tool = np.asarray([hand.tool_from_palm(p) for p in palm])
    o = np.asarray(obj2map, dtype=float)
    rel_p, rel_q = poses_relative(o[:3], o[3:], tool[:, :3], tool[:, 3:])
    return times, np.hstack([rel_p, rel_q])


def squeeze_of(graph: rdflib.Graph, ev: URIRef, joints: int) -> Optional[np.ndarray]:
    """The grasp event ``ev``'s ``knowrob:squeezeDepth`` as ``joints`` radians; None without one.

    ValueError naming the event and the text when it is not ``joints`` finite numbers.
    """
    texts = [str(o) for o in graph.objects(ev, URIRef(_KR + "squeezeDepth")) if isinstance(o, rdflib.Literal)]
    if not texts:
        return None
    try:
        values = np.asarray([float(v) for v in texts[0].split()], dtype=float)
    except ValueError:
        values = np.empty(0)
    if len(texts) != 1 or values.shape != (joints,) or not np.all(np.isfinite(values)):
        raise ValueError(f"expected one knowrob:squeezeDepth of {joints} numbers on {ev}, got {texts!r}")
    return values


def _demonstration(memory: Memory, episode: str, ev: URIRef, hand: Hand) -> Optional[Demonstration]:
    graph = memory.graph(episode)
    objs = [o for o in graph.objects(ev, URIRef(_KR + "objectActedOn")) if isinstance(o, URIRef)]
    start, end = _times(graph, ev)
    clouds = memory.point_clouds(episode)
    obj = next((o for o in objs if str(o).rsplit("#", 1)[-1] in clouds), None)
    if obj is None or start is None:
        return None
    name = str(obj).rsplit("#", 1)[-1]
    poses = memory.poses(episode)
    actor = hand_actor(poses, hand.palm)
    obj2map = _first_pose(poses, name, 0.0)
    cls = _class_of(graph, obj)
    if actor is None or obj2map is None or cls is None:
        return None
    palm_track = f"{actor}{BONE_SEPARATOR}{hand.palm}"
    palm_at = _first_pose(poses, palm_track, start)
    assert palm_at is not None  # hand_actor found the track
    grasp = pose_compose(pose_invert(obj2map), hand.tool_from_palm(palm_at))
    times, approach = _approach(poses, palm_track, hand, obj2map, start)
    images = memory.images(episode)
    views = [images[k] for k in sorted(images) if k.rsplit("_", 1)[0] == name]
    return Demonstration(
        episode=episode, obj=name, cls=cls, object_pose=np.asarray(obj2map), cloud=cloud_in_frame(clouds[name], obj2map),
        grasp=np.asarray(grasp), approach_t=times, approach=approach,
        preshape=hand.joint_angles(_bones_at(poses, actor, hand, start)),
        closure=hand.joint_angles(_bones_at(poses, actor, hand, end if end is not None else start)),
        images=views, squeeze=squeeze_of(graph, ev, len(hand.joints)))


def read_demonstrations(memory: Memory, hand: Hand, episodes: Optional[Sequence[str]] = None) -> list[Demonstration]:
    """Every demonstration of the memory (or of ``episodes``), in episode order."""
    out = []
    ids = list(episodes) if episodes is not None else [i.id for i in memory.episodes() if i.generation != "map"]
    grasping = URIRef(_KR + "GraspingSomething")
    for ep in ids:
        if not memory.point_clouds(ep):
            continue
        graph = memory.graph(ep)
        for ev in sorted(s for s in graph.subjects(rdflib.RDF.type, grasping) if isinstance(s, URIRef)):
            demo = _demonstration(memory, ep, ev, hand)
            if demo is not None:
                out.append(demo)
    return out
