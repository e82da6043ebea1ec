"""What the ``kb`` commands share: the consoles, the settings of the run, error exits, the memory.

Errors print ``Error: …`` on stderr and exit 1 (2 for usage errors).
"""
from __future__ import annotations

import sys
from typing import Any, List, NoReturn, Optional

import typer
from rich.console import Console

from kb.settings import Settings

__all__ = ["_State", "_check_names", "_engine", "_error_line", "_fail", "_memory", "_settings", "err", "out"]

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
