"""PyBullet robot executor and VR demonstrator (talks to the service over HTTP only).

Modules: :mod:`sim.vr.kitchens` (kitchen data, semantic maps), :mod:`sim.vr.objects`
(object models, grasp faces), :mod:`sim.vr.vrlog` (legacy USemLog writers),
:mod:`sim.robot.world`, :mod:`sim.robot.robots`, :mod:`sim.robot.actions` (the PyBullet robot: world, bodies, primitives),
:mod:`sim.vr.demonstrator` (the simulated human), :mod:`sim.vr.batches` (episode
batches). Importing ``sim`` imports none of them, so pybullet loads only when needed.
"""
__all__: list[str] = ["kitchens", "objects", "vrlog", "demonstrator", "batches", "world", "robots", "actions"]
