"""The service's routes, one router per resource: the query protocol, episodes, motion parameters,
and the documentation and console pages."""
from __future__ import annotations

from server.routers import docs, episodes, params, plots, query, scene

__all__ = ["docs", "episodes", "params", "plots", "query", "scene"]
