"""The grasp lab: a Franka Panda with the 16-DoF hand grasps complex-shaped objects from VR demonstrations.

Modules: ``hand`` (hand16.json as data), ``world`` (the PyBullet world), ``camera`` (depth to
points, crops, PLY/PNG), ``perception`` (three captures merged), ``operator`` (the simulated VR
operator's grasp table and motion), ``demos`` (demonstrations written as USemLog episodes),
``trial`` (a grasp trial against ``POST /api/grasps/plan``), ``triallog`` (a finished trial as a
robot episode).
"""
from __future__ import annotations

__all__ = ["hand", "world", "camera", "perception", "operator", "demos", "trial", "triallog"]
