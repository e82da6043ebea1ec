"""The view classifier in the model store: ``<models>/shape-class/all.json``.

The file has the store's header (:mod:`learners.store`: ``format``, ``format_version``,
``kind`` = ``"shape-class"``, ``key`` = ``"all"``, ``version``, ``trained_at``, ``episodes``,
``counts`` = training views per class, ``n_records`` = views) and the classifier's parameters
under ``model``. The training data stay in the memory (the episodes' stored views), so no
records are copied. Written atomically, as the store writes.
"""
from __future__ import annotations

import json
from datetime import UTC, datetime
from pathlib import Path
from typing import Sequence

from learners.errors import InvalidModel, NoModel
from learners.shape_grasp.recognise import ViewClassifier
from learners.store import FORMAT, FORMAT_VERSION, ModelInfo, ModelStore, _info

__all__ = ["KIND", "KEY", "classifier_path", "save_classifier", "load_classifier"]

KIND = "shape-class"
KEY = "all"


def classifier_path(directory: str | Path) -> Path:
    """The classifier's file under the model directory."""
    return Path(directory) / KIND / f"{KEY}.json"


def save_classifier(directory: str | Path, model: ViewClassifier, episodes: Sequence[str], labels: Sequence[str],
                    trained_at: str | None = None) -> ModelInfo:
    """Store ``model`` trained on the views ``labels`` of ``episodes``; the version is one more than the stored one."""
    target = classifier_path(directory)
    store = ModelStore(directory)
    store.pull()  # with MongoDB, the stored version is the database's
    version = 1
    if target.exists():
        try:
            version = int(json.loads(target.read_text(encoding="utf-8"))["version"]) + 1
        except (OSError, ValueError, KeyError, TypeError):
            version = 1
    counts: dict[str, int] = {}
    for label in labels:
        counts[label] = counts.get(label, 0) + 1
    doc = {"format": FORMAT, "format_version": FORMAT_VERSION, "kind": KIND, "key": KEY, "version": version,
           "trained_at": trained_at or datetime.now(UTC).isoformat(timespec="seconds"),
           "episodes": sorted(set(episodes)), "counts": dict(sorted(counts.items())), "n_records": len(labels),
           "model": model.to_dict()}
    store.write(target, KIND, KEY, version, json.dumps(doc, allow_nan=False))
    return _info(doc, target)


def load_classifier(directory: str | Path) -> tuple[ViewClassifier, ModelInfo]:
    """The stored classifier and its metadata; :class:`NoModel` if none, :class:`InvalidModel` if damaged."""
    path = classifier_path(directory)
    ModelStore(directory).pull()
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise NoModel(KIND, KEY, f"no model is stored at {str(path)!r}") from None
    except (OSError, ValueError) as e:
        raise InvalidModel(str(path), f"expected a JSON model file, got {e}") from None
    if not isinstance(doc, dict) or doc.get("format") != FORMAT or doc.get("kind") != KIND:
        raise InvalidModel(str(path), f"expected a {KIND!r} model of format {FORMAT!r}")
    try:
        return ViewClassifier.from_dict(doc["model"]), _info(doc, path)
    except (KeyError, TypeError, ValueError) as e:
        raise InvalidModel(str(path), f"expected the classifier's parameters, got an error: {e!r}") from None
