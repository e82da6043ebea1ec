"""Models that specialise the robot's answers from its own experience.

Faces and the object's horizontal frame (:mod:`learners.faces`), training records
(:mod:`learners.records`), taxonomy path similarity (:mod:`learners.taxonomy`), the
grasp-orientation model (:mod:`learners.grasp_model`), the base-location success model
(:mod:`learners.base_model`) and their JSON store (:mod:`learners.store`). Only training needs
scikit-learn; see ``README.md`` in this folder.
"""
from __future__ import annotations

from learners.base_model import BaseLocationModel, SuccessClassifier, ring_grid
from learners.errors import (
    InvalidModel,
    InvalidRecord,
    MissingDependency,
    NoModel,
    UnrelatedType,
)
from learners.faces import (
    FACE_NORMALS,
    FACES,
    canonical_face,
    face_of_vector,
    map_xy_from_object,
    object_heading,
    object_xy_from_map,
    robot_facing_face,
    supporting_face,
)
from learners.features import (
    KeyCounts,
    LoggedAttempt,
    attempts_to_rows,
    counts_by_key,
    extract_attempts,
    extract_logged_attempts,
)
from learners.grasp_model import GraspModel
from learners.records import Attempt, ComboKey, unique_records
from learners.store import ModelInfo, ModelStore
from learners.taxonomy import (
    Taxonomy,
    default_taxonomy,
    path_length,
    similarity,
    similarity_weights,
)

__all__ = [
    "FACES",
    "FACE_NORMALS",
    "Attempt",
    "BaseLocationModel",
    "ComboKey",
    "GraspModel",
    "InvalidModel",
    "InvalidRecord",
    "KeyCounts",
    "LoggedAttempt",
    "MissingDependency",
    "ModelInfo",
    "ModelStore",
    "NoModel",
    "SuccessClassifier",
    "Taxonomy",
    "UnrelatedType",
    "attempts_to_rows",
    "canonical_face",
    "counts_by_key",
    "default_taxonomy",
    "extract_attempts",
    "extract_logged_attempts",
    "face_of_vector",
    "map_xy_from_object",
    "object_heading",
    "object_xy_from_map",
    "path_length",
    "ring_grid",
    "robot_facing_face",
    "similarity",
    "similarity_weights",
    "supporting_face",
    "unique_records",
]
