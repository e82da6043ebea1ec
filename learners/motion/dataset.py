"""The teleoperation demonstrations, read back from the memory with bone_pose/5 and actor_trajectory/5.

A demonstration is an episode whose experiment's ``taskContext`` reads
``"Grasp the box with the left hand from <approach> at position <position>"`` and that has a
``GraspingSomething`` of a box performed by a skeletal actor (the humanoid). Its frames are
sampled at :data:`FRAME_HZ` from 0 to the grasp's end: the 20 bones with ``bone_pose/5`` at
each frame time (float32 stamps, as the logger wrote them, so a frame's own sample is found)
and the box from ``actor_trajectory/5``, taken nearest-before. Poses are
``[x, y, z, qx, qy, qz, qw]``, metres, map.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any, Protocol, Sequence

import numpy as np

__all__ = ["BONES", "FRAME_HZ", "Demonstration", "frame_times", "read_demonstration", "read_demonstrations", "split"]

#: The humanoid's 20 moving parts, as logged (``ontology/robots/upper_body/humanoid.json``).
BONES: tuple[str, ...] = ("head", "neck", "shoulder_l", "shoulder_r", "upperarm_l", "upperarm_r", "elbow_l", "elbow_r",
                          "wrist_l", "wrist_r", "thumb_l", "index_l", "middle_l", "ring_l", "pinky_l",
                          "thumb_r", "index_r", "middle_r", "ring_r", "pinky_r")
#: Frames per second of a read demonstration.
FRAME_HZ = 20
#: Seconds past the grasp's end up to which the box's samples are read: the OWL end time has 6
#: decimals, the raw stamps are float32 (timepoint_0.2 is 0.2, its sample 0.200000003).
_SLACK = 1e-3
_CONTEXT = re.compile(r"from (?P<approach>[\w-]+) at position (?P<position>\w+)$")
_FIND = ("episode_tag(E, Tag), sub_atom(Tag, 0, _, _, '{prefix}'), property(E, taskContext, C), "
         "occurs(E, G, _, End), type(G, 'GraspingSomething'), property(G, objectActedOn, B), "
         "property(G, performedBy, H)")


class _Engine(Protocol):
    def query(self, text: str, limit: int | None = None, sandboxed: bool = False) -> Any: ...


@dataclass(frozen=True)
class Demonstration:
    """One demonstration: ``tag``, ``approach``, ``position``; ``parts`` (T, 20, 7) and ``box`` (T, 7) at
    ``times`` (T,), seconds from the episode's start."""

    tag: str
    approach: str
    position: str
    times: np.ndarray
    parts: np.ndarray
    box: np.ndarray

    @property
    def frames(self) -> np.ndarray:
        """(T, 147): the 20 parts' poses then the box's, per frame."""
        return np.concatenate([self.parts.reshape(len(self.times), -1), self.box], axis=1)


def _atom(text: str) -> str:
    return "'" + text.replace("\\", "\\\\").replace("'", "\\'") + "'"


def frame_times(end: float, hz: int = FRAME_HZ) -> list[float]:
    """Frame times 0, 1/hz, … up to ``end`` (s), as float32 values (the logger's clock)."""
    n = int(np.floor(end * hz + 1e-6)) + 1
    return [float(np.float32(k / hz)) for k in range(n)]


def read_demonstration(engine: _Engine, episode: str, humanoid: str, box: str, end: float, tag: str,
                       context: str) -> Demonstration:
    """The frames of one demonstration (its episode, humanoid and box IRIs, grasp end, tag, taskContext)."""
    m = _CONTEXT.search(context)
    if m is None:
        raise ValueError(f"expected a taskContext '... from <approach> at position <position>', got {context!r}")
    times = frame_times(end)
    ts = "[" + ",".join(repr(t) for t in times) + "]"
    bones = "[" + ",".join(_atom(b) for b in BONES) + "]"
    goal = (f"findall(P, (member(T, {ts}), member(Bo, {bones}), bone_pose({_atom(episode)}, {_atom(humanoid)}, Bo, T, P)), Ps), "
            f"actor_trajectory({_atom(episode)}, {_atom(box)}, 0, {end + _SLACK!r}, Tr)")
    sol = engine.query(goal)[0]
    parts = np.asarray(sol["Ps"], dtype=float)
    if parts.shape != (len(times) * len(BONES), 7):
        raise ValueError(f"expected {len(BONES)} bone poses at each of {len(times)} frames of {tag}, got {parts.shape}")
    stamps = np.array([s["args"][0] for s in sol["Tr"]], dtype=float)
    poses = np.array([s["args"][1] for s in sol["Tr"]], dtype=float)
    idx = np.clip(np.searchsorted(stamps, np.asarray(times), side="right") - 1, 0, len(stamps) - 1)
    return Demonstration(tag, m["approach"], m["position"], np.asarray(times), parts.reshape(len(times), len(BONES), 7),
                         poses[idx])


def read_demonstrations(engine: _Engine, prefix: str = "Teleop_") -> list[Demonstration]:
    """Every demonstration whose episode tag starts with ``prefix``, sorted by tag."""
    rows = engine.query(_FIND.format(prefix=prefix.replace("'", "")), limit=100000)
    return sorted((read_demonstration(engine, r["E"], r["H"], r["B"], float(r["End"]), str(r["Tag"]), str(r["C"]))
                   for r in rows), key=lambda d: d.tag)


def split(demos: Sequence[Demonstration], n_train: int = 53) -> tuple[list[Demonstration], list[Demonstration]]:
    """Training and test demonstrations: per (position, approach) the takes in order, dealt out so that
    ``n_train`` of them train (the literature's 53 of 75): take k of every group before take k + 1."""
    order = sorted(demos, key=lambda d: (int(d.tag.rsplit("_", 1)[1]), d.position, d.approach))
    return sorted(order[:n_train], key=lambda d: d.tag), sorted(order[n_train:], key=lambda d: d.tag)
