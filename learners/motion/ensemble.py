"""An ensemble of predictive motion models: K LSTMs trained alike but for the seed.

One LSTM's closed-loop result depends much on its training seed (the network's initialisation
and the training noise and drift), so the ensemble trains ``K`` of them with the seeds
``seed, seed + 1, ..., seed + K - 1`` and generates with all of them side by side: at every
step each LSTM sees the same frame and the next frame is the frame plus the mean of their
predicted changes (:func:`learners.motion.model.generate_closed_loop`). The members share the
normaliser and the start postures (both follow from the demonstrations alone).
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any, Sequence

import numpy as np

from learners.motion.dataset import Demonstration
from learners.motion.model import MotionModel, Normaliser, TrainConfig, generate_closed_loop

__all__ = ["MotionEnsemble"]


@dataclass
class MotionEnsemble:
    """Trained motion models whose predicted changes are averaged at every closed-loop step."""

    members: tuple[MotionModel, ...]

    def __post_init__(self) -> None:
        if not self.members:
            raise ValueError("expected at least one member model, got none")
        base = replace(self.members[0].config, seed=0)
        for m in self.members[1:]:
            if replace(m.config, seed=0) != base or m.length != self.members[0].length:
                raise ValueError(f"expected members trained alike but for the seed, got {base} and {m.config}")

    @classmethod
    def fit(cls, demos: Sequence[Demonstration], config: TrainConfig = TrainConfig(), k: int = 3,
            origin: Sequence[float] = (0.0, 0.0, 0.0)) -> MotionEnsemble:
        """``k`` models trained on ``demos`` with the seeds ``config.seed`` to ``config.seed + k - 1``."""
        if k < 1:
            raise ValueError(f"expected at least one member (k >= 1), got k={k}")
        return cls(tuple(MotionModel.fit(demos, replace(config, seed=config.seed + i), origin) for i in range(k)))

    @property
    def config(self) -> TrainConfig:
        """The first member's configuration (the others differ only in the seed)."""
        return self.members[0].config

    @property
    def norm(self) -> Normaliser:
        return self.members[0].norm

    @property
    def episodes(self) -> tuple[str, ...]:
        return self.members[0].episodes

    @property
    def losses(self) -> list[float]:
        """The members' mean loss at each recorded training step."""
        return [float(v) for v in np.mean([m.losses for m in self.members], axis=0)]

    def generate(self, box_pose: Sequence[float], approach: str, start: Sequence[float] | None = None,
                 steps: int | None = None, time: float = 0.0) -> np.ndarray:
        """As :meth:`MotionModel.generate`, the members' changes averaged at every step."""
        return generate_closed_loop(self.members, box_pose, approach, start, steps, time)

    def to_dict(self) -> dict[str, Any]:
        """The members as :meth:`MotionModel.to_dict` gives them."""
        return {"members": [m.to_dict() for m in self.members]}

    @classmethod
    def from_dict(cls, d: dict[str, Any], episodes: Sequence[str] = ()) -> MotionEnsemble:
        """An ensemble from :meth:`to_dict`'s output."""
        return cls(tuple(MotionModel.from_dict(m, episodes) for m in d["members"]))
