"""Bearer tokens for write endpoints (and for reads when not bound to loopback)."""
from __future__ import annotations

import os
import secrets
from pathlib import Path
from typing import Optional

from fastapi import Request

from server.errors import ApiError

__all__ = ["load_or_create_token", "TokenGuard"]

TOKEN_FILE = "api_token"


def load_or_create_token(data_dir: Path, configured: Optional[str]) -> tuple[str, bool]:
    """The API token: ``configured`` if set, else the one stored in the data dir, else a new one.

    Returns the token and whether it was generated now (so the caller prints it once).
    """
    if configured:
        return configured, False
    path = Path(data_dir) / TOKEN_FILE
    if path.exists():
        return path.read_text().strip(), False
    path.parent.mkdir(parents=True, exist_ok=True)
    token = secrets.token_urlsafe(32)
    try:
        fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    except FileExistsError:  # another process started at the same moment and wrote it
        return path.read_text().strip(), False
    with os.fdopen(fd, "w") as f:
        f.write(token + "\n")
    return token, True


class TokenGuard:
    """Checks ``Authorization: Bearer <token>`` headers."""

    def __init__(self, token: str, reads_need_token: bool) -> None:
        self._token = token
        self.reads_need_token = reads_need_token

    def check(self, request: Request) -> None:
        """Raise a 401 :class:`ApiError` unless the request carries the token."""
        header = request.headers.get("authorization", "")
        scheme, _, value = header.partition(" ")
        if scheme.lower() != "bearer" or not value:
            raise ApiError(401, "unauthorized", "expected an 'Authorization: Bearer <token>' header, got none")
        if not secrets.compare_digest(value.strip(), self._token):
            raise ApiError(401, "unauthorized", "expected a valid bearer token, got an unknown one")
