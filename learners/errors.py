"""Errors of the learned models; each derives from :class:`kb.errors.KBError`.

Like the rest of episodic-kb, every error also inherits the matching builtin, so callers
may catch either, and carries the data it names.
"""
from __future__ import annotations

from kb.errors import KBError

__all__ = ["InvalidModel", "InvalidRecord", "MissingDependency", "NoModel", "UnrelatedType"]


class NoModel(KBError, LookupError):
    """No learned model answers a question; the caller falls back to the heuristics.

    Attributes
    ----------
    kind : str
        The model kind asked (``"grasp"``, ``"base-location"``).
    key : str
        What was asked, e.g. ``"spoon/top/front/bottom/left"``.
    reason : str
        Why nothing answers, one clause.
    """

    def __init__(self, kind: str, key: str, reason: str) -> None:
        self.kind = kind
        self.key = key
        self.reason = reason
        super().__init__(f"no {kind} model for {key!r}: {reason}")


class UnrelatedType(KBError, LookupError):
    """An object class shares no superclass with any of the classes it is compared with."""

    def __init__(self, target: str, seen: list[str]) -> None:
        self.target = target
        self.seen = list(seen)
        super().__init__(
            f"expected a class sharing a superclass with one of {self.seen!r}, got {target!r}"
        )


class InvalidRecord(KBError, ValueError):
    """A training record or a query argument has a value outside its domain.

    Attributes
    ----------
    field : str
        The offending field (``"rff"``, ``"x"``).
    value : object
        The value that came.
    """

    def __init__(self, field: str, expected: str, value: object) -> None:
        self.field = field
        self.value = value
        super().__init__(f"expected {field} to be {expected}, got {value!r}")


class InvalidModel(KBError, ValueError):
    """A stored model file is malformed; carries the file.

    Attributes
    ----------
    path : str
        The offending file.
    """

    def __init__(self, path: str, message: str) -> None:
        self.path = str(path)
        self.detail = message
        super().__init__(f"{self.path}: {message}")


class MissingDependency(KBError, ImportError):
    """An optional package that training needs is not installed; names what to install.

    Attributes
    ----------
    package : str
        The distribution to install (``"scikit-learn"``).
    """

    def __init__(self, package: str, purpose: str) -> None:
        self.package = package
        super().__init__(
            f"expected the package {package!r} for {purpose}, got an ImportError; "
            f"install it with: pip install {package}"
        )
