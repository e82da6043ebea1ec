"""Errors raised by the knowledge base; every one derives from :class:`KBError`.

Each subclass also inherits the matching builtin so callers may catch either.
Messages are one sentence: what was expected, what came, the value, and for
log files the file and position.
"""
from __future__ import annotations

__all__ = [
    "KBError",
    "InvalidLog",
    "EpisodeNotFound",
    "QueryError",
    "QueryRejected",
    "QueryLimitExceeded",
    "QueryCancelled",
    "AmbiguousName",
    "UnknownName",
    "PrologUnavailable",
    "StoreError",
    "CorruptStore",
    "EpisodeBusy",
]


class KBError(Exception):
    """Base class of all errors of episodic-kb."""


class InvalidLog(KBError, ValueError):
    """A log file is malformed; carries the file and the position in it.

    Attributes
    ----------
    path : str
        The offending file.
    position : str
        Human-readable position ("line 3, column 7", "byte 1024", "element <rdf:Description>").
    """

    def __init__(self, path: str, position: str, message: str) -> None:
        self.path = str(path)
        self.position = position
        # One line, whatever a parser's message held: the CLI prints it as one.
        self.detail = message = message.replace("\r", " ").replace("\n", " ")
        super().__init__(f"{self.path}: {position}: {message}" if position else f"{self.path}: {message}")


class EpisodeNotFound(KBError, LookupError):
    """No episode with the given id or IRI is stored."""

    def __init__(self, episode: str) -> None:
        self.episode = episode
        super().__init__(f"no episode {episode!r} is stored")


class QueryError(KBError, ValueError):
    """A Prolog goal failed with a syntax or runtime error; carries the goal."""

    def __init__(self, goal: str, message: str, kind: str = "query_error") -> None:
        self.goal = goal
        self.detail = message
        self.kind = kind
        super().__init__(f"{message} (in goal {goal!r})")


class QueryRejected(QueryError):
    """A goal was rejected by the sandbox before running."""


class QueryLimitExceeded(QueryError):
    """A goal exceeded its time or inference limit and was stopped."""

    def __init__(self, goal: str, limit: str, message: str) -> None:
        self.limit = limit
        super().__init__(goal, message, limit)


class QueryCancelled(QueryError):
    """A running goal was stopped on request (``Engine.cancel``, ``DELETE /api/query/{id}``)."""

    def __init__(self, goal: str, qid: int) -> None:
        self.qid = qid
        super().__init__(goal, f"expected query {qid!r} to run to its answer, it was cancelled", "cancelled")


class AmbiguousName(KBError, LookupError):
    """A bare name matches more than one IRI."""

    def __init__(self, name: str, candidates: list[str]) -> None:
        self.name = name
        self.candidates = list(candidates)
        super().__init__(f"name {name!r} is ambiguous: candidates {self.candidates!r}")


class UnknownName(KBError, LookupError):
    """A name resolves to no known IRI."""

    def __init__(self, name: str) -> None:
        self.name = name
        super().__init__(f"name {name!r} matches no known class, property or individual")


class PrologUnavailable(KBError, RuntimeError):
    """SWI-Prolog or pyswip is missing or has the wrong version."""


class StoreError(KBError, RuntimeError):
    """The on-disk or MongoDB store is inconsistent or unreachable."""


class CorruptStore(StoreError):
    """A file of the data dir is torn or tampered with; carries the file and what is wrong.

    Attributes
    ----------
    path : str
        The offending file.
    detail : str
        What was expected and what was found.
    """

    def __init__(self, path: str, detail: str) -> None:
        self.path = str(path)
        self.detail = detail
        super().__init__(f"{self.path}: {detail}")


class EpisodeBusy(StoreError):
    """Another ingest or delete of the same episode is under way (in this or another process).

    Attributes
    ----------
    episode : str
        The episode id.
    """

    def __init__(self, episode: str) -> None:
        self.episode = episode
        super().__init__(f"expected no other write of episode {episode!r} under way, got one; retry when it ends")
