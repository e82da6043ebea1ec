"""Answering motion-parameter questions from the learned models (the ``learned`` source).

:class:`LearnedAnswers` is the handler the query engine calls for
``motion_parameter(P, Type, [source(learned)|...], Cs)`` (and ``source(auto)``): it gets
the question as a dict, answers it from the models in a :class:`~learners.store.ModelStore`
directory and returns candidates, or None when no model answers (``auto`` then asks the
heuristics, ``learned`` reports the missing model).

* ``grasp``: the grasp model's ranking for the object type, the robot-facing and
  supporting faces and the distance from where the robot stands (``base_pose``) to the
  object (``object_pose``), with the arm (``arm``); grasps the object does not have are
  dropped.
* ``base_location_for_grasping`` / ``base_location_for_placing``: base positions on a
  lattice over the robot's reach ring around the object (``object_pose``) or its target
  (``target_pose``), each scored by the combination (type, ``grasp``, the face the robot
  would face from there, the supporting face, ``arm``) — P(success | position) times the
  success density, so places far from any experience score low — and drawn from that
  distribution without replacement (seeded), best first. The engine drops the ones whose
  footprint collides with furniture.

The request (from ``queries/params.pl``): ``{"parameter", "type" (class local name),
"robot", "reach": [min, max], "grasps": [...], "samples", "seed", "object_pose",
"target_pose", "base_pose", "arm", "grasp"}``; poses ``[x, y, z, qx, qy, qz, qw]``, metres,
map; ``reach`` is the robot body's ring (``ontology/robots/<robot>.json``), required for the
base locations. Models are reloaded when a file in the directory changes.
"""
from __future__ import annotations

import math
import os
import zlib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from learners.base_model import BaseLocationModel, ring_grid
from learners.errors import InvalidRecord, NoModel
from learners.faces import object_xy_from_map, robot_facing_face, robot_facing_faces, supporting_face
from learners.grasp_model import GraspModel
from learners.store import ModelStore

__all__ = ["GRID_STEP", "LearnedAnswers"]

#: Lattice spacing of the base-location grid, metres.
GRID_STEP = 0.05
#: Candidates drawn per asked sample, before the engine drops the colliding ones.
OVERSAMPLE = 4

_BASES = {"base_location_for_grasping": "object_pose", "base_location_for_placing": "target_pose"}


def _pose(request: Mapping[str, Any], key: str) -> np.ndarray | None:
    value = request.get(key)
    if value is None:
        return None
    pose = np.asarray(value, dtype=np.float64)
    if pose.shape != (7,) or not np.all(np.isfinite(pose)):
        raise InvalidRecord(key, "7 finite numbers [x, y, z, qx, qy, qz, qw]", value)
    return pose


def _reach(request: Mapping[str, Any]) -> tuple[float, float]:
    """The request's ``reach`` ring (min, max), metres: the robot body's, which the engine sends."""
    value = request.get("reach")
    if (isinstance(value, (list, tuple)) and len(value) == 2
            and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)
            and 0.0 <= value[0] < value[1]):
        return float(value[0]), float(value[1])
    raise InvalidRecord("reach", "[min, max] metres with 0 <= min < max (the robot's reach ring)", value)


