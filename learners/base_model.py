"""Base-location success model: where the robot stands so that fetching (or placing) succeeds.

One Gaussian naive Bayes classifier per combination (object type, grasp, RFF, SF, arm) seen
in the data gives P(success | u, v), where (u, v) is the robot base position in metres in the
object's horizontal frame (:mod:`learners.faces`), so a model trained with one object heading
applies to every heading. With class priors π_c (class frequencies), per-class means μ_cj and
variances σ²_cj of the two coordinates (j = u, v):

    log p(x, c) = log π_c - 1/2 Σ_j [ log(2π σ²_cj) + (x_j - μ_cj)² / σ²_cj ]
    P(success | x) = p(x, success) / (p(x, success) + p(x, failure))

The variances are scikit-learn's (population variance plus ``var_smoothing`` times the largest
coordinate variance of the combination's data), then floored at ``min_std²`` so that one or
two identical samples do not make a spike. A combination with successes only has
P(success | x) = 1 everywhere; ``score="joint"`` ranks positions by p(x, success) instead.

:meth:`BaseLocationModel.distribution` evaluates the score on a grid of map positions, sets it
to zero where the robot would collide and normalises it to sum 1; :meth:`BaseLocationModel.sample`
draws base poses facing the object from it.

An object type never seen in training is answered by the mixture Σ_t w_t P_t(success | x) over
the seen types t that have a classifier with the same grasp, faces and arm, weighted by taxonomy
similarity renormalised over those types. A seen type with an unseen combination, or an unseen
type without any matching combination, raises :class:`~learners.errors.NoModel`: the caller
falls back to its heuristics.
"""
from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike

from kb.errors import UnknownName
from learners._sklearn import fit_gaussian_nb
from learners.errors import InvalidModel, InvalidRecord, NoModel, UnrelatedType
from learners.faces import object_xy_from_map
from learners.records import Attempt, ComboKey
from learners.taxonomy import Taxonomy, default_taxonomy

__all__ = ["BaseLocationModel", "Blocked", "SuccessClassifier", "ring_grid"]

KIND = "base-location"
Score = Literal["posterior", "joint"]
Blocked = ArrayLike | Callable[[float, float], bool] | None
KeyLike = ComboKey | Sequence[str] | str


def _key(key: KeyLike) -> ComboKey:
    if isinstance(key, str):
        return ComboKey.parse(key)
    return ComboKey.of(*key)


