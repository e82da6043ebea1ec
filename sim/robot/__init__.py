"""The robot: a PyBullet world of a kitchen, robot bodies, primitive actions and the plan executive.

Modules: :mod:`~sim.robot.world` (furniture and objects), :mod:`~sim.robot.robots` (PR2 and Boxy
from ``sim/models``), :mod:`~sim.robot.actions` (navigate, perceive, grasp, place, park: each
returns an :class:`~sim.robot.actions.Outcome`), :mod:`~sim.robot.decisions` (asked parameters,
run results), :mod:`~sim.robot.executive` (transporting, table setting), :mod:`~sim.robot.robotlog`
(robot episodes). It imports :mod:`sim.vr` (kitchens, objects, log writers), :mod:`sim._common`
and :mod:`kb.pose`; the memory only over HTTP.
"""
__all__: list[str] = ["world", "robots", "actions", "decisions", "executive", "robotlog", "humanoid"]
