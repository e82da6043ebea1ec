"""The ensemble of motion models: the closed loop adds the mean of the members' changes, and a
stored ensemble generates exactly what the trained one did."""
from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from learners.motion.ensemble import MotionEnsemble
from learners.motion.model import MotionModel, TrainConfig
from learners.motion.store import load_motion_model, save_motion_model
from learners.store import ModelStore
from tests.motion_data import tiny_demo

CONFIG = TrainConfig(hidden=4, steps=2, noise=0.0, seed=0, stride=1, drift=0.0, clock=1.0)
BOX = [0.32, 0.12, 0.76, 0.0, 0.0, 0.0, 1.0]


def _constant(model: MotionModel, change: float) -> MotionModel:
    """``model`` with its head predicting ``change`` (scaled) for every value whatever the state."""
    import equinox as eqx
    import jax.numpy as jnp

    head = model.params["head"]
    head = eqx.tree_at(lambda h: (h.weight, h.bias), head,
                       (jnp.zeros_like(head.weight), jnp.full_like(head.bias, change)))
    return replace(model, params={**model.params, "head": head})


@pytest.fixture(scope="module")
def ensemble() -> MotionEnsemble:
    return MotionEnsemble.fit([tiny_demo()], CONFIG, k=2, origin=(0.0, 0.0, 0.72))


def test_the_members_differ_only_in_the_seed(ensemble: MotionEnsemble) -> None:
    assert [m.config.seed for m in ensemble.members] == [0, 1]
    with pytest.raises(ValueError, match="expected members trained alike but for the seed"):
        MotionEnsemble((ensemble.members[0], replace(ensemble.members[1], config=replace(CONFIG, hidden=8))))


def test_the_closed_loop_adds_the_mean_change(ensemble: MotionEnsemble) -> None:
    # heads that predict 0.2 and 0.6 scaled changes: the ensemble moves every value by
    # (0.2 + 0.6) / 2 = 0.4 of its change scale per step
    a, b = _constant(ensemble.members[0], 0.2), _constant(ensemble.members[1], 0.6)
    both = MotionEnsemble((a, b)).generate(BOX, "above", steps=3)
    first = both[0]
    np.testing.assert_allclose(both, [first + k * 0.4 * a.norm.delta_std for k in range(4)], atol=1e-5)


def test_a_saved_ensemble_generates_the_same_motion(ensemble: MotionEnsemble, tmp_path: Path) -> None:
    store = ModelStore(tmp_path / "models")
    save_motion_model(store, ensemble, [tiny_demo()])
    loaded = load_motion_model(store)
    assert isinstance(loaded, MotionEnsemble) and len(loaded.members) == 2
    np.testing.assert_array_equal(loaded.generate(BOX, "above", steps=3), ensemble.generate(BOX, "above", steps=3))
