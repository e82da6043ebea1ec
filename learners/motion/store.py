"""The predictive motion model in the model store: ``<models>/motion/<key>.json``.

The file has the store's format and metadata (:mod:`learners.store`): ``kind`` ``"motion"``,
``key`` (``"lstm"``), ``version``, ``trained_at``, ``episodes`` (the training demonstrations'
tags), ``counts`` (training demonstrations per approach), ``n_records`` and ``model`` (the
parameters as plain numbers, :meth:`MotionModel.to_dict`, or for an ensemble
:meth:`MotionEnsemble.to_dict`: ``{"members": [...]}``, with ``seeds`` the members' training seeds);
``records`` lists the training demonstrations (tag, approach, position, frames).
"""
from __future__ import annotations

import json
from datetime import UTC, datetime
from pathlib import Path
from typing import Any, Sequence

from learners.errors import InvalidModel
from learners.motion.dataset import Demonstration
from learners.motion.ensemble import MotionEnsemble
from learners.motion.model import MotionModel
from learners.store import FORMAT, FORMAT_VERSION, MOTION_KIND, ModelInfo, ModelStore, _info

__all__ = ["DEFAULT_KEY", "load_motion_model", "save_motion_model"]

DEFAULT_KEY = "lstm"


def save_motion_model(store: ModelStore, model: MotionModel | MotionEnsemble, demos: Sequence[Demonstration],
                      key: str = DEFAULT_KEY, extra: dict[str, Any] | None = None) -> ModelInfo:
    """Write ``model`` (trained on ``demos``) with its metadata; the version is the stored one plus 1 (or 1)."""
    target = store.path(MOTION_KIND, key)
    store.pull()
    version = store.info(MOTION_KIND, key).version + 1 if target.exists() else 1
    counts: dict[str, int] = {}
    for d in demos:
        counts[d.approach] = counts.get(d.approach, 0) + 1
    doc = {"format": FORMAT, "format_version": FORMAT_VERSION, "kind": MOTION_KIND, "key": key, "version": version,
           "trained_at": datetime.now(UTC).isoformat(timespec="seconds"), "episodes": sorted(d.tag for d in demos),
           "counts": dict(sorted(counts.items())), "n_records": len(demos), "model": model.to_dict(),
           "seeds": [m.config.seed for m in (model.members if isinstance(model, MotionEnsemble) else (model,))],
           "records": [{"tag": d.tag, "approach": d.approach, "position": d.position, "frames": len(d.times)}
                       for d in sorted(demos, key=lambda d: d.tag)], **(extra or {})}
    store.write(target, MOTION_KIND, key, version, json.dumps(doc, allow_nan=False))
    return _info(doc, target)


def load_motion_model(store: ModelStore, key: str = DEFAULT_KEY) -> MotionModel | MotionEnsemble:
    """The stored motion model or ensemble; :class:`learners.errors.NoModel` if none is stored."""
    path: Path = store.path(MOTION_KIND, key)
    doc = store._read(path, MOTION_KIND, key)
    try:
        if "members" in doc["model"]:
            return MotionEnsemble.from_dict(doc["model"], doc["episodes"])
        return MotionModel.from_dict(doc["model"], doc["episodes"])
    except (KeyError, TypeError, ValueError) as exc:
        raise InvalidModel(str(path), f"expected a motion model's parameters, got an error: {exc}") from None

