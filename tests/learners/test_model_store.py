"""Tests of learners.store: JSON persistence, metadata, updates."""
from __future__ import annotations

import json
from datetime import datetime
from pathlib import Path

import numpy as np
import pytest

from learners import _sklearn
from learners.base_model import BaseLocationModel, SuccessClassifier, ring_grid
from learners.errors import InvalidModel, NoModel
from learners.grasp_model import GraspModel
from learners.records import Attempt, ComboKey
from kb.settings import Settings
from learners.store import ModelStore

CUP = ComboKey("cup", "front", "front", "bottom", "left")
FORK = ComboKey("fork", "top", "front", "bottom", "left")
OBJECT = [1.0, 2.0, 0.8, 0.0, 0.0, 0.0, 1.0]


def at(key: ComboKey, x: float, y: float, success: bool, episode: str) -> Attempt:
    t, g, rff, sf, arm = key
    return Attempt(t, arm, g, rff, sf, x, y, success, episode)


RECORDS = [
    at(CUP, -0.6, -0.1, True, "ep-1"), at(CUP, -0.8, 0.1, True, "ep-2"),
    at(CUP, -1.0, 0.3, False, "ep-2"), at(CUP, 0.4, 0.4, False, "ep-3"),
    at(FORK, -0.5, 0.0, True, "ep-3"), at(FORK, -0.7, 0.2, True, "ep-4"), at(FORK, 0.1, -0.6, False, "ep-4"),
]
QUERIES = [("cup", "front", "bottom", "left", 0.7), ("fork", "front", "bottom", "left", 0.5),
           ("spoon", "front", "bottom", "left", 0.6), ("bowl", "left-side", "bottom", "left", 0.9)]


def test_a_loaded_grasp_model_answers_identically(tmp_path: Path) -> None:
    store = ModelStore(tmp_path)
    model = GraspModel.fit(RECORDS)
    info = store.save(model)
    loaded = store.grasp_model()
    assert [loaded.predict(*q) for q in QUERIES] == [model.predict(*q) for q in QUERIES]
    assert loaded.rules() == model.rules()
    assert loaded.records == model.records
    assert (info.kind, info.key, info.version, info.n_records) == ("grasp", "all", 1, 7)
    assert info.counts == {"front": 2, "top": 2}
    assert info.episodes == ("ep-1", "ep-2", "ep-3", "ep-4")
    assert datetime.fromisoformat(info.trained_at).tzinfo is not None


def test_a_loaded_base_model_answers_identically(tmp_path: Path) -> None:
    store = ModelStore(tmp_path)
    model = BaseLocationModel.fit(RECORDS)
    for c in model.classifiers.values():
        store.save(c)
    loaded = store.base_model()
    grid = ring_grid(OBJECT, 0.45, 0.85, 0.05)
    for key in (CUP, FORK, ("spoon", "top", "front", "bottom", "left")):
        a, b = model.distribution(key, OBJECT, grid), loaded.distribution(key, OBJECT, grid)
        assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])
        assert np.array_equal(model.sample(key, OBJECT, grid, 4, seed=1), loaded.sample(key, OBJECT, grid, 4, seed=1))
    assert [i.key for i in store.list("base-location")] == [str(CUP), str(FORK)]


