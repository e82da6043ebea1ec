"""Keeping a process in step with commits that other processes make to the same memory.

A :class:`Watcher` polls :meth:`kb.memory.Memory.change_token` — the catalog file's stamp on
the embedded store (several processes on one data dir), the commit counter ``seq`` on MongoDB —
every ``interval`` seconds in a daemon thread, and calls ``on_change()`` when it differs from
the last one seen (the service passes :meth:`queries.engine.Engine.sync`, which re-reads the
catalog and loads or unloads the episodes' fact files). One read per interval; nothing when
nothing changed.
"""
from __future__ import annotations

import threading
from typing import Any, Callable, Optional

__all__ = ["Watcher"]


class Watcher:
    """Calls ``on_change()`` within about ``interval`` seconds of any process's commit.

    Parameters
    ----------
    memory : anything with ``change_token()`` (a :class:`kb.memory.Memory`)
    on_change : called on the watcher's thread after a change was seen
    interval : seconds between two polls
    on_error : receives the message of a failed poll or ``on_change`` (the watcher goes on)
    """

    def __init__(self, memory: Any, on_change: Callable[[], Any], interval: float = 1.0,
                 on_error: Optional[Callable[[str], Any]] = None) -> None:
        self.memory = memory
        self.on_change = on_change
        self.interval = float(interval)
        self.on_error = on_error
        #: Changes acted on so far.
        self.changes = 0
        self._stop = threading.Event()
        self._thread: Optional[threading.Thread] = None
        self._last: Any = None

    def start(self) -> "Watcher":
        """Start polling (the current state counts as seen)."""
        self._last = self.memory.change_token()
        self._thread = threading.Thread(target=self._run, name="kb-watcher", daemon=True)
        self._thread.start()
        return self

    def poll(self) -> bool:
        """One check; True if a change was seen and ``on_change`` ran."""
        token = self.memory.change_token()
        if token == self._last:
            return False
        self.on_change()
        self._last = token
        self.changes += 1
        return True

    def _run(self) -> None:
        while not self._stop.wait(self.interval):
            try:
                self.poll()
            except Exception as e:  # a database hiccup must not end the watcher; the next poll retries
                if self.on_error is not None:
                    self.on_error(f"watching the memory failed: {e}")

    def stop(self) -> None:
        """Stop polling and wait for the thread to end."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=max(5.0, 2 * self.interval))
            self._thread = None
