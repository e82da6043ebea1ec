"""Grasp-orientation model: P(grasp | object type, RFF, SF, arm, distance), with readable weights.

The model is a multinomial logistic regression (L2-regularised, fitted by scikit-learn through
:mod:`learners._sklearn`) over one-hot features and the distance:

    P(g | x) = exp(w_g . x + b_g) / sum_h exp(w_h . x + b_h)

where ``x`` has a 1 for each of ``type=T``, ``rff=F``, ``sf=S``, ``arm=A`` and (with
``interactions``) the conjunctions ``type=T ∧ rff=F``, ``type=T ∧ sf=S``, ``type=T ∧ arm=A``,
``rff=F ∧ sf=S`` seen in training, and the base-object distance in metres. Each weight
``w_g[f]`` reads as a rule: "grasp=g if f: w" (:meth:`GraspModel.rules`).

Training data: an attempt that succeeded is one sample of its grasp, weight 1, so the model
learns which grasp the robot succeeds with in each situation. A failed attempt is ignored by
default; with ``failure_weight`` λ > 0 it is weak evidence for the alternatives: the other
grasps seen for that object type share λ as sample weights (a failure with ``top`` among
``top, front, handle`` adds ``front`` and ``handle`` samples of weight λ/2 each).

An object type never seen in training is answered by the mixture of the seen types' answers,
weighted by taxonomy path similarity (:func:`learners.taxonomy.similarity_weights`).
"""
from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np

from kb.errors import UnknownName
from learners._sklearn import fit_logistic_regression
from learners.errors import InvalidModel, NoModel, UnrelatedType
from learners.faces import canonical_face
from learners.records import Attempt
from learners.taxonomy import Taxonomy, default_taxonomy

__all__ = ["GraspModel"]

KIND = "grasp"
DISTANCE = "distance"
AND = " ∧ "


def _active(object_type: str, rff: str, sf: str, arm: str, interactions: bool) -> list[str]:
    t, f, s, a = f"type={object_type}", f"rff={rff}", f"sf={sf}", f"arm={arm}"
    names = [t, f, s, a]
    if interactions:
        names += [t + AND + f, t + AND + s, t + AND + a, f + AND + s]
    return names