class SuccessClassifier:
    """Gaussian naive Bayes P(success | u, v) for one combination; answers with numpy.

    Parameters
    ----------
    key : the combination
    classes : the class labels present, sorted (``(False, True)``, or one of them)
    priors : array-like, shape (k,), class frequencies
    means, variances : array-like, shape (k, 2), metres and square metres, object horizontal frame
    params : ``var_smoothing`` and ``min_std`` (metres) it was fitted with
    records : the attempts it was fitted on
    """

    kind = KIND

    def __init__(self, key: KeyLike, classes: Sequence[bool], priors: Any, means: Any, variances: Any,
                 *, params: Mapping[str, Any] | None = None, records: Iterable[Attempt] = ()) -> None:
        self.key = _key(key)
        self.classes = tuple(bool(c) for c in classes)
        k = len(self.classes)
        self.priors = np.asarray(priors, dtype=np.float64).reshape(k)
        self.means = np.asarray(means, dtype=np.float64).reshape(k, 2)
        self.variances = np.asarray(variances, dtype=np.float64).reshape(k, 2)
        self.params = {"var_smoothing": 1e-9, "min_std": 0.05, **(params or {})}
        self.records = tuple(records)

    @classmethod
    def fit(cls, key: KeyLike, records: Iterable[Attempt], *, var_smoothing: float = 1e-9,
            min_std: float = 0.05) -> SuccessClassifier:
        """Fit on the attempts of one combination (attempts of other combinations are an error)."""
        k = _key(key)
        records = list(records)
        if not records:
            raise NoModel(KIND, str(k), "no attempt to learn from")
        stray = next((r for r in records if r.key != k), None)
        if stray is not None:
            raise InvalidRecord("a record's combination", repr(str(k)), str(stray.key))
        x = np.array([[r.x, r.y] for r in records])
        y = np.array([r.success for r in records])
        classes, priors, means, variances = fit_gaussian_nb(x, y, var_smoothing)
        variances = np.maximum(variances, min_std ** 2)
        return cls(k, classes, priors, means, variances,
                   params={"var_smoothing": var_smoothing, "min_std": min_std}, records=records)

    def _log_joint(self, xy: np.ndarray) -> np.ndarray:
        # Shape (n, k): log p(x, c) for each point and class.
        d = xy[:, None, :] - self.means[None, :, :]
        quad = (d * d / self.variances[None, :, :]).sum(axis=2)
        norm = np.log(2.0 * math.pi * self.variances).sum(axis=1)
        with np.errstate(divide="ignore"):
            log_prior = np.log(self.priors)
        return log_prior[None, :] - 0.5 * (norm[None, :] + quad)

    def success_probability(self, xy: ArrayLike) -> np.ndarray:
        """P(success | u, v).

        Parameters
        ----------
        xy : array-like, shape (n, 2), metres, base positions in the object's horizontal frame

        Returns
        -------
        ndarray, shape (n,), in [0, 1].
        """
        pts = np.atleast_2d(np.asarray(xy, dtype=np.float64))
        if True not in self.classes:
            return np.zeros(len(pts))
        if False not in self.classes:
            return np.ones(len(pts))
        lj = self._log_joint(pts)
        top = lj.max(axis=1, keepdims=True)
        p = np.exp(lj - top)
        return p[:, self.classes.index(True)] / p.sum(axis=1)

    def success_density(self, xy: ArrayLike) -> np.ndarray:
        """p(u, v, success), per square metre, same shapes as :meth:`success_probability`."""
        pts = np.atleast_2d(np.asarray(xy, dtype=np.float64))
        if True not in self.classes:
            return np.zeros(len(pts))
        return np.exp(self._log_joint(pts)[:, self.classes.index(True)])

    @property
    def counts(self) -> dict[str, int]:
        """Training attempts per class: ``{"success": n, "failure": m}``."""
        n = sum(r.success for r in self.records)
        return {"success": n, "failure": len(self.records) - n}

    def to_dict(self) -> dict[str, Any]:
        """The classifier as JSON-ready plain data (no records; :mod:`learners.store` adds them)."""
        return {"key": list(self.key), "classes": list(self.classes), "priors": self.priors.tolist(),
                "means": self.means.tolist(), "variances": self.variances.tolist(), "params": dict(self.params)}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], records: Iterable[Attempt] = (),
                  source: str = "<dict>") -> SuccessClassifier:
        """The classifier of :meth:`to_dict`'s output; ``source`` names the file in errors."""
        try:
            return cls(data["key"], data["classes"], data["priors"], data["means"], data["variances"],
                       params=data["params"], records=records)
        except (KeyError, TypeError, ValueError) as exc:
            raise InvalidModel(source, f"expected a base-location model's fields, got an error: {exc!r}") from None

    def __repr__(self) -> str:
        return f"SuccessClassifier({str(self.key)!r}, {self.counts})"


