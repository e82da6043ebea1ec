"""PyBullet robot executor and VR demonstrator (talks to the service over HTTP only).

Modules: :mod:`sim.kitchens` (kitchen data, semantic maps), :mod:`sim.objects`
(object models, grasp faces), :mod:`sim.vrlog` (legacy USemLog writers),
:mod:`sim.world`, :mod:`sim.robots`, :mod:`sim.actions` (the PyBullet robot: world, bodies, primitives),
:mod:`sim.demonstrator` (the simulated human), :mod:`sim.batches` (episode
batches). Importing ``sim`` imports none of them, so pybullet loads only when needed.
"""
__all__: list[str] = ["kitchens", "objects", "vrlog", "demonstrator", "batches", "world", "robots", "actions"]
