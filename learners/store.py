"""The model collection on disk: one JSON file per model, with metadata and its training data.

Layout under the store's directory::

    grasp/all.json                                   the grasp-orientation model
    base-location/<type>,<grasp>,<rff>,<sf>,<arm>.json   one success classifier per combination

Each file holds plain numbers and names only (no pickle), so a stored model is inspectable and
safe to load::

    {"format": "episodic-kb/learned-model", "format_version": 1,
     "kind": "grasp" | "base-location", "key": "all" | "cup/front/front/bottom/left",
     "version": 3, "trained_at": "2025-01-31T12:00:00+00:00",
     "episodes": ["ep-1", ...], "counts": {"top": 40, ...}, "n_records": 57,
     "model": {...the model's parameters...}, "records": [{...one attempt...}, ...]}

With ``KB_MONGO_URI`` (:func:`use_mongo`, called by the service and the CLI) the collection
``models`` of the MongoDB memory is the system of record: one document per model, ``_id``
``<kind>/<key>``, with its version and the file's text. Saving writes the document, then the
file; every read first brings the directory up to date with the collection (at most once a
second), so the directory is a cache that a process started without it rebuilds.

``counts`` are the training attempts per class the model predicts: successful attempts per grasp
for the grasp model, ``success``/``failure`` for a base-location classifier. Keeping the records
lets :meth:`ModelStore.update` retrain a model on its old data plus the new. Files are written
to a temporary file beside the target and moved over it with ``os.replace``, so a reader sees
the old or the new model, never a part.
"""
from __future__ import annotations

import builtins
import json
import os
import tempfile
import threading
import time
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any
from urllib.parse import quote

from learners.base_model import KIND as BASE_KIND
from learners.base_model import BaseLocationModel, SuccessClassifier
from learners.errors import InvalidModel, NoModel
from learners.grasp_model import KIND as GRASP_KIND
from learners.grasp_model import GraspModel
from learners.records import Attempt, ComboKey, unique_records
from learners.taxonomy import Taxonomy

__all__ = ["FORMAT", "FORMAT_VERSION", "MOTION_KIND", "ModelInfo", "ModelStore", "release_mongo", "use_mongo"]

FORMAT = "episodic-kb/learned-model"
FORMAT_VERSION = 1
GRASP_KEY = "all"
#: The predictive motion models (``learners.motion.store`` writes and reads them).
MOTION_KIND = "motion"

Model = GraspModel | SuccessClassifier
#: Seconds between two reads of the models collection by one store.
PULL_S = 1.0
# Models directory (resolved) -> the client and the MongoDB collection that is its system of record.
_MONGO: dict[Path, tuple[Any, Any]] = {}
_MONGO_LOCK = threading.Lock()


def use_mongo(settings: Any) -> None:
    """Make the ``models`` collection of ``settings``' MongoDB memory the record of ``settings.models_path``.

    Does nothing without ``settings.mongo_uri``. Stores opened on that directory afterwards
    write to the collection and read through it.
    """
    if not settings.mongo_uri:
        return
    from kb.mongo import connect

    key = Path(settings.models_path).resolve()
    with _MONGO_LOCK:
        if key not in _MONGO:
            client = connect(settings.mongo_uri)
            _MONGO[key] = (client, client[settings.mongo_db]["models"])


def release_mongo() -> None:
    """Close the connections :func:`use_mongo` opened; stores opened afterwards use files only."""
    with _MONGO_LOCK:
        for client, _ in _MONGO.values():
            client.close()
        _MONGO.clear()


@dataclass(frozen=True)
class ModelInfo:
    """The metadata of one stored model.

    Attributes
    ----------
    kind : ``"grasp"`` or ``"base-location"``
    key : ``"all"`` for the grasp model, ``"type/grasp/rff/sf/arm"`` for a classifier
    version : 1 for a new model, one more at each retraining
    trained_at : ISO 8601 time of the training, UTC
    episodes : the ids of the episodes its attempts come from, sorted
    counts : training attempts per class
    n_records : training attempts in all
    path : the file
    """

    kind: str
    key: str
    version: int
    trained_at: str
    episodes: tuple[str, ...]
    counts: dict[str, int]
    n_records: int
    path: Path


def _counts(model: Model) -> dict[str, int]:
    if isinstance(model, SuccessClassifier):
        return model.counts
    out: dict[str, int] = {}
    for r in model.records:
        if r.success:
            out[r.grasp] = out.get(r.grasp, 0) + 1
    return dict(sorted(out.items()))


