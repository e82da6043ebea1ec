"""Registration of a demonstrated cloud onto the current one: K-means cluster pairs, then ICP.

The transform sought maps the demonstration's object frame onto the current map frame, so
that it carries the demonstrated grasp pose onto the current object.

``clusters`` (the method): both clouds are split into K clusters by K-means
(scikit-learn ``KMeans``, seeded). Every pair (current cluster i, demonstrated cluster j)
proposes the rigid transforms that put cluster j's centroid on cluster i's and its principal
axes (PCA) on cluster i's, in the four right-handed sign choices of the axes. Each proposal is
scored by its **match rate**: the fraction of the demonstrated cloud's points (a seeded sample of
:data:`COARSE_POINTS`, then :data:`SCORE_POINTS` for the best :data:`SHORTLIST`) that land within
``tolerance`` metres of the current cloud (a ``scipy.spatial.cKDTree`` over the current cloud).
The best :data:`REFINE` proposals are refined
by ICP of the whole clouds (``trimesh.registration.icp``, point-to-point, rigid: no scaling, no
reflection), and the refined transform with the highest match rate wins.

The table prior: the objects stand upright on a table whose normal is known (map +z). Given
the demonstrated object's up axis in its own frame, a transform whose rotation tilts that axis
more than :data:`MAX_TILT` away from +z (an object turned over) ranks behind every upright one,
among the proposals (before the shortlist) and among the refined registrations alike; it wins
only when no registration is upright.

``whole`` (the ablation without clustering): the same with K = 1, i.e. one proposal family from
the whole clouds' centroids and principal axes, refined by ICP.

trimesh's ICP was chosen over ``pycpd``: it is rigid point-to-point ICP with an initial
transform, which the cluster proposals supply, and it costs milliseconds on a thousand points;
CPD's EM over all point pairs costs much more per registration and gains little once the
proposals are close.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Optional

import numpy as np

from learners.shape_grasp._libs import need

__all__ = ["SCORE_POINTS", "REFINE", "MAX_TILT", "tilt", "Registration", "ClusteredCloud", "cluster_cloud", "register", "register_all", "match_rate",
           "sample_points", "pca_frame"]

#: Points of the demonstrated cloud every proposal is scored on first, and the best
#: :data:`SHORTLIST` proposals again.
COARSE_POINTS = 40
SHORTLIST = 16
SCORE_POINTS = 300
#: Proposals refined by ICP.
REFINE = 3
#: Points of each cloud ICP runs on, and its most iterations.
ICP_POINTS = 300
ICP_ITERATIONS = 15

#: The most a registration may tilt the object's up axis away from the table's normal (rad).
MAX_TILT = float(np.radians(30.0))

_SIGNS = [np.diag(s) for s in ((1, 1, 1), (-1, -1, 1), (-1, 1, -1), (1, -1, -1))]


@dataclass(frozen=True)
class Registration:
    """A transform (4, 4) from the demonstration's object frame to the map, its match rate and cluster pair."""

    matrix: np.ndarray
    match_rate: float
    pair: Optional[tuple[int, int]]
    tilt: float = 0.0

    @property
    def upright(self) -> bool:
        """Whether the transform keeps the object's up axis within :data:`MAX_TILT` of the table's normal."""
        return self.tilt <= MAX_TILT


@dataclass(frozen=True)
class ClusteredCloud:
    """A cloud with its K-means clusters' centroids (K, 3) and principal axes (K, 3, 3)."""

    points: np.ndarray
    centroids: np.ndarray
    axes: np.ndarray


def sample_points(points: np.ndarray, n: int, seed: int = 0) -> np.ndarray:
    """At most ``n`` of ``points`` (N, 3), a seeded uniform sample without replacement."""
    pts = np.asarray(points, dtype=float)
    if len(pts) <= n:
        return pts
    idx = np.random.default_rng(seed).choice(len(pts), size=n, replace=False)
    return pts[np.sort(idx)]


