"""Private helpers shared by :mod:`sim.vr` and :mod:`sim.robot`: :mod:`~sim._common.bullet` (the one pybullet adapter)."""
__all__: list[str] = ["bullet"]
