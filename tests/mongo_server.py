"""A MongoDB wire-protocol server for the tests: ``nx-27017`` (from the package index) in a process of its own.

It speaks the protocol pymongo talks (insert, find, sort, limit, update, delete, distinct,
unique ``_id``s) but ignores secondary indexes, so no timing is measured against it, and it
keeps one set of collections whatever the database name.
"""
from __future__ import annotations

import socket
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import Any, Callable

__all__ = ["NxServer", "hold_pose_writes", "stop_process", "wait_for"]


def hold_pose_writes(memory: Any) -> tuple[threading.Event, threading.Event]:
    """Make ``memory``'s next pose write wait mid-ingest: ``inside`` is set when it waits, ``release`` lets it go on.

    The ingest then holds the episode's lock, as a slow writer in another process would.
    """
    inside, release = threading.Event(), threading.Event()
    real = memory.pose_store.write

    def held(*args: Any, **kwargs: Any) -> Any:
        inside.set()
        release.wait(60)
        return real(*args, **kwargs)

    memory.pose_store.write = held
    return inside, release


def wait_for(probe: Callable[[], bool], proc: "subprocess.Popen[bytes]", what: str, timeout: float) -> None:
    """Return once ``probe()`` holds (exceptions count as not yet); fail if ``proc`` exits or ``timeout`` passes."""
    deadline = time.monotonic() + timeout
    while True:
        try:
            if probe():
                return
        except Exception:  # not answering yet: any client error means the same
            pass
        if proc.poll() is not None:
            raise RuntimeError(f"expected {what} to start, it exited with {proc.returncode}")
        if time.monotonic() > deadline:
            raise RuntimeError(f"expected {what} to answer within {timeout} s, it did not")
        time.sleep(0.2)


class NxServer:
    """``nx-27017`` on a free port of 127.0.0.1 with its files under ``workdir``; ``uri`` once started."""

    def __init__(self, workdir: Path) -> None:
        self.workdir = workdir
        with socket.socket() as s:
            s.bind(("127.0.0.1", 0))
            self.port = s.getsockname()[1]
        self.uri = f"mongodb://127.0.0.1:{self.port}"
        exe = Path(sys.executable).with_name("nx-27017")
        workdir.mkdir(parents=True, exist_ok=True)
        self.proc = subprocess.Popen(
            [str(exe), "--host", "127.0.0.1", "-p", str(self.port), "--db", str(workdir / "nx.db"),
             "--log-file", str(workdir / "nx.log"), "--pid-file", str(workdir / "nx.pid")],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)

    def wait(self, timeout: float = 60.0) -> "NxServer":
        """Return once the server answers a ping (it takes a few seconds on a loaded machine)."""
        import pymongo

        client: pymongo.MongoClient = pymongo.MongoClient(self.uri, serverSelectionTimeoutMS=2000)
        try:
            wait_for(lambda: bool(client.admin.command("ping")), self.proc, "nx-27017", timeout)
        finally:
            client.close()
        return self

    def stop(self) -> None:
        """End the server process."""
        stop_process(self.proc)


def stop_process(proc: "subprocess.Popen[bytes]", timeout: float = 20.0) -> None:
    """Terminate ``proc`` and wait; kill it if it is still there after ``timeout`` s."""
    proc.terminate()
    try:
        proc.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()