def pca_frame(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Centroid (3,) and principal axes as the columns of a rotation matrix (3, 3), largest first."""
    c = points.mean(axis=0)
    if len(points) < 3:
        return c, np.eye(3)
    _, vecs = np.linalg.eigh(np.cov((points - c).T))
    r = vecs[:, ::-1].copy()
    if np.linalg.det(r) < 0:
        r[:, 2] *= -1
    return c, r


def cluster_cloud(points: np.ndarray, k: int, seed: int = 0) -> ClusteredCloud:
    """K-means (scikit-learn, seeded, one initialisation) of ``points`` into ``k`` clusters with their frames."""
    pts = np.asarray(points, dtype=float)
    k = max(1, min(k, len(pts) // 3 or 1))
    if k == 1:
        labels = np.zeros(len(pts), dtype=int)
    else:
        cluster = need("sklearn.cluster", "clustering point clouds")
        limits = need("threadpoolctl", "clustering point clouds")
        # One thread: on small clouds OpenMP's start-up costs twenty times the clustering itself.
        with limits.threadpool_limits(1):
            labels = cluster.KMeans(n_clusters=k, n_init=1, random_state=seed).fit_predict(pts)
    cents, axes = [], []
    for j in range(k):
        c, r = pca_frame(pts[labels == j])
        cents.append(c)
        axes.append(r)
    return ClusteredCloud(pts, np.asarray(cents), np.asarray(axes))


def tilt(rotations: np.ndarray, up: Optional[np.ndarray]) -> np.ndarray:
    """Angles (rad) between map +z and ``up`` (3,, object frame) turned by ``rotations`` (..., 3, 3); 0 without ``up``."""
    r = np.asarray(rotations, dtype=float)
    if up is None:
        return np.zeros(r.shape[:-2])
    u = np.asarray(up, dtype=float) / np.linalg.norm(up)
    return np.asarray(np.arccos(np.clip(r[..., 2, :] @ u, -1.0, 1.0)))


def _tree(points: np.ndarray) -> Any:
    spatial = need("scipy.spatial", "matching point clouds")
    return spatial.cKDTree(points)


def match_rate(tree: Any, points: np.ndarray, matrix: np.ndarray, tolerance: float) -> float:
    """Fraction of ``points`` (N, 3) moved by ``matrix`` (4, 4) within ``tolerance`` m of the tree's cloud."""
    moved = points @ matrix[:3, :3].T + matrix[:3, 3]
    d, _ = tree.query(moved, k=1, distance_upper_bound=tolerance)
    return float(np.mean(np.isfinite(d)))


def _proposals(current: ClusteredCloud, demo: ClusteredCloud) -> tuple[np.ndarray, list[tuple[int, int]]]:
    """Every cluster pair's four transforms (P, 4, 4), ordered by pair then sign, and their pairs."""
    ni, nj = len(current.centroids), len(demo.centroids)
    signs = np.asarray(_SIGNS)
    # r[i, j, s] = A_i · S_s · B_jᵀ
    r = np.einsum("iab,sbc,jdc->ijsad", current.axes, signs, demo.axes)
    t = current.centroids[:, None, None, :] - np.einsum("ijsad,jd->ijsa", r, demo.centroids)
    mats = np.zeros((ni, nj, len(signs), 4, 4))
    mats[..., :3, :3] = r
    mats[..., :3, 3] = t
    mats[..., 3, 3] = 1.0
    pairs = [(i, j) for i in range(ni) for j in range(nj) for _ in signs]
    return mats.reshape(-1, 4, 4), pairs


def _scores(tree: Any, points: np.ndarray, mats: np.ndarray, tolerance: float) -> np.ndarray:
    moved = np.einsum("pij,nj->pni", mats[:, :3, :3], points) + mats[:, None, :3, 3]
    d, _ = tree.query(moved.reshape(-1, 3), k=1, distance_upper_bound=tolerance)
    return np.isfinite(d).reshape(len(mats), len(points)).mean(axis=1)


def _icp(demo: np.ndarray, current: np.ndarray, initial: np.ndarray) -> np.ndarray:
    registration = need("trimesh.registration", "registering point clouds")
    matrix, _, _ = registration.icp(demo, current, initial=initial, threshold=1e-6, max_iterations=ICP_ITERATIONS,
                                    reflection=False, scale=False)
    return np.asarray(matrix, dtype=float)


def register_all(current: ClusteredCloud, demo: ClusteredCloud, tolerance: float = 0.01, seed: int = 0,
                 current_tree: Any = None, up: Optional[np.ndarray] = None) -> list[Registration]:
    """The :data:`REFINE` ICP-refined registrations of ``demo`` (object frame) onto ``current`` (map), best first.

    ``current_tree``: a ``cKDTree`` of ``current.points`` when the caller registers many
    demonstrations onto the same cloud. ``up``: the demonstrated object's up axis in its frame
    (the table prior: upright registrations first, then by match rate; None: match rate only).
    """
    tree = current_tree if current_tree is not None else _tree(current.points)
    mats, pairs = _proposals(current, demo)
    turned = (tilt(mats[:, :3, :3], up) > MAX_TILT).astype(float)
    coarse = _scores(tree, sample_points(demo.points, COARSE_POINTS, seed), mats, tolerance) - turned
    short = np.argsort(-coarse, kind="stable")[:SHORTLIST]
    fine = _scores(tree, sample_points(demo.points, SCORE_POINTS, seed), mats[short], tolerance) - turned[short]
    order = short[np.argsort(-fine, kind="stable")[:REFINE]]
    demo_icp = sample_points(demo.points, ICP_POINTS, seed)
    cur_icp = sample_points(current.points, ICP_POINTS, seed + 1)
    out = []
    for k in order.tolist():
        m = _icp(demo_icp, cur_icp, mats[k])
        out.append(Registration(m, match_rate(tree, demo_icp, m, tolerance), pairs[k], float(tilt(m[:3, :3], up))))
    out.sort(key=lambda r: (not r.upright, -r.match_rate))
    return out


def register(current: ClusteredCloud, demo: ClusteredCloud, tolerance: float = 0.01, seed: int = 0,
             current_tree: Any = None, up: Optional[np.ndarray] = None) -> Registration:
    """The best transform of ``demo`` (object frame) onto ``current`` (map): :func:`register_all`'s first."""
    return register_all(current, demo, tolerance, seed, current_tree, up)[0]
