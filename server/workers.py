"""``kb serve --workers N``: N service processes behind one port, over one data directory.

uvicorn starts the processes (its own pre-fork: the parent binds the socket, each worker
accepts on it) and calls :func:`worker_app` in each; the settings come from the environment
the ``serve`` command set (``KB_DATA_DIR``, ``KB_HOST``, ``KB_PORT`` and the rest of ``KB_*``).
Each process opens the same data directory read-mostly (memory, compiled facts, pose columns)
and has its own Prolog; what they share is described in :mod:`server.shared`. Every response
of a worker names its process in an ``X-KB-Worker`` header (its pid), so a client or a load
test can see how the requests were spread.
"""
from __future__ import annotations

import os
import sys
from typing import Any, Awaitable, Callable

from fastapi import FastAPI

__all__ = ["WorkerHeader", "worker_app"]

_Asgi = Callable[..., Awaitable[None]]


class WorkerHeader:
    """ASGI middleware: adds ``X-KB-Worker: <pid>`` to every HTTP response of the wrapped app."""

    def __init__(self, app: Any) -> None:
        self.app = app
        self.header = (b"x-kb-worker", str(os.getpid()).encode())

    async def __call__(self, scope: dict[str, Any], receive: _Asgi, send: _Asgi) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return

        async def send_named(message: dict[str, Any]) -> None:
            if message["type"] == "http.response.start":
                message = {**message, "headers": [*message.get("headers", []), self.header]}
            await send(message)

        await self.app(scope, receive, send_named)


def worker_app() -> FastAPI:
    """The application of one worker process, from the environment's settings."""
    from kb.settings import Settings
    from server.app import create_app

    app = create_app(Settings(**{}), announce=lambda msg: print(msg, file=sys.stderr))
    app.add_middleware(WorkerHeader)
    return app
