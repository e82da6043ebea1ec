"""The service edge: the HTTP service (:mod:`server.app`, composed from :mod:`server.routers`),
the browser console, the ``kb`` CLI and REPL."""
from __future__ import annotations

__all__: list[str] = []
