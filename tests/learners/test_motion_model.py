"""The predictive motion model on a tiny synthetic demonstration: it learns it, and a stored model
generates exactly what the trained one did."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from learners.motion.model import MotionModel, TrainConfig
from learners.motion.store import load_motion_model, save_motion_model
from learners.store import ModelStore
from tests.motion_data import LEFT_HAND, tiny_demo

CONFIG = TrainConfig(hidden=16, steps=200, learning_rate=1e-2, noise=0.0, seed=0, stride=1, drift=0.0, clock=1.0,
                     focus=4.0)


@pytest.fixture(scope="module")
def trained() -> MotionModel:
    return MotionModel.fit([tiny_demo()], CONFIG, origin=(0.0, 0.0, 0.72))


def test_the_model_learns_the_sequence(trained: MotionModel) -> None:
    # The loss is the weighted mean squared error of the scaled frame changes over all 147 values:
    # 18 of them (the left hand's six positions) change by exactly 1 after scaling; the weights are
    # 4 on the 15 values the executor plays (the left wrist's 7, the left thumb's and index
    # finger's orientations 4 + 4) and 1 elsewhere, so predicting no change scores
    # (3 * 4 + 15) / (132 + 15 * 4) = 27/192 = 0.141; the bound is 5 % of that.
    assert trained.losses[0] > 0.1
    assert trained.losses[-1] < 0.007
    demo = tiny_demo()
    out = trained.generate(demo.box[0], "above")
    assert out.shape == (12, 147)
    wrist = LEFT_HAND[0]
    # closed loop, the wrist ends within 2 cm of where the demonstration's did (it travelled 28 cm)
    assert np.linalg.norm(out[-1, wrist * 7:wrist * 7 + 3] - demo.parts[-1, wrist, :3]) < 0.02


def test_a_saved_model_generates_the_same_motion(trained: MotionModel, tmp_path: Path) -> None:
    store = ModelStore(tmp_path / "models")
    info = save_motion_model(store, trained, [tiny_demo()])
    assert (info.kind, info.key, info.version, info.episodes, info.counts) == (
        "motion", "lstm", 1, ("Teleop_P1_above_0",), {"above": 1})
    loaded = load_motion_model(store)
    box = [0.32, 0.12, 0.76, 0.0, 0.0, 0.0, 1.0]
    np.testing.assert_array_equal(loaded.generate(box, "above"), trained.generate(box, "above"))
    assert [i.key for i in store.list("motion")] == ["lstm"]


def test_an_unknown_approach_is_refused(trained: MotionModel) -> None:
    with pytest.raises(ValueError, match="expected an approach of \\['above'\\], got 'below'"):
        trained.generate([0.3, 0.1, 0.76, 0, 0, 0, 1], "below")


def test_the_training_drift_and_the_loss_weights() -> None:
    from learners.motion.model import _drift_matrix, _weights

    # row t sums the shocks 0..t, each decayed by 0.8 per step since it happened
    np.testing.assert_allclose(_drift_matrix(3), [[1.0, 0.0, 0.0], [0.8, 1.0, 0.0], [0.64, 0.8, 1.0]])
    w = _weights(4.0)
    # the left wrist's 7 values (bone 8: 56..62) and the thumb's and index finger's orientations
    # (bones 10 and 11: 73..76, 80..83) weigh 4, the other 132 weigh 1
    assert w.sum() == 132 + 15 * 4
    assert list(np.flatnonzero(w == 4.0)) == [*range(56, 63), *range(73, 77), *range(80, 84)]