class BaseLocationModel:
    """The collection of :class:`SuccessClassifier` by combination, with the taxonomy fallback."""

    kind = KIND

    def __init__(self, classifiers: Iterable[SuccessClassifier], taxonomy: Taxonomy | None = None) -> None:
        self.classifiers: dict[ComboKey, SuccessClassifier] = {c.key: c for c in classifiers}
        self._taxonomy = taxonomy

    @classmethod
    def fit(cls, records: Iterable[Attempt], *, var_smoothing: float = 1e-9, min_std: float = 0.05,
            taxonomy: Taxonomy | None = None) -> BaseLocationModel:
        """One classifier per combination present in ``records``."""
        groups: dict[ComboKey, list[Attempt]] = {}
        for r in records:
            groups.setdefault(r.key, []).append(r)
        return cls([SuccessClassifier.fit(k, rs, var_smoothing=var_smoothing, min_std=min_std)
                    for k, rs in sorted(groups.items())], taxonomy)

    @property
    def taxonomy(self) -> Taxonomy:
        """The taxonomy unseen types are answered through."""
        if self._taxonomy is None:
            self._taxonomy = default_taxonomy()
        return self._taxonomy

    @property
    def types(self) -> tuple[str, ...]:
        """The object types with at least one classifier, sorted."""
        return tuple(sorted({k.object_type for k in self.classifiers}))

    def mixture(self, key: KeyLike) -> list[tuple[SuccessClassifier, float]]:
        """The classifiers that answer for ``key`` with their weights (summing to 1).

        The key's own classifier with weight 1 if there is one; for an unseen object type the
        seen types' classifiers of the same grasp, faces and arm, weighted by taxonomy similarity.

        Raises
        ------
        NoModel
            If the type is seen but the combination is not, or no seen type related to the
            unseen one has the combination.
        """
        k = _key(key)
        if k in self.classifiers:
            return [(self.classifiers[k], 1.0)]
        if k.object_type in self.types:
            raise NoModel(KIND, str(k), f"the type {k.object_type!r} was never tried in this combination")
        rest = k[1:]
        candidates = {c.key.object_type: c for c in self.classifiers.values() if c.key[1:] == rest}
        if not candidates:
            raise NoModel(KIND, str(k), "the type is unseen and no seen type was tried in this combination")
        try:
            weights = self.taxonomy.similarity_weights(k.object_type, sorted(candidates))
        except (UnrelatedType, UnknownName) as exc:
            raise NoModel(KIND, str(k), f"the type is unseen and {exc}") from exc
        return [(candidates[t], w) for t, w in weights.items()]

    def success_probability(self, key: KeyLike, xy: ArrayLike, score: Score = "posterior") -> np.ndarray:
        """The score of base positions for a combination: P(success | u, v), or p(u, v, success).

        Parameters
        ----------
        key : the combination (a :class:`ComboKey`, a 5-tuple or ``"type/grasp/rff/sf/arm"``)
        xy : array-like, shape (n, 2), metres, base positions in the object's horizontal frame
        score : ``"posterior"`` for P(success | u, v), ``"joint"`` for p(u, v, success)

        Returns
        -------
        ndarray, shape (n,); for an unseen type, the similarity-weighted mixture.
        """
        if score not in ("posterior", "joint"):
            raise ValueError(f"expected score 'posterior' or 'joint', got {score!r}")
        parts = self.mixture(key)
        name = "success_probability" if score == "posterior" else "success_density"
        return sum((w * getattr(c, name)(xy) for c, w in parts), np.zeros(len(np.atleast_2d(xy))))

    def distribution(self, key: KeyLike, object_pose: ArrayLike, grid: ArrayLike,
                     blocked: Blocked = None, score: Score = "posterior") -> tuple[np.ndarray, np.ndarray]:
        """The distribution of base positions over a grid: score, zero where blocked, summing to 1.

        Parameters
        ----------
        key : the combination
        object_pose : array-like, shape (7,), the object in the map, metres, x-y-z-w
        grid : array-like, shape (n, 2), candidate base positions, map x, y, metres
            (e.g. :func:`ring_grid`)
        blocked : None, a boolean array of shape (n,), or a callable ``blocked(x, y) -> bool``
            (map metres) called once per point; True where the robot would collide
        score : see :meth:`success_probability`

        Returns
        -------
        (points, probabilities) : the grid as an ndarray of shape (n, 2), map metres, and
            ndarray of shape (n,) summing to 1.

        Raises
        ------
        NoModel
            If no classifier answers (see :meth:`mixture`) or every point scores zero.
        """
        points = np.atleast_2d(np.asarray(grid, dtype=np.float64))
        if points.shape[1:] != (2,):
            raise InvalidRecord("grid", "an array of shape (n, 2)", points.shape)
        p = self.success_probability(key, object_xy_from_map(object_pose, points), score)
        p[_blocked_mask(blocked, points)] = 0.0
        total = float(p.sum())
        if not total > 0.0:
            raise NoModel(KIND, str(_key(key)), f"all {len(points)} grid points are blocked or score zero")
        return points, p / total

    def sample(self, key: KeyLike, object_pose: ArrayLike, grid: ArrayLike, n: int, seed: int | None = None,
               blocked: Blocked = None, score: Score = "posterior", replace: bool = False) -> np.ndarray:
        """Base poses drawn from :meth:`distribution`, each facing the object.

        Without ``replace``, a grid point is drawn at most once (so retries try new places) and
        fewer than ``n`` poses come back when fewer points have non-zero probability.

        Returns
        -------
        ndarray, shape (m, 7), map poses ``[x, y, 0, 0, 0, qz, qw]``, metres, yaw toward the
        object's position, in draw order.
        """
        points, p = self.distribution(key, object_pose, grid, blocked, score)
        m = n if replace else min(n, int(np.count_nonzero(p)))
        idx = np.random.default_rng(seed).choice(len(points), size=m, replace=replace, p=p)
        chosen = points[idx]
        obj = np.asarray(object_pose, dtype=np.float64)
        yaw = np.arctan2(obj[1] - chosen[:, 1], obj[0] - chosen[:, 0])
        out = np.zeros((m, 7))
        out[:, :2] = chosen
        out[:, 5], out[:, 6] = np.sin(yaw / 2.0), np.cos(yaw / 2.0)
        return out

    def __repr__(self) -> str:
        return f"BaseLocationModel({len(self.classifiers)} combinations, types={list(self.types)!r})"