def _facing(points: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Base poses at ``points`` (n, 2) facing ``target``, shape (n, 7)."""
    yaw = np.arctan2(target[1] - points[:, 1], target[0] - points[:, 0])
    out = np.zeros((len(points), 7))
    out[:, :2] = points
    out[:, 5], out[:, 6] = np.sin(yaw / 2.0), np.cos(yaw / 2.0)
    return out


class LearnedAnswers:
    """The learned source over the models in ``directory`` (see the module docstring)."""

    def __init__(self, directory: str | os.PathLike[str]) -> None:
        self.directory = Path(directory)
        self.store = ModelStore(self.directory)
        self._stamp: tuple[int, int] | None = None
        self._grasp: GraspModel | None = None
        self._grasp_evidence = ""
        self._base: BaseLocationModel | None = None

    # -- models ---------------------------------------------------------------------------------

    def _files_stamp(self) -> tuple[int, int]:
        newest, count = 0, 0
        if self.directory.is_dir():
            for root, _, files in os.walk(self.directory):
                for name in files:
                    if name.endswith(".json"):
                        count += 1
                        newest = max(newest, os.stat(os.path.join(root, name)).st_mtime_ns)
        return newest, count

    def refresh(self) -> None:
        """Reload the models if a file changed since the last load (with MongoDB, after bringing the files up to date)."""
        self.store.pull()
        stamp = self._files_stamp()
        if stamp == self._stamp:
            return
        self._stamp = stamp
        infos = {i.kind: i for i in self.store.list()} if stamp[1] else {}
        try:
            self._grasp = self.store.grasp_model() if "grasp" in infos else None
        except NoModel:
            self._grasp = None
        if self._grasp is not None:
            self._grasp_evidence = f"grasp model v{infos['grasp'].version}"
        try:
            self._base = self.store.base_model() if "base-location" in infos else None
        except NoModel:
            self._base = None

    # -- answers --------------------------------------------------------------------------------

    def __call__(self, request: Mapping[str, Any]) -> list[dict[str, Any]] | None:
        """Candidates ``{"value", "score", "evidence"}`` best first, or None if no model answers."""
        self.refresh()
        parameter = request.get("parameter")
        try:
            if parameter == "grasp":
                return self._grasps(request)
            if parameter in _BASES:
                return self._bases(request, _BASES[parameter])
            if parameter == "motion_models":  # the Prolog listing of queries/motions.pl
                return [{"value": i.key, "score": i.version, "evidence": {"trained_at": i.trained_at,
                         "episodes": len(i.episodes), "counts": i.counts}} for i in self.store.list("motion")]
        except NoModel:
            return None
        return None

    def _grasps(self, request: Mapping[str, Any]) -> list[dict[str, Any]] | None:
        obj, base, arm = _pose(request, "object_pose"), _pose(request, "base_pose"), request.get("arm")
        if self._grasp is None or obj is None or base is None or arm is None:
            return None
        rff, sf = robot_facing_face(obj, base), supporting_face(obj)
        distance = float(math.hypot(obj[0] - base[0], obj[1] - base[1]))
        allowed = request.get("grasps") or None
        ranked = self._grasp.predict(str(request["type"]), rff, sf, str(arm), distance, allowed_grasps=allowed)
        return [{"value": g, "score": float(p), "evidence": self._grasp_evidence} for g, p in ranked]

    def _bases(self, request: Mapping[str, Any], pose_key: str) -> list[dict[str, Any]] | None:
        target, arm, grasp = _pose(request, pose_key), request.get("arm"), request.get("grasp")
        if self._base is None or target is None or arm is None or grasp is None:
            return None
        r_min, r_max = _reach(request)
        points = ring_grid(target, r_min, r_max, GRID_STEP)
        poses = _facing(points, target)
        sf = supporting_face(target)
        heading = np.zeros((len(points), 3))
        heading[:, :2] = target[:2] - points
        heading /= np.maximum(np.linalg.norm(heading, axis=1, keepdims=True), 1e-12)
        rffs = robot_facing_faces(target, heading)
        uv = object_xy_from_map(target, points)
        score = np.zeros(len(points))
        names = np.asarray(rffs)
        for rff in sorted(set(rffs)):
            rows = names == rff
            key = (str(request["type"]), str(grasp), rff, sf, str(arm))
            try:
                posterior = self._base.success_probability(key, uv[rows], "posterior")
                density = self._base.success_probability(key, uv[rows], "joint")
            except NoModel:
                continue
            score[rows] = posterior * density
        total = float(score.sum())
        if not total > 0.0:
            return None
        p = score / total
        n = min(OVERSAMPLE * int(request.get("samples", 10)), int(np.count_nonzero(p)))
        seed = zlib.crc32(f"{request.get('seed', 0)}|{pose_key}|{grasp}|{arm}".encode())
        idx = np.random.default_rng(seed).choice(len(points), size=n, replace=False, p=p)
        idx = idx[np.argsort(-p[idx], kind="stable")]
        return [{"value": [float(v) for v in poses[i]], "score": float(p[i]), "evidence": "base-location model"}
                for i in idx]
