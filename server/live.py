"""The service in a background thread of this process (uvicorn on a free 127.0.0.1 port).

For ``kb experiment run`` (which starts its own service unless given ``--url``) and for
tests that need a real socket. :func:`serving` yields the base URL once the server accepts
connections and stops it afterwards.
"""
from __future__ import annotations

import socket
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

__all__ = ["free_port", "serving"]


def free_port(host: str = "127.0.0.1") -> int:
    """A TCP port nothing listens on now."""
    with socket.socket() as sock:
        sock.bind((host, 0))
        return int(sock.getsockname()[1])


@contextmanager
def serving(app: Any, *, port: int | None = None, host: str = "127.0.0.1", timeout: float = 120.0,
            name: str = "kb-service") -> Iterator[str]:
    """Serve ``app`` (an ASGI app) on ``host:port`` (a free port if None) in a daemon thread.

    Yields ``http://host:port``; raises RuntimeError if the server has not started after
    ``timeout`` seconds (or its thread ended).
    """
    import uvicorn

    port = free_port(host) if port is None else port
    server = uvicorn.Server(uvicorn.Config(app, host=host, port=port, log_level="warning"))
    thread = threading.Thread(target=server.run, name=name, daemon=True)
    thread.start()
    try:
        deadline = time.monotonic() + timeout
        while not server.started:
            if not thread.is_alive() or time.monotonic() > deadline:
                raise RuntimeError(f"expected the service to start on {host}:{port} within {timeout:g} s, it did not")
            time.sleep(0.05)
        yield f"http://{host}:{port}"
    finally:
        server.should_exit = True
        thread.join(timeout=30)
