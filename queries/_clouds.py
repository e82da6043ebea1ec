"""The stored point clouds for Prolog: the handler of the foreign predicate ``kb_cloud_call/2``.

``user:kb_cloud_call(+Request, -Answer)`` (registered by :mod:`queries._prolog_thread` through
:class:`queries._learned.LearnedForeign`) passes a JSON request to :class:`CloudAnswers`:

* ``{"op": "list"}`` → ``[{"tag", "object", "n", "centroid", "min", "max"}, ...]``: every stored
  cloud of the memory (``object`` the individual's IRI as the episode's graph names it);
* ``{"op": "points", "tag": T, "object": Local}`` → the cloud's points as one flat list
  ``[x0, y0, z0, x1, ...]`` (metres, map frame at t = 0).

The summaries are computed once per stored episode version.
"""
from __future__ import annotations

from typing import Any, Callable

import numpy as np
import rdflib

from kb.memory import Memory

__all__ = ["CloudAnswers"]


def _iri_of(graph: rdflib.Graph, local: str) -> str:
    for s in graph.subjects(rdflib.RDF.type, None):
        text = str(s)
        if text.rsplit("#", 1)[-1] == local:
            return text
    return local


class CloudAnswers:
    """Answers cloud requests over the memory ``memory()`` gives (the owning engine's)."""

    def __init__(self, memory: Callable[[], Memory]) -> None:
        self.memory = memory
        self._summaries: dict[tuple[str, str], list[dict[str, Any]]] = {}

    def _summary(self, mem: Memory, tag: str) -> list[dict[str, Any]]:
        info = mem.info(tag)
        key = (info.id, info.version)
        if key not in self._summaries:
            out = []
            clouds = mem.point_clouds(tag)
            graph = mem.graph(tag) if clouds else None
            for name, pts in sorted(clouds.items()):
                p = np.asarray(pts, dtype=float)
                assert graph is not None
                out.append({"tag": info.id, "object": _iri_of(graph, name), "n": int(len(p)),
                            "centroid": p.mean(axis=0).tolist() if len(p) else [0.0, 0.0, 0.0],
                            "min": p.min(axis=0).tolist() if len(p) else [0.0, 0.0, 0.0],
                            "max": p.max(axis=0).tolist() if len(p) else [0.0, 0.0, 0.0]})
            self._summaries[key] = out
        return self._summaries[key]

    def __call__(self, request: dict[str, Any]) -> Any:
        mem = self.memory()
        op = request.get("op")
        if op == "list":
            return [s for info in mem.episodes() for s in self._summary(mem, info.id)]
        if op == "points":
            pts = mem.point_cloud(str(request["tag"]), str(request["object"]))
            return [float(v) for v in np.asarray(pts, dtype=float).ravel()]
        raise ValueError(f"expected op 'list' or 'points', got {op!r}")
