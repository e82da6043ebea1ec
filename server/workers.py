"""``kb serve --workers N``: N service processes behind one port, over one data directory.

uvicorn starts the processes (its own pre-fork: the parent binds the socket, each worker
accepts on it) and calls :func:`worker_app` in each; the settings come from the environment
the ``serve`` command set (``KB_DATA_DIR``, ``KB_HOST``, ``KB_PORT`` and the rest of ``KB_*``).
Each process opens the same data directory read-mostly (memory, compiled facts, pose columns)
and has its own Prolog; what they share is described in :mod:`server.shared`.
"""
from __future__ import annotations

import sys

from fastapi import FastAPI

__all__ = ["worker_app"]


def worker_app() -> FastAPI:
    """The application of one worker process, from the environment's settings."""
    from kb.settings import Settings
    from server.app import create_app

    return create_app(Settings(**{}), announce=lambda msg: print(msg, file=sys.stderr))
