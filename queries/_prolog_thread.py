"""The process's one Prolog thread: pyswip started once, fed by a queue; the fact files' ``.qlf`` cache.

Every Prolog call of the process runs on this thread (pyswip is not thread-safe);
:class:`queries.engine.Engine` submits work to it and waits on a future.
"""
from __future__ import annotations

import atexit
import os
import queue
import re
import shutil
import subprocess
import threading
import time
from pathlib import Path
from typing import Any, Optional, Protocol

from kb.errors import PrologUnavailable, QueryError
from kb.memory import Memory
from queries import _hugepages, _plterm as pt
from queries._qthreads import Replies
from queries import snapshot
from queries.mirror import compile_facts, qlf_matches, triple_part

__all__ = ["PROLOG_DIR", "SWIPL_VERSION", "check_swipl", "compile_qlf", "qlf_is_fresh"]


class _Owner(Protocol):
    """What the thread reads of the engine whose facts it has loaded."""

    memory: Memory
    learned: Any

#: The SWI-Prolog version this project is tested with (major, minor).
SWIPL_VERSION = (9, 0)
PROLOG_DIR = Path(__file__).resolve().parent
#: Build the large fact predicates' just-in-time indexes while loading them (kb_fact_load:kb_load_fact_parts/3)
#: rather than in the first query that needs them.
INDEX_AT_OPEN = True
#: Seconds the process waits at exit for its query threads to end (kb_run:kb_stop_threads/2).
STOP_THREADS_S = 2.0
#: Collapse the Prolog heap into huge pages after a load, in a low-priority thread once the process is idle
#: (``_hugepages.py``).
HUGE_PAGES_AFTER_LOAD = True


def check_swipl() -> str:
    """Return the installed SWI-Prolog version; raise :class:`PrologUnavailable` if absent or wrong."""
    exe = shutil.which("swipl")
    if exe is None:
        raise PrologUnavailable(
            "SWI-Prolog is not installed: expected 'swipl' on PATH "
            "(apt-get install --no-install-recommends swi-prolog-nox, or run 'make setup')"
        )
    out = subprocess.run([exe, "--version"], capture_output=True, text=True, check=False).stdout
    m = re.search(r"version (\d+)\.(\d+)\.(\d+)", out)
    if not m or (int(m.group(1)), int(m.group(2))) != SWIPL_VERSION:
        raise PrologUnavailable(
            f"expected SWI-Prolog {SWIPL_VERSION[0]}.{SWIPL_VERSION[1]}.x, got {out.strip()!r}"
        )
    return ".".join(m.groups())


class _Stop:
    pass