def _blocked_mask(blocked: Blocked, points: np.ndarray) -> np.ndarray:
    if blocked is None:
        return np.zeros(len(points), dtype=bool)
    if callable(blocked):
        return np.array([bool(blocked(float(x), float(y))) for x, y in points], dtype=bool)
    mask = np.asarray(blocked, dtype=bool)
    if mask.shape != (len(points),):
        raise InvalidRecord("blocked", f"a mask of shape ({len(points)},)", mask.shape)
    return mask


def ring_grid(object_pose: ArrayLike, r_min: float, r_max: float, step: float = 0.05) -> np.ndarray:
    """Map positions on a square lattice around an object, between two distances from it.

    Parameters
    ----------
    object_pose : array-like, shape (7,), the object in the map, metres (only x, y are used)
    r_min, r_max : float, metres, the kept ring ``r_min <= r <= r_max`` of horizontal distances
        (the robot's reach, e.g. 0.45 and 0.85 for the PR2)
    step : float, metres, lattice spacing along the map's axes; the object is a lattice point

    Returns
    -------
    ndarray, shape (n, 2), map x, y, metres, row by row from the lowest y.
    """
    if not 0.0 <= r_min <= r_max or not step > 0.0:
        raise ValueError(f"expected 0 <= r_min <= r_max and step > 0, got {r_min!r}, {r_max!r}, {step!r}")
    obj = np.asarray(object_pose, dtype=np.float64)
    half = math.floor(r_max / step + 1e-9)
    offsets = np.arange(-half, half + 1) * step
    dx, dy = np.meshgrid(offsets, offsets)
    r = np.hypot(dx, dy).ravel()
    keep = (r >= r_min - 1e-9) & (r <= r_max + 1e-9)
    return np.stack([dx.ravel()[keep] + obj[0], dy.ravel()[keep] + obj[1]], axis=1)
