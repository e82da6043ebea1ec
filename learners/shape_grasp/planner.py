"""The grasp plan for a segmented cloud: class, best demonstration, grasp pose, hand shapes, approach.

:class:`GraspPlanner` reads the demonstrations from the memory (:mod:`.demos`) whenever the
memory's catalog changed, trains the view classifier on their stored views (:mod:`.recognise`,
stored in the model directory when one is given) and plans:

1. the class: given, else recognised from the request's views and its cloud's size;
2. the candidates: the demonstrations of that class;
3. the current cloud (a seeded sample of :data:`CLOUD_POINTS`) is split into ``clusters``
   K-means clusters (one for ``registration="whole"``) and every candidate's cloud
   (object frame, clustered once and cached) is registered onto it (:mod:`.registration`);
4. with ``upright`` (the table prior): registrations that turn the object over (its demonstrated up axis more
   than 30 degrees from the table's normal, :data:`.registration.MAX_TILT`) rank behind the
   upright ones, for ``clusters`` and ``whole`` alike;
   the candidate with the highest match rate wins; among near-ties (within :data:`TIE_MARGIN`),
   with ``experience``, a demonstration whose carried grasps failed more often than they held in
   the robot's own episodes (:mod:`.experience`) ranks behind the others, then the grasp side
   decides; its transform carries the demonstrated grasp pose and approach into the map;
5. the approach: the DMP of the demonstrated approach from the hand's start to the grasp pose
   (or the straight line, ``motion="line"``), orientation set to the grasp's (:mod:`.motion`).
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Optional, Sequence

import numpy as np

from kb.memory import Memory
from kb.pose import matrix_from_pose, pose_compose, pose_from_matrix
from learners.shape_grasp.demos import Demonstration, read_demonstrations
from learners.shape_grasp.experience import Experience
from learners.shape_grasp.hand import Hand, load_hand
from learners.shape_grasp.model_file import save_classifier
from learners.shape_grasp.motion import MOTIONS, trajectory
from learners.shape_grasp.recognise import ViewClassifier, cloud_size, view_from_png
from learners.shape_grasp.registration import ClusteredCloud, Registration, _tree, cluster_cloud, register_all, sample_points

__all__ = ["CLOUD_POINTS", "DEFAULT_CLUSTERS", "REGISTRATIONS", "GraspPlan", "GraspPlanner"]

#: Points of the current cloud that are clustered and matched against.
CLOUD_POINTS = 1500
#: K-means clusters per cloud unless a request says otherwise.
DEFAULT_CLUSTERS = 8
#: Match rates this close to the best count as ties (broken by the demonstrated grasp side).
TIE_MARGIN = 0.02
#: The registration methods by name.
REGISTRATIONS = ("clusters", "whole")


@dataclass
class GraspPlan:
    """A plan: class, its probability (1.0 when given), the demonstration, tool poses in the map,
    the hand's pre-shape, closure and squeeze depth (the demonstration's, None when it has none)."""

    cls: str
    class_probability: float
    episode: str
    obj: str
    grasp_pose: list[float]
    match_rate: float
    preshape: list[float]
    closure: list[float]
    trajectory: np.ndarray
    timings: dict[str, float]
    squeeze: Optional[list[float]] = None

    def as_json(self) -> dict[str, Any]:
        """The plan as the HTTP API answers it."""
        return {"class": self.cls, "class_probability": self.class_probability, "episode": self.episode,
                "object": self.obj, "grasp_pose": self.grasp_pose, "match_rate": self.match_rate,
                "preshape": self.preshape, "closure": self.closure, "squeeze": self.squeeze,
                "trajectory": [[float(v) for v in row] for row in self.trajectory], "timings": self.timings}


class GraspPlanner:
    """Plans grasps from the demonstrations in ``memory``.

    Parameters
    ----------
    memory : the memory whose demonstrations (episodes with stored clouds) are read
    hand : the hand (default: ``ontology/robots/hand16.json``)
    models : where the trained view classifier is stored (None: not stored)
    tolerance : metres, the distance within which a point counts as matched
    seed : seeds the samples and K-means
    """

    def __init__(self, memory: Memory, hand: Optional[Hand] = None, models: Optional[Path] = None,
                 tolerance: float = 0.01, seed: int = 0) -> None:
        self.memory, self.hand, self.models = memory, hand or load_hand(), models
        self.tolerance, self.seed = tolerance, seed
        self._generation = -1
        self.demos: list[Demonstration] = []
        self.classifier: Optional[ViewClassifier] = None
        self._clustered: dict[tuple[int, int], ClusteredCloud] = {}
        self._has_clouds: dict[tuple[str, str], bool] = {}
        self._versions: Optional[tuple[tuple[str, str], ...]] = None
        self.experience = Experience(memory)

    def _demo_versions(self) -> tuple[tuple[str, str], ...]:
        """(id, version) of the stored episodes that hold clouds; each version is looked at once."""
        out = []
        for info in self.memory.episodes():
            key = (info.id, info.version)
            if key not in self._has_clouds:
                self._has_clouds[key] = info.generation != "map" and bool(self.memory.point_clouds(info.id))
            if self._has_clouds[key]:
                out.append(key)
        return tuple(out)

    def refresh(self) -> None:
        """Re-read the demonstrations and retrain the classifier if episodes with clouds came, went or changed.

        Other ingests cost one look at the catalog; a robot episode's grasp outcomes are counted once.
        """
        self.memory.refresh()
        if self.memory.generation == self._generation:
            return
        self.experience.refresh()
        versions = self._demo_versions()
        self._generation = self.memory.generation
        if versions == self._versions:
            return
        self.demos = read_demonstrations(self.memory, self.hand, [e for e, _ in versions])
        self._clustered = {}
        views, labels, episodes, sizes = [], [], [], []
        for d in self.demos:
            size = cloud_size(d.cloud)
            for png in d.images:
                views.append(view_from_png(png))
                labels.append(d.cls)
                episodes.append(d.episode)
                sizes.append(size)
        self.classifier = ViewClassifier.fit(views, labels, sizes) if len(set(labels)) >= 2 else None
        if self.classifier is not None and self.models is not None:
            save_classifier(self.models, self.classifier, episodes, labels)
        for k in (1, DEFAULT_CLUSTERS):  # cluster every demonstrated cloud now, not during a plan
            for i in range(len(self.demos)):
                self._demo_cloud(k, i)
        self._versions = versions

    def classes(self) -> list[str]:
        """The classes that have demonstrations."""
        self.refresh()
        return sorted({d.cls for d in self.demos})

    def _demo_cloud(self, k: int, index: int) -> ClusteredCloud:
        key = (k, index)
        if key not in self._clustered:
            pts = sample_points(self.demos[index].cloud, CLOUD_POINTS, self.seed)
            self._clustered[key] = cluster_cloud(pts, k, self.seed)
        return self._clustered[key]

    def recognise(self, images: Sequence[bytes], points: np.ndarray) -> tuple[str, float]:
        """The class of the views (PNG bytes) of the cloud ``points`` and its probability; ValueError without a classifier."""
        self.refresh()
        if self.classifier is None:
            raise ValueError(f"expected demonstrations with views of two classes or more to recognise from, "
                             f"got views of {sorted({d.cls for d in self.demos if d.images})!r}; give the class")
        return self.classifier.predict([view_from_png(b) for b in images], cloud_size(points))

    def _class(self, images: Sequence[bytes], cls: Optional[str], points: np.ndarray) -> tuple[str, float]:
        if cls is not None:
            if cls not in self.classes():
                raise ValueError(f"expected a class with demonstrations ({self.classes()!r}), got {cls!r}")
            return cls, 1.0
        if not images:
            raise ValueError("expected views to recognise the class from or the class, got neither")
        return self.recognise(images, points)

    def best_match(self, points: np.ndarray, cls: str, clusters: int, registration: str,
                   exclude: Sequence[str] = (), upright: bool = False, experience: bool = True
                   ) -> tuple[int, Registration]:
        """The candidate demonstration (index) of ``cls`` whose cloud registers best onto ``points`` (map).

        Registrations within :data:`TIE_MARGIN` of the best match rate are the object's
        near-symmetries (a handle turned over fits as well); among them the one whose grasp
        orientation in the map is closest to its demonstration's own (the side the demonstrator
        chose to grasp from) wins; with ``experience``, a demonstration whose grasps failed more often
        than they held in the robot's own episodes ranks behind the others first. ``upright``: the
        table prior (the object stands on the table as the demonstrated ones did): registrations
        that turn it over count only when none is upright.
        """
        if registration not in REGISTRATIONS:
            raise ValueError(f"expected a registration among {REGISTRATIONS!r}, got {registration!r}")
        k = 1 if registration == "whole" else clusters
        candidates = [i for i, d in enumerate(self.demos) if d.cls == cls and d.episode not in exclude]
        if not candidates:
            raise ValueError(f"expected a demonstration of class {cls!r} to match against, got none")
        current = cluster_cloud(sample_points(points, CLOUD_POINTS, self.seed), k, self.seed)
        tree = _tree(current.points)
        found = [(i, reg) for i in candidates
                 for reg in register_all(current, self._demo_cloud(k, i), self.tolerance, self.seed, tree,
                                         self._up(i) if upright else None)]
        standing = [(i, reg) for i, reg in found if reg.upright]
        found = standing or found  # the table prior: an object standing on the table is not turned over
        top = max(reg.match_rate for _, reg in found)
        near = [(i, reg) for i, reg in found if reg.match_rate >= top - TIE_MARGIN]
        failing = {i: experience and self.experience.of(self.demos[i].episode).failing for i, _ in near}
        return min(near, key=lambda ir: (failing[ir[0]], self._turn(ir[0], ir[1]), -ir[1].match_rate))

    def _up(self, index: int) -> np.ndarray:
        """The up axis (map +z when demonstrated, the object stood on the table) in demonstration ``index``'s object frame."""
        return np.asarray(matrix_from_pose(list(self.demos[index].object_pose))[2, :3], dtype=float)

    def _turn(self, index: int, reg: Registration) -> float:
        """Angle (rad) between the grasp ``reg`` carries into the map and the demonstrated one there."""
        d = self.demos[index]
        demonstrated = matrix_from_pose(pose_compose(list(d.object_pose), list(d.grasp)))[:3, :3]
        carried = reg.matrix[:3, :3] @ matrix_from_pose(list(d.grasp))[:3, :3]
        c = (np.trace(demonstrated.T @ carried) - 1.0) / 2.0
        return float(np.arccos(np.clip(c, -1.0, 1.0)))

    def plan(self, points: np.ndarray, start: Sequence[float], images: Sequence[bytes] = (), cls: Optional[str] = None,
             clusters: int = DEFAULT_CLUSTERS, registration: str = "clusters", motion: str = "dmp", steps: int = 100,
             exclude: Sequence[str] = (), upright: bool = False, experience: bool = True) -> GraspPlan:
        """The grasp plan for ``points`` (N, 3, map) with the hand's tool frame at ``start`` (7, map).

        ``upright``: the object stands on a table (normal map +z) as the demonstrated ones did:
        the table prior of :meth:`best_match`; ``experience``: the robot's own grasp outcomes rank
        near-tied demonstrations (:meth:`best_match`).
        """
        if motion not in MOTIONS:
            raise ValueError(f"expected a motion among {MOTIONS!r}, got {motion!r}")
        t0 = time.perf_counter()
        self.refresh()
        t1 = time.perf_counter()
        name, prob = self._class(images, cls, np.asarray(points, dtype=float))
        t2 = time.perf_counter()
        index, reg = self.best_match(np.asarray(points, dtype=float), name, clusters, registration, exclude, upright,
                                     experience)
        t3 = time.perf_counter()
        demo = self.demos[index]
        obj2map = pose_from_matrix(reg.matrix)
        grasp = pose_compose(obj2map, demo.grasp)
        m = reg.matrix
        approach = demo.approach[:, :3] @ m[:3, :3].T + m[:3, 3]
        traj = trajectory(motion, demo.approach_t, approach, list(start)[:3], grasp, steps)
        t4 = time.perf_counter()
        timings = {"demonstrations_s": t1 - t0, "recognition_s": t2 - t1, "registration_s": t3 - t2,
                   "motion_s": t4 - t3, "total_s": t4 - t0}
        return GraspPlan(name, prob, demo.episode, demo.obj, [float(v) for v in grasp], reg.match_rate,
                         demo.preshape.tolist(), demo.closure.tolist(), traj, timings,
                         None if demo.squeeze is None else [float(v) for v in demo.squeeze])

    def plan_stored(self, episode: str, obj: str, clusters: int = DEFAULT_CLUSTERS, registration: str = "clusters") -> GraspPlan:
        """The plan for a stored cloud against the other episodes' demonstrations (class from its views)."""
        self.refresh()
        points = np.asarray(self.memory.point_cloud(episode, obj), dtype=float)
        name = obj.rsplit("#", 1)[-1]
        views = [v for k, v in sorted(self.memory.images(episode).items()) if k.rsplit("_", 1)[0] == name]
        own = next((d for d in self.demos if d.episode == episode and d.obj == name), None)
        cls = None if (views and self.classifier is not None) or own is None else own.cls
        # The hand starts where the demonstrator's did (the map's origin without a demonstration).
        start = pose_compose(own.object_pose, own.approach[0]) if own is not None else [0.0] * 6 + [1.0]
        return self.plan(points, start, views, cls, clusters, registration, "dmp", 50, exclude=[episode])
