"""The service's routes, one router per resource: the query protocol, episodes, motion parameters, grasp plans,
and the documentation and console pages."""
from __future__ import annotations

from server.routers import docs, episodes, grasps, params, plots, query, scene

__all__ = ["docs", "episodes", "grasps", "params", "plots", "query", "scene"]
