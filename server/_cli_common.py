"""What the ``kb`` commands share: the consoles, the settings of the run, error exits, the memory,
a local service for the experiments.

Errors print ``Error: …`` on stderr and exit 1 (2 for usage errors).
"""
from __future__ import annotations

import contextlib
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any, List, NoReturn, Optional

import typer
from rich.console import Console

from kb.settings import Settings

__all__ = ["_State", "_check_names", "_engine", "_error_line", "_fail", "_local_service", "_memory", "_settings",
           "_stored_token", "err", "out"]

out = Console(width=None if sys.stdout.isatty() else 200)
err = Console(stderr=True)


def _error_line(message: str) -> None:
    sys.stderr.write(f"Error: {message}\n")
    sys.stderr.flush()


class _State:
    settings: Optional[Settings] = None


def _settings() -> Settings:
    assert _State.settings is not None
    return _State.settings


def _fail(message: str, code: int = 1) -> NoReturn:
    _error_line(message)
    raise typer.Exit(code)


def _memory() -> Any:
    from kb.memory import Memory
    from learners.store import use_mongo

    use_mongo(_settings())  # with KB_MONGO_URI the learned models live in the database too
    return Memory(_settings())


def _engine(memory: Any) -> Any:
    from learners.answer import LearnedAnswers
    from queries.engine import Engine

    engine = Engine(memory)
    engine.learned = LearnedAnswers(_settings().models_path)
    return engine


def _check_names(what: str, given: List[str], known: Any) -> None:
    """Exit with a usage error naming the unknown ones among ``given``."""
    unknown = [n for n in given if n not in known]
    if unknown:
        _fail(f"expected {what} among {', '.join(known)}, got {', '.join(unknown)}", 2)


@contextlib.contextmanager
def _local_service(settings: Settings) -> Iterator[tuple[str, str]]:
    """The service over the memory in ``settings.data_dir`` on a free 127.0.0.1 port, in a
    background thread; yields its URL and API token and shuts it down afterwards."""
    import httpx

    from server.app import create_app
    from server.auth import load_or_create_token
    from server.live import free_port, serving

    port = free_port()
    settings = settings.model_copy(update={"host": "127.0.0.1", "port": port})
    token, created = load_or_create_token(Path(settings.data_dir), settings.api_token)
    if created:
        err.print(f"Generated API token (stored in {Path(settings.data_dir) / 'api_token'}): {token}",
                  markup=False, highlight=False)
    app = create_app(settings, announce=lambda msg: err.print(msg, markup=False))
    try:
        with serving(app, port=port, name="kb-experiment-service") as url:
            health = httpx.get(f"{url}/api/health", timeout=30)
            if health.status_code != 200:
                _fail(f"expected {url}/api/health to answer 200, got {health.status_code}: {health.text[:200]}")
            yield url, token
    except RuntimeError as e:
        _fail(f"{e} (the memory in {settings.data_dir})")


def _stored_token(settings: Settings) -> str | None:
    """The configured API token or the one stored in the data dir (none is created)."""
    from server.auth import TOKEN_FILE

    path = Path(settings.data_dir) / TOKEN_FILE
    return settings.api_token or (path.read_text().strip() if path.exists() else None)
