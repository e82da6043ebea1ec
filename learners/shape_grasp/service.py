"""The shape-grasp learner as the service uses it: one planner, its lock, the Prolog handler.

:class:`ShapeGraspAnswers` is what the server sets as ``Engine.shape_grasp`` (the handler of
``shape_grasp_plan/3`` in queries/clouds.pl, called on the Prolog thread) and what
``POST /api/grasps/plan`` plans with (called from a worker thread). A lock serialises the two:
the planner re-reads the demonstrations when the memory changed, which must not interleave.
The service starts :meth:`ShapeGraspAnswers.warm_up` (the demonstrations read and the classifier
trained in the background), so the first plan does not pay for it; a plan that comes earlier waits.
"""
from __future__ import annotations

import threading
from pathlib import Path
from typing import Any, Optional, Sequence

import numpy as np

from kb.memory import Memory
from learners.shape_grasp.planner import GraspPlan, GraspPlanner

__all__ = ["ShapeGraspAnswers"]


class ShapeGraspAnswers:
    """Plans over ``memory``'s demonstrations; the view classifier is stored under ``models``."""

    def __init__(self, memory: Memory, models: Optional[Path] = None) -> None:
        self.memory, self.models = memory, models
        self._lock = threading.Lock()
        self._planner: Optional[GraspPlanner] = None
        self._warming: Optional[threading.Thread] = None

    def warm_up(self) -> threading.Thread:
        """Read the demonstrations and train the classifier in a background thread (started, returned)."""
        def work() -> None:
            with self._lock:
                try:
                    self.planner().refresh()
                except Exception:  # a broken demonstration shows at the first plan, with its message
                    pass

        t = threading.Thread(target=work, name="shape-grasp-warm-up", daemon=True)
        t.start()
        self._warming = t
        return t

    def wait_ready(self, timeout: Optional[float] = None) -> bool:
        """Wait for the warm-up (if one runs) at most ``timeout`` seconds; True once it is over."""
        if self._warming is not None:
            self._warming.join(timeout)
            return not self._warming.is_alive()
        return True

    def planner(self) -> GraspPlanner:
        """The planner (built on first use)."""
        if self._planner is None:
            self._planner = GraspPlanner(self.memory, models=self.models)
        return self._planner

    def plan(self, points: np.ndarray, start: Sequence[float], images: Sequence[bytes] = (), cls: Optional[str] = None,
             clusters: int = 8, registration: str = "clusters", motion: str = "dmp", steps: int = 100,
             upright: bool = False, experience: bool = True) -> GraspPlan:
        """A plan for a segmented cloud (see :meth:`GraspPlanner.plan`)."""
        with self._lock:
            return self.planner().plan(points, start, images, cls, clusters, registration, motion, steps,
                                       upright=upright, experience=experience)

    def __call__(self, request: dict[str, Any]) -> dict[str, Any]:
        """The answer of ``shape_grasp_plan/3``: ``{"tag", "object"}`` -> the plan (its timings left out)."""
        with self._lock:
            plan = self.planner().plan_stored(str(request["tag"]), str(request["object"]))
        answer = plan.as_json()
        del answer["timings"]
        return answer
