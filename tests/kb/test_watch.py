"""The watcher of commits, on the embedded store: several processes (here two memories) on one data dir."""
from __future__ import annotations

import time

from kb.memory import Memory
from kb.settings import Settings
from kb.watch import Watcher
from kb.readers import discover, read_episode
from tests.conftest import ROBCOG_2016, ingest_paths


def test_a_commit_of_another_memory_is_seen(settings: Settings) -> None:
    writer, reader = Memory(settings), Memory(settings)
    seen: list[list[str]] = []

    def follow() -> None:
        reader.refresh()
        seen.append([i.id for i in reader.episodes()])

    w = Watcher(reader, follow, interval=60)  # polled by hand below, not by its thread
    w.start()
    try:
        assert not w.poll() and seen == []
        ingest_paths(writer, ROBCOG_2016)
        assert w.poll() and seen == [["u_0", "u_1"]]
        assert not w.poll()  # nothing new: on_change is not called again
        writer.delete("u_0")
        assert w.poll() and seen[-1] == ["u_1"] and w.changes == 2
    finally:
        w.stop()


def test_a_failing_callback_is_retried_and_reported(settings: Settings) -> None:
    writer, reader = Memory(settings), Memory(settings)
    calls: list[int] = []
    errors: list[str] = []

    def flaky() -> None:
        calls.append(1)
        if len(calls) == 1:
            raise OSError("disk away")

    w = Watcher(reader, flaky, interval=0.01, on_error=errors.append)
    w.start()
    writer.ingest(read_episode(discover([ROBCOG_2016])[0]))  # one commit
    deadline = time.monotonic() + 10
    while w.changes < 1 and time.monotonic() < deadline:
        time.sleep(0.01)
    w.stop()
    assert errors[:1] == ["watching the memory failed: disk away"]
    assert len(calls) == 2 and w.changes == 1  # the second poll saw the same change and acted on it
