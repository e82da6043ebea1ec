"""Tests of learners.base_model: Gaussian naive Bayes by hand, distributions and sampling."""
from __future__ import annotations

import math

import numpy as np
import pytest

from learners.base_model import BaseLocationModel, SuccessClassifier, ring_grid
from learners.errors import InvalidRecord, NoModel
from learners.records import Attempt, ComboKey

KEY = ComboKey("cup", "front", "front", "bottom", "left")
S45 = math.sqrt(0.5)


def at(key: ComboKey, x: float, y: float, success: bool, episode: str = "") -> Attempt:
    t, g, rff, sf, arm = key
    return Attempt(t, arm, g, rff, sf, x, y, success, episode)


# Successes at (0.6, -0.1), (0.8, 0.1): mean (0.7, 0.0), variances (0.01, 0.01).
# Failures at (1.0, 0.2), (1.4, 0.4): mean (1.2, 0.3), variances (0.04, 0.01).
TINY = [at(KEY, 0.6, -0.1, True, "e1"), at(KEY, 0.8, 0.1, True, "e2"),
        at(KEY, 1.0, 0.2, False, "e3"), at(KEY, 1.4, 0.4, False, "e4")]


def test_gaussian_nb_parameters_of_the_tiny_set() -> None:
    c = SuccessClassifier.fit(KEY, TINY)
    assert c.classes == (False, True)
    np.testing.assert_allclose(c.priors, [0.5, 0.5])
    np.testing.assert_allclose(c.means, [[1.2, 0.3], [0.7, 0.0]], atol=1e-12)
    # var_smoothing adds 1e-9 x 0.0875 (the largest coordinate variance of the four points).
    np.testing.assert_allclose(c.variances, [[0.04, 0.01], [0.01, 0.01]], atol=1e-9)
    assert c.counts == {"success": 2, "failure": 2}


def test_gaussian_nb_probabilities_computed_by_hand() -> None:
    # At (0.9, 0.1): success quad (0.2²+0.1²)/0.01 = 5, failure 0.3²/0.04 + 0.2²/0.01 = 6.25;
    # log p(x,s) - log p(x,f) = -1/2 [ln(0.01/0.04) + 5 - 6.25] = ln 2 + 0.625,
    # so P(success) = 2e^0.625 / (1 + 2e^0.625) = 0.78887328...
    # At (0.7, 0.0): quads 0 and 0.5²/0.04 + 0.3²/0.01 = 15.25, so the logit is ln 2 + 7.625.
    c = SuccessClassifier.fit(KEY, TINY)
    p = c.success_probability([[0.9, 0.1], [0.7, 0.0]])
    np.testing.assert_allclose(p, [0.7888732804838706, 0.9997560119229482], rtol=1e-7)
    # p(x, success) at the success mean: 0.5 / (2 pi sqrt(0.01 * 0.01)).
    assert c.success_density([[0.7, 0.0]])[0] == pytest.approx(0.5 / (2 * math.pi * 0.01), rel=1e-7)


def test_numpy_answers_match_scikit_learn() -> None:
    from sklearn.naive_bayes import GaussianNB

    rng = np.random.default_rng(7)
    xy = rng.normal(0.0, 0.4, size=(40, 2))
    ok = rng.random(40) < 0.5
    c = SuccessClassifier.fit(KEY, [at(KEY, float(x), float(y), bool(s)) for (x, y), s in zip(xy, ok)])
    reference = GaussianNB().fit(xy, ok)
    query = rng.normal(0.0, 0.6, size=(25, 2))
    np.testing.assert_allclose(c.success_probability(query), reference.predict_proba(query)[:, 1], rtol=1e-9)


def test_variances_are_floored_at_min_std() -> None:
    c = SuccessClassifier.fit(KEY, [at(KEY, 0.5, 0.0, True), at(KEY, 0.9, 0.0, False)], min_std=0.05)
    np.testing.assert_allclose(c.variances, 0.0025)
    # Equal variances and priors: P(success) is 1/2 half-way between the means.
    assert c.success_probability([[0.7, 0.3]])[0] == pytest.approx(0.5)


def test_fit_rejects_records_of_another_combination() -> None:
    other = at(ComboKey("cup", "top", "front", "bottom", "left"), 0.5, 0.0, True)
    with pytest.raises(InvalidRecord, match="cup/top/front/bottom/left"):
        SuccessClassifier.fit(KEY, [*TINY, other])


OBJECT = [2.0, 1.0, 0.8, 0.0, 0.0, S45, S45]  # the object's +x along map +y


@pytest.fixture(scope="module")
def model() -> BaseLocationModel:
    fork = ComboKey("fork", "front", "front", "bottom", "left")
    return BaseLocationModel.fit(TINY + [at(fork, -0.6, 0.0, True), at(fork, -0.8, 0.1, True),
                                         at(fork, 0.2, 0.5, False), at(fork, 0.0, 0.7, False)])


