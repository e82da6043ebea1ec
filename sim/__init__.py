"""The simulated worlds, three products that reach the memory over HTTP only (and use :mod:`kb.pose`).

* :mod:`sim.vr` — the VR demonstrator: kitchens, objects, the simulated person, legacy log writers, batches;
* :mod:`sim.robot` — the robot: PyBullet world, bodies, primitive actions, executive, robot episode logs;
* :mod:`sim.experiments` — the experiments: table setting and specialisation, over one worker-pool runner.

Imports run one way: ``experiments`` -> ``robot`` -> ``vr`` (-> ``_common``). Importing ``sim``
imports none of them, so pybullet loads only when needed.
"""
__all__: list[str] = ["vr", "robot", "experiments"]
