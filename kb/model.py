"""The episode model shared by readers, stores and the Prolog mirror.

Conventions (stated once, used everywhere):

* times are seconds (float64) since the episode's start;
* a pose is ``[x, y, z, qx, qy, qz, qw]``: metres, map frame, right-handed,
  quaternion x-y-z-w (see :mod:`kb.pose`);
* an actor's samples are delta-encoded: a sample exists only when it moved, so
  the pose at time t is the latest sample at or before t.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Iterable, Optional, Sequence

import numpy as np
import rdflib

__all__ = ["PoseTable", "Episode", "CONVENTIONS", "BONE_SEPARATOR", "MAX_TIME", "MAX_POSE_VALUE", "EPISODE_ID", "time_problem"]

#: How the pose values of an episode were read: already metres and right-handed
#: ("ros"), or converted here from raw Unreal centimetres, left-handed ("unreal").
CONVENTIONS = ("ros", "unreal")

#: Track names of bones are ``<actor><BONE_SEPARATOR><bone>`` (``RightHand_uNGy/palm_r``).
BONE_SEPARATOR = "/"

#: Latest time (seconds since the episode's start) a log may give: about 116 days, far
#: beyond any recorded episode (minutes to hours), so a larger one is a corrupt value.
MAX_TIME = 1e7

#: Largest magnitude of a pose value: poses are stored as float32, beyond which a value is infinite.
MAX_POSE_VALUE = float(np.finfo(np.float32).max)

#: What an episode id (the memory's key, a directory name) may be.
EPISODE_ID = re.compile(r"^[A-Za-z0-9_.\-]{1,128}$")


def time_problem(t: float) -> Optional[str]:
    """Why ``t`` is not a valid time in a log (not finite, negative, beyond :data:`MAX_TIME`), or None."""
    try:
        finite = math.isfinite(t)
    except OverflowError:  # an int beyond float range
        finite = False
    if not finite:
        return f"expected a finite time in seconds, got {t!r}"
    if not 0 <= t <= MAX_TIME:
        return f"expected a time from 0 to {MAX_TIME:g} s, got {t!r}"
    return None


@dataclass
class PoseTable:
    """Pose samples of many tracks (actors and their bones), columnar and sorted.

    Attributes
    ----------
    tracks : list of str
        Track names; actors by their short name (``Bowl_10xN6``), bones as
        ``actor/bone``.
    offsets : ndarray, shape (len(tracks) + 1,), int64
        Samples of track k are rows ``offsets[k]:offsets[k+1]``.
    times : ndarray, shape (n,), float64, seconds
        Sample times, ascending within each track.
    poses : ndarray, shape (n, 7), float32
        ``x, y, z`` metres (map frame) and ``qx, qy, qz, qw``.
    """

    tracks: list[str]
    offsets: np.ndarray
    times: np.ndarray
    poses: np.ndarray

    def __post_init__(self) -> None:
        self.offsets = np.asarray(self.offsets, dtype=np.int64)
        self.times = np.asarray(self.times, dtype=np.float64)
        self.poses = np.asarray(self.poses, dtype=np.float32)
        if self.offsets.shape != (len(self.tracks) + 1,):
            raise ValueError(f"expected {len(self.tracks) + 1} offsets, got shape {self.offsets.shape!r}")
        if self.poses.shape != (len(self.times), 7):
            raise ValueError(f"expected poses of shape ({len(self.times)}, 7), got {self.poses.shape!r}")
        self._index = {name: k for k, name in enumerate(self.tracks)}

    @classmethod
    def empty(cls) -> "PoseTable":
        """A table without tracks."""
        return cls([], np.zeros(1, np.int64), np.zeros(0), np.zeros((0, 7), np.float32))

    @classmethod
    def from_samples(
        cls, names: Sequence[str], times: Iterable[float], poses: Iterable[Sequence[float]]
    ) -> "PoseTable":
        """Build a table from unsorted ``(track name, time, pose)`` rows.

        Rows of one track with equal times keep their input order; the later
        one wins a lookup at that time.
        """
        names = list(names)
        t = np.asarray(list(times) if not isinstance(times, np.ndarray) else times, dtype=np.float64)
        p = np.asarray(list(poses) if not isinstance(poses, np.ndarray) else poses, dtype=np.float32).reshape(-1, 7)
        if not (len(names) == len(t) == len(p)):
            raise ValueError(f"expected equal lengths, got {len(names)} names, {len(t)} times, {len(p)} poses")
        tracks = sorted(set(names))
        index = {n: k for k, n in enumerate(tracks)}
        track = np.fromiter((index[n] for n in names), dtype=np.int64, count=len(names))
        order = np.lexsort((np.arange(len(t)), t, track))
        counts = np.bincount(track, minlength=len(tracks))
        offsets = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
        return cls(tracks, offsets, t[order], p[order])

    @classmethod
    def concat(cls, tables: Sequence["PoseTable"]) -> "PoseTable":
        """Merge tables (e.g. parts of one raw log) into one sorted table."""
        tables = [t for t in tables if len(t)]
        if not tables:
            return cls.empty()
        if len(tables) == 1:
            return tables[0]
        names: list[str] = []
        for t in tables:
            counts = np.diff(t.offsets)
            for name, c in zip(t.tracks, counts):
                names.extend([name] * int(c))
        return cls.from_samples(
            names, np.concatenate([t.times for t in tables]), np.concatenate([t.poses for t in tables])
        )

    def __len__(self) -> int:
        return int(len(self.times))

    def track_index(self, name: str) -> Optional[int]:
        """Index of track ``name`` or None."""
        return self._index.get(name)

    def samples(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """Times (n,) and poses (n, 7) of one track; empty arrays if unknown."""
        k = self._index.get(name)
        if k is None:
            return np.zeros(0), np.zeros((0, 7), np.float32)
        a, b = int(self.offsets[k]), int(self.offsets[k + 1])
        return self.times[a:b], self.poses[a:b]

    def pose_at(self, name: str, t: float) -> Optional[list[float]]:
        """The latest pose of ``name`` at or before ``t`` (seconds), or None."""
        k = self._index.get(name)
        if k is None:
            return None
        a, b = int(self.offsets[k]), int(self.offsets[k + 1])
        i = int(np.searchsorted(self.times[a:b], t, side="right")) - 1
        if i < 0:
            return None
        return [float(v) for v in self.poses[a + i]]

    def actors(self) -> list[str]:
        """Track names that are actors, not bones."""
        return [n for n in self.tracks if BONE_SEPARATOR not in n]


@dataclass
class Episode:
    """One recorded episode: its symbolic graph and its pose samples.

    Attributes
    ----------
    id : str
        The episode tag (``knowrob:experiment`` literal, e.g. ``u_0``, ``RvYS``);
        the key of the episode in the memory.
    iri : str
        IRI of the experiment individual.
    generation : str
        Which logger wrote it: ``"2016"``, ``"2017"``, ``"2020"``, ``"2021"``, ``"robot"`` or
        ``"neem"`` (a KnowRob-2 NEEM); ``"map"`` for an environment (a semantic map ingested on its own).
    graph : rdflib.Graph
        All triples of the episode (events, objects, semantic map).
    poses : PoseTable
        Pose samples (may be empty: the 2016 logs have none).
    convention : str or None
        How the poses were read (one of :data:`CONVENTIONS`); None without poses.
    sources : list of str
        Files the episode was read from.
    warnings : list of str
        What the reader noticed but read anyway (e.g. a NEEM without triples); not stored.
    clouds : dict of str to ndarray
        Point clouds by object local name, shape (N, 3), float32, metres, map frame at t = 0
        (``PointClouds/<Object>.ply`` of a demonstration, :mod:`kb.readers.perception`).
    images : dict of str to bytes
        PNG views by ``<Object>_<k>`` (``Images/<Object>_<k>.png``).
    """

    id: str
    iri: str
    generation: str
    graph: rdflib.Graph
    poses: PoseTable = field(default_factory=PoseTable.empty)
    convention: Optional[str] = None
    sources: list[str] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    clouds: dict[str, np.ndarray] = field(default_factory=dict)
    images: dict[str, bytes] = field(default_factory=dict)