def test_loading_and_answering_need_no_scikit_learn(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    store = ModelStore(tmp_path)
    store.update(RECORDS)
    expected = GraspModel.fit(RECORDS).predict(*QUERIES[0])

    def missing(name: str) -> None:
        raise ImportError(name)

    monkeypatch.setattr(_sklearn.importlib, "import_module", missing)
    assert store.grasp_model().predict(*QUERIES[0]) == expected
    assert store.base_model().success_probability(CUP, [[-0.7, 0.0]]).shape == (1,)


def test_files_are_plain_json_with_metadata(tmp_path: Path) -> None:
    store = ModelStore(tmp_path)
    store.update(RECORDS, trained_at="2025-01-31T12:00:00+00:00")
    files = sorted(p.relative_to(tmp_path).as_posix() for p in tmp_path.rglob("*") if p.is_file())
    assert files == ["base-location/cup,front,front,bottom,left.json",
                     "base-location/fork,top,front,bottom,left.json", "grasp/all.json"]
    doc = json.loads((tmp_path / files[0]).read_text(encoding="utf-8"))
    assert {k: doc[k] for k in ("format", "format_version", "kind", "key", "version", "trained_at",
                                "episodes", "counts", "n_records")} == {
        "format": "episodic-kb/learned-model", "format_version": 1, "kind": "base-location",
        "key": "cup/front/front/bottom/left", "version": 1, "trained_at": "2025-01-31T12:00:00+00:00",
        "episodes": ["ep-1", "ep-2", "ep-3"], "counts": {"success": 2, "failure": 2}, "n_records": 4}
    assert doc["model"]["classes"] == [False, True]
    assert doc["records"][0] == RECORDS[0].to_dict()


def test_update_retrains_matching_models_and_creates_new_ones(tmp_path: Path) -> None:
    store = ModelStore(tmp_path)
    assert {i.key: i.version for i in store.update(RECORDS)} == {"all": 1, str(CUP): 1, str(FORK): 1}
    bowl = ComboKey("bowl", "top", "front", "bottom", "right")
    new = [at(CUP, -0.7, 0.0, True, "ep-5"), at(bowl, -0.6, 0.0, True, "ep-5")]
    changed = store.update(new + RECORDS[:2])  # the two old records count once
    assert {i.key: i.version for i in changed} == {"all": 2, str(CUP): 2, str(bowl): 1}
    assert store.info("base-location", str(FORK)).version == 1
    cup = store.load("base-location", str(CUP))
    assert isinstance(cup, SuccessClassifier)
    assert cup.records == (*RECORDS[:4], new[0])
    assert np.array_equal(cup.means, SuccessClassifier.fit(CUP, [*RECORDS[:4], new[0]]).means)
    assert store.grasp_model().types == ("bowl", "cup", "fork")
    assert store.update(RECORDS) == []
    assert [i.kind for i in store.list()] == ["base-location"] * 3 + ["grasp"]
    assert not [p for p in tmp_path.rglob(".*")]


def test_update_keeps_the_stored_parameters(tmp_path: Path) -> None:
    store = ModelStore(tmp_path, grasp_params={"c": 0.1}, base_params={"min_std": 0.5})
    store.update(RECORDS)
    later = ModelStore(tmp_path)
    later.update([at(CUP, -0.7, 0.0, True, "ep-9")])
    assert later.grasp_model().params["c"] == 0.1
    cup = later.load("base-location", str(CUP))
    assert isinstance(cup, SuccessClassifier) and np.all(cup.variances >= 0.25)


def test_missing_and_malformed_files(tmp_path: Path) -> None:
    store = ModelStore(tmp_path)
    with pytest.raises(NoModel, match="no grasp model for 'all'"):
        store.grasp_model()
    assert store.list() == [] and store.base_model().classifiers == {}
    path = store.path("grasp")
    path.parent.mkdir(parents=True)
    path.write_text("{not json", encoding="utf-8")
    with pytest.raises(InvalidModel, match="all.json: expected a JSON model file"):
        store.grasp_model()
    path.write_text(json.dumps({"format": "pickle"}), encoding="utf-8")
    with pytest.raises(InvalidModel, match="expected the format 'episodic-kb/learned-model', got 'pickle'"):
        store.grasp_model()
    with pytest.raises(ValueError, match="expected a model kind"):
        store.path("arm")


@pytest.mark.mongo
def test_models_live_in_mongodb(tmp_path: Path, mongo_settings: Settings) -> None:
    """With KB_MONGO_URI a store on a fresh directory reads what another process saved."""
    from learners.store import release_mongo, use_mongo

    s1 = mongo_settings.model_copy(update={"models_dir": tmp_path / "one"})
    s2 = mongo_settings.model_copy(update={"models_dir": tmp_path / "two"})
    use_mongo(s1)
    use_mongo(s2)
    try:
        model = GraspModel.fit(RECORDS)
        info = ModelStore(s1.models_path).save(model)
        other = ModelStore(s2.models_path)  # an empty directory: a process without the files
        assert [i.key for i in other.list()] == ["all"]
        loaded = other.grasp_model()
        assert [loaded.predict(*q) for q in QUERIES] == [model.predict(*q) for q in QUERIES]
        assert other.info("grasp").version == info.version == 1
        assert ModelStore(s2.models_path).save(model).version == 2  # the version follows the database
        again = ModelStore(s1.models_path)
        assert again.info("grasp").version == 2
    finally:
        release_mongo()