class _PrologThread:
    """The process's one Prolog thread (pyswip holds one Prolog per process).

    Engines share it; the engine that last ran work owns the loaded facts,
    and a different engine reloads its own memory's facts before its work.
    """

    _instance: Optional["_PrologThread"] = None
    _lock = threading.Lock()

    @classmethod
    def get(cls, native: bool = True) -> "_PrologThread":
        """The process's Prolog thread, started on first use (``native``: C pose lookups if built)."""
        with cls._lock:
            if cls._instance is None:
                cls._instance = cls(native)
                atexit.register(cls._instance.stop)
            return cls._instance

    def stop(self) -> None:
        """End the worker thread (at interpreter exit)."""
        if self.thread.is_alive():
            self.queue.put(_Stop())
            self.thread.join(timeout=10)

    def __init__(self, native: bool = True) -> None:
        self.use_native = native
        self.queue: "queue.Queue[Any]" = queue.Queue()
        self.owner: Optional[_Owner] = None
        #: What the tabled caches were computed over (see Engine._sync).
        self.tables_key: Optional[tuple[Any, ...]] = None
        self.loaded: list[Path] = []
        #: The snapshot loaded for a prefix of ``loaded``, if any (queries/snapshot.py).
        self.snapshot: Optional[snapshot.Snapshot] = None
        self.prolog: Any = None
        self.thread = threading.Thread(target=self._run, name="prolog", daemon=True)
        self._ready = threading.Event()
        self._start_error: Optional[BaseException] = None
        check_swipl()
        os.environ.setdefault("SWI_HOME_DIR", "/usr/lib/swi-prolog")
        try:
            # Importing pyswip initialises Prolog in this thread; the worker attaches an engine of
            # its own, which it destroys on exit so that Prolog's own cleanup at exit is clean.
            import pyswip
        except ImportError as e:  # pragma: no cover - depends on the installation
            raise PrologUnavailable(f"pyswip is not importable ({e}): pip install pyswip") from None
        self._pyswip = pyswip
        self.thread.start()
        self._ready.wait()
        if self._start_error is not None:
            err, self._start_error = self._start_error, None
            _PrologThread._instance = None
            raise err

    def _run(self) -> None:
        pyswip = self._pyswip
        try:
            pyswip.Prolog._init_prolog_thread()  # attach this thread's engine before registering
            self.prolog = pyswip.Prolog()
            self._register_foreign(pyswip)
            for name in ("kb.pl", "plan.pl", "transform.pl", "params.pl", "designators.pl", "allen.pl", "clouds.pl",
                         "run.pl"):
                self.once(f"use_module(user:{pt.atom(str(PROLOG_DIR / name))})")
            # robcog's actor_pose/4 and bone_pose/5 would clash with kb's in user: import nothing.
            self.once(f"use_module(user:{pt.atom(str(PROLOG_DIR / 'robcog.pl'))}, [])")
        except BaseException as e:  # reported to the constructor's caller
            self._start_error = e
            self._ready.set()
            return
        self._ready.set()
        while True:
            item = self.queue.get()
            if isinstance(item, _Stop):
                self._stop_query_threads()
                pyswip.core._lib.PL_thread_destroy_engine()
                return
            fn, args, fut = item
            if not fut.set_running_or_notify_cancel():
                continue
            try:
                fut.set_result(fn(*args))
            except BaseException as e:
                fut.set_exception(e)

    def _stop_query_threads(self) -> None:
        """Stop the query threads before Prolog's cleanup at exit, which one still running can deadlock."""
        try:
            self.once(f"kb_run:kb_stop_threads({STOP_THREADS_S}, _)")
        except Exception:  # noqa: BLE001 - at exit: Prolog's cleanup stops what is left
            pass

    def once(self, goal: str) -> dict[str, Any]:
        """First solution of a trusted goal; QueryError if it fails."""
        results = list(self.prolog.query(goal, maxresult=1))
        if not results:
            raise QueryError(goal, "expected the goal to succeed, it failed")
        return results[0]

    def _memory(self) -> Memory:
        if self.owner is None:
            raise QueryError("", "no engine owns the Prolog thread")
        return self.owner.memory

    def _learned_handler(self) -> Any:
        owner = self.owner
        return None if owner is None else owner.learned

    def _shape_grasp_handler(self) -> Any:
        owner = self.owner
        return None if owner is None else getattr(owner, "shape_grasp", None)

    def _register_foreign(self, pyswip: Any) -> None:
        from queries._learned import LearnedForeign
        from queries._native import NATIVE_LIB, NativePoses

        from queries._clouds import CloudAnswers

        self.learned_foreign = LearnedForeign(pyswip.core._lib, self._learned_handler)
        clouds = CloudAnswers(self._memory)
        self.cloud_foreign = LearnedForeign(pyswip.core._lib, lambda: clouds, "kb_cloud_call")
        self.shape_foreign = LearnedForeign(pyswip.core._lib, self._shape_grasp_handler, "kb_shape_grasp_call")
        self.replies = Replies(pyswip.core._lib)

        tables = lambda tag: self._memory().poses(tag)  # noqa: E731
        if self.use_native and NATIVE_LIB.exists():
            self.native: Optional[NativePoses] = NativePoses(tables)
            self.foreign: Any = None
        else:
            from queries._foreign import PoseForeign

            self.native = None
            self.foreign = PoseForeign(pyswip.core._lib, tables)

    def forget_poses(self) -> None:
        """Drop cached pose tracks (facts are about to change, or another engine takes over)."""
        if self.native is not None:
            self.native.clear()
        else:
            self.foreign.clear()

    def load(self, wanted: list[Path], tags: list[str]) -> None:
        """Make exactly ``wanted`` the loaded fact files and ``tags`` the episodes with poses.

        ``wanted[0]`` is the TBox file (``Mirror.files`` puts it first). A fresh process loads it,
        then the snapshot that covers the longest prefix of the episode files after it, if there
        is one (queries/snapshot.py), then the files after that prefix: every predicate's clauses
        come in the order of the files alone. A load whose episode files no longer begin with the
        loaded snapshot's (a covered episode is gone or changed) unloads everything and loads the
        files alone, in their order.
        """
        self.forget_poses()
        if self.snapshot is not None and not snapshot.is_prefix(self.snapshot, wanted[1:]):
            covers = set(self.snapshot.covers)  # loaded with the snapshot, not file by file
            for f in [self.snapshot.source, *(f for f in self.loaded if f.name not in covers)]:
                self._unload(f)
            self.loaded, self.snapshot = [], None
        wanted_set = set(wanted)  # sets: at 900 episodes a list's `in` took 0.18 s a pass
        for f in self.loaded:
            if f not in wanted_set:
                self._unload(f)
        kept = {f for f in self.loaded if f in wanted_set}
        # The TBox changes with every episode's schema, so a snapshot covers episode files only.
        snap = snapshot.find(wanted[0].parent, wanted[1:]) if len(wanted) > 1 and not kept else None
        covered = set(snap.covers) if snap is not None else set()
        new = [f for f in wanted if f not in kept and f.name not in covered]
        compile_qlf([f for f in new if not qlf_is_fresh(f)])
        rest = [f.with_suffix(".qlf") for f in new]
        triples = [triple_part(f).with_suffix(".qlf") for f in new]
        if snap is not None:  # after the TBox file, the first of ``new``
            rest, triples = [rest[0], snap.parts[0], *rest[1:]], [triples[0], snap.parts[1], *triples[1:]]
        # In the files' order: the clauses' order is the order answers come in, which the
        # ranking's ties and the cursors that any process resumes rely on. The triples and the
        # rest load in two threads at once; no predicate gets clauses from both.
        opening = _open_in_background(self.native.tables, tags) if self.native is not None else None
        try:
            self.once(f"kb_fact_load:kb_load_fact_parts([{', '.join(pt.atom(str(f)) for f in rest)}], "
                      f"[{', '.join(pt.atom(str(f)) for f in triples)}], {'true' if INDEX_AT_OPEN else 'false'})")
        finally:
            if opening is not None:
                opening.join()
        self.loaded = list(wanted)
        if snap is not None:
            self.snapshot = snap
        if wanted:
            snapshot.collect(wanted[0].parent, wanted[1:])
        if self.native is not None:
            self.native.register(tags)
        if rest and HUGE_PAGES_AFTER_LOAD:
            _hugepages.collapse_in_background()

    def _unload(self, f: Path) -> None:
        """Unload fact file ``f``'s two parts (a snapshot's: its ``source``)."""
        # A .qlf loaded from a private copy is recorded under that copy's source name.
        self.once(f"forall((source_file(S), file_base_name(S, B), "
                  f"(B == {pt.atom(f.name)} ; sub_atom(B, 0, _, _, {pt.atom('.' + f.stem + '.')}))), "
                  f"unload_file(S))")


def _open_in_background(tables: Any, tags: list[str]) -> threading.Thread:
    """Open the episodes' pose columns in a thread while Prolog loads the facts (the load leaves the GIL free).

    Errors are left to the registration after the load, which opens the same tables again.
    """
    def run() -> None:
        for tag in tags:
            try:
                tables(tag)
            except Exception:  # noqa: BLE001 - raised again, where it belongs, by the registration
                return
    thread = threading.Thread(target=run, name="pose-open", daemon=True)
    thread.start()
    return thread


def qlf_is_fresh(source: Path) -> bool:
    """True if both parts of ``source``'s ``.qlf`` exist, are not older than it and have their recorded checksums."""
    mtime = source.stat().st_mtime
    for part in (source, triple_part(source)):
        qlf = part.with_suffix(".qlf")
        if not (qlf.exists() and qlf.stat().st_mtime >= mtime and qlf_matches(part)):
            return False
    return True


def compile_qlf(sources: list[Path]) -> None:
    """Compile fact files to ``.qlf`` in separate ``swipl`` processes (:func:`queries.mirror.compile_facts`)."""
    compile_facts(sources)
