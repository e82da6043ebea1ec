"""The predictive motion model learned from teleoperation demonstrations, and its baselines.

:mod:`~learners.motion.dataset` reads the demonstrations back from the memory,
:mod:`~learners.motion.model` is the LSTM, :mod:`~learners.motion.ensemble` averages K of them,
:mod:`~learners.motion.baselines` replays or generalises (DMP) the nearest demonstration,
:mod:`~learners.motion.store` keeps them in the model store.
"""
__all__: list[str] = ["dataset", "model", "ensemble", "baselines", "store"]
