"""Grasping complex-shaped objects from VR demonstrations stored in the memory.

Demonstrations read back from the memory (:mod:`.demos`: clouds in the object frame, grasp
poses, approaches, hand shapes through the hand model of :mod:`.hand`), class recognition
from the stored views (:mod:`.recognise`), cluster-pair registration (:mod:`.registration`),
DMP approach motions (:mod:`.motion`) and the planner that joins them (:mod:`.planner`).
See ``learners/README.md``.
"""
from __future__ import annotations

from learners.shape_grasp.demos import Demonstration, read_demonstrations
from learners.shape_grasp.hand import HAND_PATH, Hand, Joint, load_hand
from learners.shape_grasp.model_file import load_classifier, save_classifier
from learners.shape_grasp.motion import MOTIONS, dmp_positions, line_positions, trajectory
from learners.shape_grasp.planner import REGISTRATIONS, GraspPlan, GraspPlanner
from learners.shape_grasp.recognise import ViewClassifier, view_features, view_from_png
from learners.shape_grasp.registration import ClusteredCloud, Registration, cluster_cloud, match_rate, register

__all__ = [
    "HAND_PATH",
    "MOTIONS",
    "REGISTRATIONS",
    "ClusteredCloud",
    "Demonstration",
    "GraspPlan",
    "GraspPlanner",
    "Hand",
    "Joint",
    "Registration",
    "ViewClassifier",
    "cluster_cloud",
    "dmp_positions",
    "line_positions",
    "load_classifier",
    "load_hand",
    "match_rate",
    "read_demonstrations",
    "register",
    "save_classifier",
    "trajectory",
    "view_features",
    "view_from_png",
]