def test_distribution_is_zero_where_blocked_and_sums_to_one(model: BaseLocationModel) -> None:
    grid = ring_grid(OBJECT, 0.45, 0.85, 0.05)
    points, p = model.distribution(KEY, OBJECT, grid, blocked=lambda x, y: x < 2.0)
    assert points.shape == grid.shape and p.shape == (len(grid),)
    assert p.sum() == pytest.approx(1.0)
    assert np.all(p[points[:, 0] < 2.0] == 0.0) and np.all(p[points[:, 0] >= 2.0] > 0.0)
    # Unblocked points keep the ratio of their success probabilities (object frame: rotate by -90°).
    i, j = 0, int(np.argmax(p))
    assert points[i, 0] >= 2.0
    uv = np.array([[points[k, 1] - 1.0, -(points[k, 0] - 2.0)] for k in (i, j)])
    expected = model.classifiers[KEY].success_probability(uv)
    assert p[i] / p[j] == pytest.approx(expected[0] / expected[1])
    mask = grid[:, 1] > 1.0
    _, q = model.distribution(KEY, OBJECT, grid, blocked=mask)
    assert np.all(q[mask] == 0.0) and q.sum() == pytest.approx(1.0)


def test_distribution_with_everything_blocked_has_no_model(model: BaseLocationModel) -> None:
    grid = ring_grid(OBJECT, 0.45, 0.85, 0.1)
    with pytest.raises(NoModel, match="blocked or score zero"):
        model.distribution(KEY, OBJECT, grid, blocked=np.ones(len(grid), dtype=bool))
    with pytest.raises(InvalidRecord, match="mask of shape"):
        model.distribution(KEY, OBJECT, grid, blocked=[True, False])


def test_sample_draws_distinct_unblocked_points_facing_the_object(model: BaseLocationModel) -> None:
    grid = ring_grid(OBJECT, 0.45, 0.85, 0.05)
    poses = model.sample(KEY, OBJECT, grid, 6, seed=3, blocked=lambda x, y: x < 2.0)
    assert poses.shape == (6, 7)
    assert np.array_equal(poses, model.sample(KEY, OBJECT, grid, 6, seed=3, blocked=lambda x, y: x < 2.0))
    assert len({(x, y) for x, y in poses[:, :2]}) == 6
    assert np.all(poses[:, 0] >= 2.0) and np.all(poses[:, 2] == 0.0)
    for x, y, _, qx, qy, qz, qw in poses:
        yaw = 2.0 * math.atan2(qz, qw)
        to_object = math.atan2(1.0 - y, 2.0 - x)
        assert math.cos(yaw - to_object) == pytest.approx(1.0)
        assert (qx, qy) == (0.0, 0.0)


def test_unseen_type_mixes_the_related_types_with_the_combination(model: BaseLocationModel) -> None:
    # Spoon: fork (1/3) and cup (1/6) have grasp front, faces front/bottom, arm left -> 2/3, 1/3.
    spoon = ("spoon", "front", "front", "bottom", "left")
    parts = {c.key.object_type: w for c, w in model.mixture(spoon)}
    assert parts == pytest.approx({"fork": 2 / 3, "cup": 1 / 3})
    xy = np.array([[-0.6, 0.0], [0.9, 0.1]])
    fork = model.classifiers[ComboKey("fork", "front", "front", "bottom", "left")]
    expected = 2 / 3 * fork.success_probability(xy) + 1 / 3 * model.classifiers[KEY].success_probability(xy)
    np.testing.assert_allclose(model.success_probability(spoon, xy), expected)
    np.testing.assert_allclose(model.success_probability("spoon/front/front/bottom/left", xy), expected)


def test_no_model_for_untried_combinations(model: BaseLocationModel) -> None:
    with pytest.raises(NoModel, match="never tried in this combination"):
        model.mixture(("cup", "top", "front", "bottom", "left"))
    with pytest.raises(NoModel, match="no seen type was tried"):
        model.mixture(("spoon", "top", "front", "bottom", "left"))
    with pytest.raises(NoModel, match="'teapot'"):
        model.mixture(("teapot", "front", "front", "bottom", "left"))


def test_successes_only_score_uniformly_unless_joint_is_asked() -> None:
    key = ComboKey("bowl", "top", "front", "bottom", "left")
    m = BaseLocationModel.fit([at(key, -0.6, 0.0, True), at(key, -0.7, 0.1, True)])
    grid = np.array([[-0.65, 0.05], [0.6, 0.0], [0.0, 0.6]])
    origin = [0.0, 0.0, 0.8, 0.0, 0.0, 0.0, 1.0]
    _, p = m.distribution(key, origin, grid)
    np.testing.assert_allclose(p, [1 / 3, 1 / 3, 1 / 3])
    _, q = m.distribution(key, origin, grid, score="joint")
    assert int(np.argmax(q)) == 0 and q.sum() == pytest.approx(1.0)


def test_ring_grid_keeps_the_reach_ring_around_the_object() -> None:
    grid = ring_grid(OBJECT, 0.45, 0.85, 0.05)
    r = np.hypot(grid[:, 0] - 2.0, grid[:, 1] - 1.0)
    assert r.min() >= 0.45 - 1e-9 and r.max() <= 0.85 + 1e-9
    assert np.any(np.all(np.isclose(grid, [2.5, 1.0]), axis=1))
    assert len(ring_grid(OBJECT, 0.0, 0.1, 0.1)) == 5
    with pytest.raises(ValueError, match="r_min <= r_max"):
        ring_grid(OBJECT, 0.9, 0.5)
