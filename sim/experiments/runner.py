"""The experiments' one worker-pool runner: tasks run against the service, in this process or in workers.

Each task is a tuple of arguments for a module-level function ``run_one(*task, client)``
that returns one result. With ``jobs == 1`` (or one task, or ``in_process``) the tasks run
here with one HTTP client; otherwise in ``jobs`` spawned worker processes, each with its own
client (and its own PyBullet worlds, cached by :mod:`sim.robot.executive`). Results come
back in completion order: callers sort them. A failed task or Ctrl-C cancels the tasks not
started yet and re-raises.
"""
from __future__ import annotations

import multiprocessing
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import Any, TypeVar

import httpx

__all__ = ["HTTP_TIMEOUT", "client", "run_tasks"]

#: Seconds an HTTP request of a run may take.
HTTP_TIMEOUT = 120.0

T = TypeVar("T")

# Per worker process: the HTTP client.
_WORKER: dict[str, Any] = {}


def client(base_url: str, token: str | None) -> httpx.Client:
    """An HTTP client of the service at ``base_url``, with the bearer ``token`` if given."""
    headers = {"Authorization": f"Bearer {token}"} if token else {}
    return httpx.Client(base_url=base_url, timeout=HTTP_TIMEOUT, headers=headers)


def _worker_init(base_url: str, token: str | None) -> None:
    _WORKER["client"] = client(base_url, token)


def _in_worker(run_one: Callable[..., T], task: tuple[Any, ...]) -> T:
    return run_one(*task, _WORKER["client"])


def run_tasks(run_one: Callable[..., T], tasks: Sequence[tuple[Any, ...]], base_url: str, *, token: str | None = None,
              jobs: int = 2, in_process: bool = False,
              progress: Callable[[int, int], None] | None = None) -> list[T]:
    """``run_one(*task, client)`` for every task; the results in completion order.

    ``progress(done, total)`` is called after each task. ValueError for ``jobs < 1``.
    """
    if jobs < 1:
        raise ValueError(f"expected jobs >= 1, got {jobs!r}")
    out: list[T] = []
    total = len(tasks)
    if jobs == 1 or total <= 1 or in_process:
        with client(base_url, token) as c:
            for task in tasks:
                out.append(run_one(*task, c))
                if progress:
                    progress(len(out), total)
        return out
    ctx = multiprocessing.get_context("spawn")  # no fork: the caller may run Prolog threads, PyBullet
    with ProcessPoolExecutor(max_workers=min(jobs, total), mp_context=ctx, initializer=_worker_init,
                             initargs=(base_url, token)) as pool:
        futures = [pool.submit(_in_worker, run_one, task) for task in tasks]
        try:
            for fut in as_completed(futures):
                out.append(fut.result())
                if progress:
                    progress(len(out), total)
        except BaseException:  # a failed run or Ctrl-C: do not wait for the runs not started
            for fut in futures:
                fut.cancel()
            raise
    return out