class ModelStore:
    """Learned models persisted as JSON files under ``directory`` (created on the first save).

    Parameters
    ----------
    directory : where the model files live
    grasp_params : keyword arguments of :meth:`GraspModel.fit` for a new grasp model
    base_params : keyword arguments of :meth:`SuccessClassifier.fit` for a new classifier

    Retraining keeps the parameters a stored model was fitted with.
    """

    def __init__(self, directory: str | os.PathLike[str], grasp_params: Mapping[str, Any] | None = None,
                 base_params: Mapping[str, Any] | None = None) -> None:
        self.directory = Path(directory)
        self.grasp_params = dict(grasp_params or {})
        self.base_params = dict(base_params or {})
        self.mongo = _MONGO.get(self.directory.resolve(), (None, None))[1]
        self._pulled = -PULL_S

    def write(self, target: Path, kind: str, key: str, version: int, text: str) -> None:
        """Store one model file's ``text``: its document first (with MongoDB), then the file."""
        if self.mongo is not None:
            rel = target.relative_to(self.directory).as_posix()
            self.mongo.update_one({"_id": f"{kind}/{key}"}, {"$set": {"kind": kind, "key": key, "version": version,
                                                                     "file": rel, "text": text}}, upsert=True)
        _write_atomic(target, text)

    def pull(self) -> int:
        """Bring the directory up to date with the models collection; returns the files written.

        Without MongoDB, or within :data:`PULL_S` of the last pull, does nothing.
        """
        now = time.monotonic()
        if self.mongo is None or now - self._pulled < PULL_S:
            return 0
        self._pulled = now
        written = 0
        for doc in self.mongo.find({}, {"file": 1, "version": 1, "kind": 1, "key": 1}):
            target = self.directory / str(doc["file"])
            try:
                local = json.loads(target.read_text(encoding="utf-8")).get("version")
            except (OSError, ValueError, AttributeError):
                local = None
            if local != doc.get("version"):
                full = self.mongo.find_one({"_id": doc["_id"]})
                if full is not None:
                    _write_atomic(target, str(full["text"]))
                    written += 1
        return written

    def path(self, kind: str, key: str = GRASP_KEY) -> Path:
        """The file of a model."""
        if kind == GRASP_KIND:
            return self.directory / GRASP_KIND / f"{quote(key, safe='-_')}.json"
        if kind == BASE_KIND:
            parts = ComboKey.parse(key)
            return self.directory / BASE_KIND / (",".join(quote(p, safe="-_") for p in parts) + ".json")
        if kind == MOTION_KIND:
            return self.directory / MOTION_KIND / f"{quote(key, safe='-_')}.json"
        raise ValueError(f"expected a model kind {GRASP_KIND!r} or {BASE_KIND!r}, got {kind!r}")

    def save(self, model: Model, *, version: int | None = None, trained_at: str | None = None) -> ModelInfo:
        """Write a model with its metadata; the version defaults to the stored one plus 1 (or 1)."""
        key = GRASP_KEY if isinstance(model, GraspModel) else str(model.key)
        target = self.path(model.kind, key)
        self.pull()
        if version is None:
            version = self.info(model.kind, key).version + 1 if target.exists() else 1
        doc = {
            "format": FORMAT, "format_version": FORMAT_VERSION, "kind": model.kind, "key": key,
            "version": version,
            "trained_at": trained_at or datetime.now(UTC).isoformat(timespec="seconds"),
            "episodes": sorted({r.episode for r in model.records if r.episode}),
            "counts": _counts(model), "n_records": len(model.records),
            "model": model.to_dict(), "records": [r.to_dict() for r in model.records],
        }
        self.write(target, model.kind, key, version, json.dumps(doc, indent=1, ensure_ascii=False, allow_nan=False))
        return _info(doc, target)

    def _read(self, path: Path, kind: str, key: str) -> dict[str, Any]:
        self.pull()
        try:
            doc = json.loads(path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise NoModel(kind, key, f"no model is stored at {str(path)!r}") from None
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise InvalidModel(str(path), f"expected a JSON model file, got {exc}") from None
        if not isinstance(doc, dict) or doc.get("format") != FORMAT:
            raise InvalidModel(str(path), f"expected the format {FORMAT!r}, got {_get(doc, 'format')!r}")
        if doc.get("format_version") != FORMAT_VERSION:
            raise InvalidModel(str(path), f"expected format_version {FORMAT_VERSION}, got {doc.get('format_version')!r}")
        if doc.get("kind") != kind:
            raise InvalidModel(str(path), f"expected a model of kind {kind!r}, got {doc.get('kind')!r}")
        return doc

    def info(self, kind: str, key: str = GRASP_KEY) -> ModelInfo:
        """The metadata of a stored model; :class:`NoModel` if none is stored."""
        path = self.path(kind, key)
        return _info(self._read(path, kind, key), path)

    def load(self, kind: str, key: str = GRASP_KEY, taxonomy: Taxonomy | None = None) -> Model:
        """A stored model, answering exactly as the saved one; :class:`NoModel` if none is stored."""
        path = self.path(kind, key)
        doc = self._read(path, kind, key)
        try:
            records = [Attempt.from_dict(r) for r in doc["records"]]
            body = doc["model"]
        except (KeyError, TypeError, ValueError) as exc:
            raise InvalidModel(str(path), f"expected 'model' and valid 'records', got an error: {exc}") from None
        if kind == GRASP_KIND:
            return GraspModel.from_dict(body, records, taxonomy, source=str(path))
        return SuccessClassifier.from_dict(body, records, source=str(path))

    def list(self, kind: str | None = None) -> list[ModelInfo]:
        """The metadata of every stored model (or of one kind), sorted by kind and key."""
        self.pull()
        out = []
        for k in (GRASP_KIND, BASE_KIND, MOTION_KIND) if kind is None else (kind,):
            for path in sorted((self.directory / k).glob("[!.]*.json")):
                out.append(_info(self._read(path, k, path.stem), path))
        return sorted(out, key=lambda i: (i.kind, i.key))

    def grasp_model(self, taxonomy: Taxonomy | None = None) -> GraspModel:
        """The stored grasp model; :class:`NoModel` if none is stored."""
        model = self.load(GRASP_KIND, GRASP_KEY, taxonomy)
        assert isinstance(model, GraspModel)
        return model

    def base_model(self, taxonomy: Taxonomy | None = None) -> BaseLocationModel:
        """Every stored base-location classifier as one collection (empty if none is stored)."""
        classifiers = [self.load(BASE_KIND, i.key) for i in self.list(BASE_KIND)]
        return BaseLocationModel([c for c in classifiers if isinstance(c, SuccessClassifier)], taxonomy)

    def update(self, new_records: Iterable[Attempt], *, trained_at: str | None = None,
               grasp_records: Iterable[Attempt] | None = None) -> builtins.list[ModelInfo]:
        """Retrain the models the new attempts belong to, or train new ones; returns what changed.

        ``grasp_records`` are the attempts the grasp model learns from (default: all new
        ones; placings, whose grasp was fixed by the pick-up, are better left out).

        The grasp model and each combination's classifier are refitted on their stored attempts
        plus the new ones (an attempt equal to a stored one counts once) and saved with the
        version bumped; a combination seen for the first time gets a classifier of version 1.
        Models no new attempt adds to are left as they are. A grasp model is not created from
        attempts that all failed.
        """
        new = list(new_records)
        for_grasps = new if grasp_records is None else list(grasp_records)
        changed: builtins.list[ModelInfo] = []
        old_grasp = self._stored(GRASP_KIND, GRASP_KEY)
        records = unique_records(old_grasp.records if old_grasp else (), for_grasps)
        if old_grasp is None or len(records) > len(old_grasp.records):
            params = old_grasp.params if old_grasp else self.grasp_params
            try:
                model = GraspModel.fit(records, **params)
            except NoModel:
                model = None
            if model is not None:
                changed.append(self.save(model, trained_at=trained_at))
        groups: dict[ComboKey, list[Attempt]] = {}
        for r in new:
            groups.setdefault(r.key, []).append(r)
        for key, group in sorted(groups.items()):
            old = self._stored(BASE_KIND, str(key))
            records = unique_records(old.records if old else (), group)
            if old is not None and len(records) == len(old.records):
                continue
            params = old.params if old else self.base_params
            changed.append(self.save(SuccessClassifier.fit(key, records, **params), trained_at=trained_at))
        return changed

    def _stored(self, kind: str, key: str) -> Any:
        self.pull()
        return self.load(kind, key) if self.path(kind, key).exists() else None

    def __repr__(self) -> str:
        return f"ModelStore({str(self.directory)!r})"


def _get(doc: object, field: str) -> object:
    return doc.get(field) if isinstance(doc, dict) else type(doc).__name__


def _info(doc: Mapping[str, Any], path: Path) -> ModelInfo:
    try:
        return ModelInfo(str(doc["kind"]), str(doc["key"]), int(doc["version"]), str(doc["trained_at"]),
                         tuple(doc["episodes"]), dict(doc["counts"]), int(doc["n_records"]), path)
    except (KeyError, TypeError, ValueError) as exc:
        raise InvalidModel(str(path), f"expected the metadata fields, got an error: {exc!r}") from None


def _write_atomic(target: Path, text: str) -> None:
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=".", suffix=".json.tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, target)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
