"""The one adapter to the shape-grasp learner's third-party libraries, imported on first use.

scikit-learn (K-means, the view classifier), scipy (k-d trees), trimesh (ICP),
movement-primitives (DMPs) and Pillow (PNG decoding): a missing one raises
:class:`~learners.errors.MissingDependency` naming the package to install.
"""
from __future__ import annotations

import importlib
from types import ModuleType

from learners.errors import MissingDependency

__all__ = ["need"]

_PACKAGES = {"sklearn": "scikit-learn", "scipy": "scipy", "trimesh": "trimesh",
             "movement_primitives": "movement-primitives", "PIL": "pillow", "threadpoolctl": "scikit-learn"}


def need(module: str, purpose: str) -> ModuleType:
    """The module ``module`` (dotted), or MissingDependency naming its package and ``purpose``."""
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        top = module.split(".", 1)[0]
        raise MissingDependency(_PACKAGES.get(top, top), purpose) from exc