class GraspModel:
    """A fitted grasp-orientation model; answers with numpy from its stored weights.

    Parameters
    ----------
    grasps : the grasp names, one per weight row
    features : the feature names, one per weight column (``"distance"`` is the numeric one)
    coef : array-like, shape (len(grasps), len(features))
    intercept : array-like, shape (len(grasps),)
    types : the object types seen in training
    params : the hyper-parameters it was fitted with (``c``, ``failure_weight``, ``interactions``)
    records : the attempts it was fitted on
    taxonomy : for unseen types; defaults to the project TBox's
    """

    kind = KIND

    def __init__(
        self,
        grasps: Sequence[str],
        features: Sequence[str],
        coef: Any,
        intercept: Any,
        types: Iterable[str],
        *,
        params: Mapping[str, Any] | None = None,
        records: Iterable[Attempt] = (),
        taxonomy: Taxonomy | None = None,
    ) -> None:
        self.grasps = tuple(grasps)
        self.features = tuple(features)
        self.coef = np.asarray(coef, dtype=np.float64).reshape(len(self.grasps), len(self.features))
        self.intercept = np.asarray(intercept, dtype=np.float64).reshape(len(self.grasps))
        self.types = tuple(sorted(set(types)))
        self.params = {"c": 1.0, "failure_weight": 0.0, "interactions": True, **(params or {})}
        self.records = tuple(records)
        self._taxonomy = taxonomy
        self._index = {name: i for i, name in enumerate(self.features)}

    @classmethod
    def fit(
        cls,
        records: Iterable[Attempt],
        *,
        c: float = 1.0,
        failure_weight: float = 0.0,
        interactions: bool = True,
        taxonomy: Taxonomy | None = None,
    ) -> GraspModel:
        """Fit the model on attempts (see the module docstring for how failures count).

        Parameters
        ----------
        records : the attempts, successful and failed
        c : inverse L2 regularisation strength; smaller gives smaller, smoother weights
        failure_weight : λ >= 0, the total weight a failure spreads over the alternatives
        interactions : whether to add the conjunction features

        Raises
        ------
        NoModel
            If no attempt (or failure evidence) gives a sample to learn from.
        """
        records = list(records)
        if failure_weight < 0:
            raise ValueError(f"expected failure_weight >= 0, got {failure_weight!r}")
        type_grasps: dict[str, set[str]] = {}
        for r in records:
            type_grasps.setdefault(r.object_type, set()).add(r.grasp)
        samples: list[tuple[Attempt, str, float]] = []
        for r in records:
            if r.success:
                samples.append((r, r.grasp, 1.0))
            elif failure_weight > 0:
                others = sorted(type_grasps[r.object_type] - {r.grasp})
                samples += [(r, g, failure_weight / len(others)) for g in others]
        if not samples:
            raise NoModel(KIND, "all", f"none of the {len(records)} attempts succeeded")
        vocab = sorted({n for r, _, _ in samples for n in _active(r.object_type, r.rff, r.sf, r.arm, interactions)})
        features = vocab + [DISTANCE]
        index = {n: i for i, n in enumerate(features)}
        x = np.zeros((len(samples), len(features)))
        for row, (r, _, _) in enumerate(samples):
            for n in _active(r.object_type, r.rff, r.sf, r.arm, interactions):
                x[row, index[n]] = 1.0
            x[row, -1] = r.distance
        labels = [g for _, g, _ in samples]
        weights = np.array([w for _, _, w in samples])
        if len(set(labels)) == 1:
            # One grasp only: the softmax of one class is 1 whatever the weights.
            grasps, coef, intercept = [labels[0]], np.zeros((1, len(features))), np.zeros(1)
        else:
            grasps, coef, intercept = fit_logistic_regression(x, labels, weights, c)
        return cls(grasps, features, coef, intercept, {r.object_type for r, _, _ in samples},
                   params={"c": c, "failure_weight": failure_weight, "interactions": interactions},
                   records=records, taxonomy=taxonomy)

    @property
    def taxonomy(self) -> Taxonomy:
        """The taxonomy unseen types are answered through."""
        if self._taxonomy is None:
            self._taxonomy = default_taxonomy()
        return self._taxonomy

    def _seen(self, object_type: str, rff: str, sf: str, arm: str, distance: float) -> np.ndarray:
        x = np.zeros(len(self.features))
        for n in _active(object_type, rff, sf, arm, bool(self.params["interactions"])):
            i = self._index.get(n)
            if i is not None:
                x[i] = 1.0
        x[self._index[DISTANCE]] = distance
        z = self.coef @ x + self.intercept
        e = np.exp(z - z.max())
        return e / e.sum()

    def probabilities(self, object_type: str, rff: str, sf: str, arm: str, distance: float) -> dict[str, float]:
        """P(grasp | ...) for every grasp of the model, before filtering by the allowed grasps.

        Parameters
        ----------
        object_type : lower-case type name; an unseen one is answered through the taxonomy
        rff, sf : robot-facing and supporting face (the spellings ``left``, ``right`` accepted)
        arm : ``"left"`` or ``"right"``
        distance : float, metres, horizontal distance between robot base and object

        Raises
        ------
        NoModel
            If the type is unseen and not related to any seen type in the ontology.
        """
        t, f, s = object_type.lower(), canonical_face(rff), canonical_face(sf)
        if t in self.types:
            p = self._seen(t, f, s, arm, float(distance))
        else:
            try:
                weights = self.taxonomy.similarity_weights(t, self.types)
            except (UnrelatedType, UnknownName) as exc:
                raise NoModel(KIND, t, f"the type is unseen and {exc}") from exc
            p = np.zeros(len(self.grasps))
            for seen, w in weights.items():
                p += w * self._seen(seen, f, s, arm, float(distance))
        return {g: float(v) for g, v in zip(self.grasps, p)}

    def predict(
        self,
        object_type: str,
        rff: str,
        sf: str,
        arm: str,
        distance: float,
        allowed_grasps: Iterable[str] | None = None,
    ) -> list[tuple[str, float]]:
        """Grasps ranked best first with their probabilities (arguments as :meth:`probabilities`).

        ``allowed_grasps`` (the object's grasps) drops the others and renormalises the rest to
        sum 1; ties are ordered by grasp name.

        Raises
        ------
        NoModel
            If no allowed grasp was seen in training, or the type is unseen and unrelated.
        """
        p = self.probabilities(object_type, rff, sf, arm, distance)
        allowed = set(self.grasps) if allowed_grasps is None else set(allowed_grasps)
        p = {g: v for g, v in p.items() if g in allowed}
        total = sum(p.values())
        if not p or total <= 0.0:
            raise NoModel(KIND, object_type, f"none of the allowed grasps {sorted(allowed)!r} was learned")
        return sorted(((g, v / total) for g, v in p.items()), key=lambda gv: (-gv[1], gv[0]))

    def rules(self, top: int | None = None, min_abs: float = 0.0) -> list[str]:
        """The weights as readable rules, strongest (largest ``|w|``) first.

        Each rule reads ``"grasp=top if type=bowl ∧ rff=front: w=+1.42"``; ``w`` is added to the
        grasp's score (log-odds up to a shared constant) when the condition holds. The distance
        rule's weight is per metre; the bias rule holds always.
        """
        items: list[tuple[float, str]] = []
        for gi, g in enumerate(self.grasps):
            items.append((float(self.intercept[gi]), f"grasp={g} (bias)"))
            for fi, name in enumerate(self.features):
                cond = "distance (per m)" if name == DISTANCE else name
                items.append((float(self.coef[gi, fi]), f"grasp={g} if {cond}"))
        items = [(w, text) for w, text in items if abs(w) >= min_abs]
        items.sort(key=lambda wt: (-abs(wt[0]), wt[1]))
        return [f"{text}: w={w:+.2f}" for w, text in items[:top]]

    def to_dict(self) -> dict[str, Any]:
        """The model as JSON-ready plain data (no records; :mod:`learners.store` adds them)."""
        return {"grasps": list(self.grasps), "features": list(self.features), "types": list(self.types),
                "coef": self.coef.tolist(), "intercept": self.intercept.tolist(), "params": dict(self.params)}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], records: Iterable[Attempt] = (),
                  taxonomy: Taxonomy | None = None, source: str = "<dict>") -> GraspModel:
        """The model of :meth:`to_dict`'s output; ``source`` names the file in errors."""
        try:
            return cls(data["grasps"], data["features"], data["coef"], data["intercept"], data["types"],
                       params=data["params"], records=records, taxonomy=taxonomy)
        except (KeyError, TypeError, ValueError) as exc:
            raise InvalidModel(source, f"expected a grasp model's fields, got an error: {exc!r}") from None

    def __repr__(self) -> str:
        return f"GraspModel(grasps={list(self.grasps)!r}, types={list(self.types)!r}, {len(self.features)} features)"
