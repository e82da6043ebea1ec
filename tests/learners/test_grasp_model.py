"""Tests of learners.grasp_model on a tiny hand-made data set."""
from __future__ import annotations

import pytest

from learners import _sklearn
from learners.errors import MissingDependency, NoModel
from learners.grasp_model import GraspModel
from learners.records import Attempt


def attempts(object_type: str, grasp: str, rff: str, arm: str, success: bool, n: int,
             distance: float = 0.6) -> list[Attempt]:
    return [Attempt(object_type, arm, grasp, rff, "bottom", -distance, 0.0, success, f"{object_type}-{i}")
            for i in range(n)]


# Bowls succeed from the top when seen from the front and by the side they show otherwise;
# cups by the handle with the right arm and from the front with the left; forks from the top.
DATA = (
    attempts("bowl", "top", "front", "left", True, 4)
    + attempts("bowl", "left-side", "left-side", "left", True, 3)
    + attempts("cup", "handle", "front", "right", True, 4)
    + attempts("cup", "front", "front", "left", True, 2)
    + attempts("fork", "top", "front", "left", True, 4)
    + attempts("fork", "front", "front", "left", False, 3)
)


@pytest.fixture(scope="module")
def model() -> GraspModel:
    return GraspModel.fit(DATA)


def test_ranks_the_grasp_that_succeeded_first(model: GraspModel) -> None:
    assert model.predict("bowl", "front", "bottom", "left", 0.6)[0][0] == "top"
    assert model.predict("bowl", "left-side", "bottom", "left", 0.6)[0][0] == "left-side"
    assert model.predict("cup", "front", "bottom", "right", 0.6)[0][0] == "handle"
    assert model.predict("cup", "front", "bottom", "left", 0.6)[0][0] == "front"
    assert model.predict("fork", "front", "bottom", "left", 0.6)[0][0] == "top"


def test_answers_are_a_sorted_distribution(model: GraspModel) -> None:
    ranked = model.predict("cup", "front", "bottom", "right", 0.6)
    assert [g for g, _ in ranked] == sorted(model.grasps, key=dict(ranked).__getitem__, reverse=True)
    assert sum(p for _, p in ranked) == pytest.approx(1.0)
    assert model.types == ("bowl", "cup", "fork")
    assert set(model.grasps) == {"front", "handle", "left-side", "top"}


def test_allowed_grasps_drop_the_rest_and_renormalise(model: GraspModel) -> None:
    full = model.probabilities("cup", "front", "bottom", "right", 0.6)
    ranked = model.predict("cup", "front", "bottom", "right", 0.6, allowed_grasps=["top", "front", "teleport"])
    assert [g for g, _ in ranked] == sorted(["top", "front"], key=full.__getitem__, reverse=True)
    total = full["top"] + full["front"]
    assert dict(ranked) == pytest.approx({"top": full["top"] / total, "front": full["front"] / total})
    with pytest.raises(NoModel, match="none of the allowed grasps"):
        model.predict("cup", "front", "bottom", "right", 0.6, allowed_grasps=["teleport"])


def test_unseen_spoon_is_the_similarity_weighted_mixture(model: GraspModel) -> None:
    # Weights from the taxonomy: fork 10/21, bowl 6/21, cup 5/21 (tests/learners/test_taxonomy.py).
    args = ("front", "bottom", "left", 0.6)
    seen = {t: model.probabilities(t, *args) for t in ("fork", "bowl", "cup")}
    expected = {g: 10 / 21 * seen["fork"][g] + 6 / 21 * seen["bowl"][g] + 5 / 21 * seen["cup"][g]
                for g in model.grasps}
    assert model.probabilities("spoon", *args) == pytest.approx(expected)
    ranked = model.predict("spoon", *args, allowed_grasps=["top", "front"])
    assert ranked[0][0] == "top"
    total = expected["top"] + expected["front"]
    assert ranked[0][1] == pytest.approx(expected["top"] / total)


def test_unrelated_unseen_type_has_no_model(model: GraspModel) -> None:
    with pytest.raises(NoModel, match="no grasp model for 'timepoint'"):
        model.predict("timepoint", "front", "bottom", "left", 0.6)
    with pytest.raises(NoModel, match="'teapot'"):
        model.predict("teapot", "front", "bottom", "left", 0.6)


def test_earlier_side_spellings_are_the_same_face(model: GraspModel) -> None:
    assert model.predict("bowl", "left-side", "bottom", "left", 0.6) == model.predict("bowl", "left", "bottom", "left", 0.6)


def test_rules_list_the_strongest_weight_first(model: GraspModel) -> None:
    rules = model.rules()
    assert len(rules) == len(model.grasps) * (len(model.features) + 1)
    weights = [(abs(w), w, gi, fi) for gi, row in enumerate(model.coef) for fi, w in enumerate(row)]
    weights += [(abs(w), w, gi, None) for gi, w in enumerate(model.intercept)]
    _, w, gi, fi = max(weights)
    cond = "(bias)" if fi is None else model.features[fi]
    assert rules[0].startswith(f"grasp={model.grasps[gi]} ")
    assert cond in rules[0] and rules[0].endswith(f"w={w:+.2f}")
    assert model.rules(top=3) == rules[:3]
    assert all(abs(float(r.rsplit("w=", 1)[1])) >= 0.5 for r in model.rules(min_abs=0.5))
    assert any(r.startswith("grasp=handle if type=cup ∧ arm=right: w=+") for r in rules)


def test_failures_count_for_the_alternatives_only_when_asked() -> None:
    data = attempts("fork", "top", "front", "left", True, 2) + attempts("fork", "front", "front", "left", True, 2) \
        + attempts("fork", "front", "front", "left", False, 4)
    plain = GraspModel.fit(data).probabilities("fork", "front", "bottom", "left", 0.6)
    weighted = GraspModel.fit(data, failure_weight=1.0).probabilities("fork", "front", "bottom", "left", 0.6)
    assert plain["top"] == pytest.approx(0.5, abs=1e-6)
    assert weighted["top"] > 0.6


def test_one_grasp_only_and_no_success() -> None:
    only = GraspModel.fit(attempts("fork", "top", "front", "left", True, 2))
    assert only.predict("spoon", "front", "bottom", "left", 0.5) == [("top", 1.0)]
    with pytest.raises(NoModel, match="none of the 3 attempts succeeded"):
        GraspModel.fit(attempts("fork", "top", "front", "left", False, 3))


def test_training_without_scikit_learn_names_the_package(monkeypatch: pytest.MonkeyPatch) -> None:
    def missing(name: str) -> None:
        raise ImportError(f"No module named {name!r}")

    monkeypatch.setattr(_sklearn.importlib, "import_module", missing)
    with pytest.raises(MissingDependency, match="pip install scikit-learn"):
        GraspModel.fit(DATA)
