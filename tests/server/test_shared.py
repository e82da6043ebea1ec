"""The state the service's processes share (server/shared.py): rows of live processes, fair share, cursors,
a full table."""
from __future__ import annotations

import fcntl
import math
import subprocess
import sys
import threading
from pathlib import Path

import pytest

from queries._fairshare import FairShare
from server import shared
from server.shared import SharedTable, SharedUse, key_of, make_cursor, read_cursor

ROOT = Path(__file__).resolve().parents[2]

CHILD = """
import sys
import threading
sys.path.insert(0, {root!r})
from queries._fairshare import FairShare
from server.shared import SharedTable, SharedUse, key_of
t = SharedTable(__import__("pathlib").Path({path!r}))
t.set(key_of("open", "c"), 2.0)
assert t.take(key_of("run", "c"), 1)
FairShare(0.25, clock=lambda: 100.0, store=SharedUse(t)).charge("X", 1.0)
print("ready", flush=True)
sys.stdin.readline()
"""


def _child(path: Path) -> subprocess.Popen:
    p = subprocess.Popen([sys.executable, "-c", CHILD.format(root=str(ROOT), path=str(path))],
                         stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    assert p.stdout is not None and p.stdout.readline().strip() == "ready"
    return p


def test_another_process_rows_count_while_it_lives(tmp_path: Path) -> None:
    path = tmp_path / "run" / "limits.bin"
    child = _child(path)
    try:
        t = SharedTable(path)
        t.set(key_of("open", "c"), 1.0)
        assert t.total(key_of("open", "c")) == 3.0  # 2 there, 1 here
        assert not t.take(key_of("run", "c"), 1)  # the child holds the client's one turn
        assert t.take(key_of("run", "c"), 2)
        t.give(key_of("run", "c"))
        fair = FairShare(0.25, clock=lambda: 100.0, store=SharedUse(t))
        assert math.isclose(fair.rate("X"), 1.0 * math.log(2) / 2.0, rel_tol=1e-9)  # 1 CPU s, no time passed
        assert fair.heavy("X") and not fair.heavy("Y")
        t.close()
    finally:
        assert child.stdin is not None
        child.communicate("\n", timeout=10)  # closes its pipes
    fresh = SharedTable(path)  # its first locked change clears the rows of the process that is gone
    fresh.set(key_of("open", "d"), 1.0)
    assert fresh.total(key_of("open", "c")) == 0.0
    assert fresh.take(key_of("run", "c"), 1)
    assert fresh.entries(key_of("cpu", "X")) == []
    fresh.close()


def test_rows_of_a_killed_process_do_not_count_for_a_process_that_only_reads(tmp_path: Path) -> None:
    path = tmp_path / "run" / "limits.bin"
    child = _child(path)
    child.kill()  # no close(): its rows stay in the file
    child.communicate(timeout=10)
    reader = SharedTable(path)
    assert reader.total(key_of("open", "c")) == 0.0  # a reader clears them before its first total
    assert reader.entries(key_of("cpu", "X")) == []
    reader.close()


def test_a_process_row_set_to_zero_is_freed(tmp_path: Path) -> None:
    t = SharedTable(tmp_path / "limits.bin")
    t.set(key_of("ticket", "c", "t1"), 12345.0)
    assert t.entries(key_of("ticket", "c", "t1")) == [(t.pid, 12345.0, 0.0)]
    t.set(key_of("ticket", "c", "t1"), 0.0)
    assert t.entries(key_of("ticket", "c", "t1")) == []
    t.close()


def test_cursors_are_signed() -> None:
    c = make_cursor("secret", 7 << 30, "member(X, [1,2])", "client:a", 1)
    assert read_cursor("secret", c) == {"id": 7 << 30, "q": "member(X, [1,2])", "c": "client:a", "n": 1}
    assert read_cursor("other secret", c) is None
    body, _, sig = c.partition(".")
    assert read_cursor("secret", body[:-2] + "xx." + sig) is None
    assert read_cursor("secret", "no cursor") is None


def test_a_freed_row_is_taken_again_and_every_row_in_use_is_counted(tmp_path: Path) -> None:
    t = SharedTable(tmp_path / "limits.bin")
    a, b, c, d = (key_of("open", x) for x in "abcd")
    for k in (a, b, c):
        t.set(k, 1.0)
    t.set(b, 0.0)  # frees the second row
    t.set(d, 5.0)  # takes it again: the rows in use stay the first three
    assert int(t._hw[0]) == 3
    assert [t.total(k) for k in (a, b, c, d)] == [1.0, 0.0, 1.0, 5.0]
    other = SharedTable(tmp_path / "limits.bin")  # a second handle sees the same rows
    assert other.entries(d) == [(t.pid, 5.0, 0.0)]
    t.close()
    assert other.total(a) == 0.0
    other.close()


def test_a_full_table_takes_the_least_recently_charged_cpu_row_again(tmp_path: Path) -> None:
    t = SharedTable(tmp_path / "limits.bin")
    use = SharedUse(t)
    t.set(key_of("open", "keeper"), 2.0)  # a count: never taken
    for i in range(shared._ROWS - 1):  # every other row: one client's CPU each, charged at time 100 + i
        use.charge(f"c{i}", 0.5, 100.0 + i, 0.0)
    assert int(t._hw[0]) == shared._ROWS
    use.charge("newcomer", 0.25, 1e6, 0.0)  # no free row: c0's (charged first) is taken
    assert use.used("newcomer", 1e6, 0.0) == 0.25
    assert use.used("c0", 1e6, 0.0) == 0.0
    assert use.used("c1", 1e6, 0.0) == 0.5 and use.used(f"c{shared._ROWS - 2}", 1e6, 0.0) == 0.5
    assert t.total(key_of("open", "keeper")) == 2.0
    use.charge("c0", 0.5, 1e6 + 1, 0.0)  # c0 again: c1's row now
    assert use.used("c0", 1e6 + 1, 0.0) == 0.5 and use.used("c1", 1e6 + 1, 0.0) == 0.0
    t.close()


def test_a_table_full_of_counts_names_what_it_expected(tmp_path: Path) -> None:
    t = SharedTable(tmp_path / "limits.bin")
    for i in range(shared._ROWS):
        t.set(key_of("open", f"c{i}"), 1.0)
    with pytest.raises(MemoryError, match=r"expected a free row in .*limits.bin \(8192 rows\), all are counts in use"):
        t.set(key_of("open", "one more"), 1.0)
    t.close()


def test_the_lock_excludes_another_thread_of_the_process(tmp_path: Path) -> None:
    """``flock`` lets every thread of the process in at once (they share the open file); the table's
    lock must not: a second thread's ``take`` waits until the first thread leaves."""
    t = SharedTable(tmp_path / "limits.bin")
    key = key_of("run", "c")
    inside, leave, taken = threading.Event(), threading.Event(), threading.Event()

    def hold() -> None:
        with t._locked():
            inside.set()
            leave.wait()

    holder = threading.Thread(target=hold, daemon=True)
    holder.start()
    assert inside.wait(10)
    other = threading.Thread(target=lambda: (t.take(key, 1), taken.set()), daemon=True)
    other.start()
    try:
        assert not taken.wait(0.3)      # the first thread still holds the table
    finally:
        leave.set()
    holder.join()
    other.join()
    assert taken.is_set() and t.total(key) == 1.0
    t.close()


def test_a_nested_entry_leaves_the_file_unlocked(tmp_path: Path) -> None:
    """``take`` enters the lock twice (its total sweeps dead processes' rows once a second); only the
    outermost exit unlocks the file, and it does: another open file of it can be locked afterwards."""
    path = tmp_path / "limits.bin"
    t = SharedTable(path)
    t._swept = 0.0                      # the sweep is due: ``total`` enters the lock again inside ``take``
    assert t.take(key_of("run", "c"), 2)
    with open(path, "rb") as f:
        fcntl.flock(f.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)   # raises BlockingIOError while held
        fcntl.flock(f.fileno(), fcntl.LOCK_UN)
    t.close()
