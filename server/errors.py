"""Errors at the HTTP edge: every error response is ``{"error": {"kind", "message", ...}}``."""
from __future__ import annotations

from typing import Any

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from starlette.exceptions import HTTPException as StarletteHTTPException

from kb.errors import (AmbiguousName, EpisodeBusy, EpisodeNotFound, InvalidLog, KBError, QueryCancelled, QueryError,
                       QueryLimitExceeded, QueryRejected)

__all__ = ["ApiError", "install_error_handlers", "status_of"]


class ApiError(Exception):
    """An error with its HTTP status, kind and message."""

    def __init__(self, status: int, kind: str, message: str, **extra: Any) -> None:
        self.status, self.kind, self.message, self.extra = status, kind, message, extra
        super().__init__(message)


def status_of(e: KBError) -> tuple[int, str]:
    """HTTP status and error kind of a knowledge-base error."""
    if isinstance(e, QueryRejected):
        return 403, "rejected"
    if isinstance(e, QueryLimitExceeded):
        return 408, e.limit
    if isinstance(e, QueryCancelled):
        return 409, "cancelled"
    if isinstance(e, EpisodeNotFound):
        return 404, "not_found"
    if isinstance(e, EpisodeBusy):  # another process writes the same episode right now
        return 409, "episode_busy"
    if isinstance(e, InvalidLog):
        return 422, "invalid_log"
    if isinstance(e, AmbiguousName):
        return 400, "ambiguous_name"
    if isinstance(e, QueryError):
        return (404 if e.kind == "unknown_query" else 400), e.kind
    return 500, "internal"


def _body(kind: str, message: str, **extra: Any) -> dict[str, Any]:
    return {"error": {"kind": kind, "message": message, **extra}}


def install_error_handlers(app: FastAPI) -> None:
    """Map our errors, HTTP errors and validation errors to JSON bodies."""

    @app.exception_handler(ApiError)
    async def _api(request: Request, e: ApiError) -> JSONResponse:
        headers = {"WWW-Authenticate": "Bearer"} if e.status == 401 else None
        return JSONResponse(_body(e.kind, e.message, **e.extra), status_code=e.status, headers=headers)

    @app.exception_handler(KBError)
    async def _kb(request: Request, e: KBError) -> JSONResponse:
        status, kind = status_of(e)
        extra: dict[str, Any] = {}
        if isinstance(e, QueryError):
            extra["goal"] = e.goal
        return JSONResponse(_body(kind, str(e), **extra), status_code=status)

    @app.exception_handler(RequestValidationError)
    async def _validation(request: Request, e: RequestValidationError) -> JSONResponse:
        details = [{"loc": list(err.get("loc", ())), "msg": err.get("msg", "")} for err in e.errors()]
        first = details[0] if details else {"loc": [], "msg": "invalid request"}
        message = f"expected a valid request, got {first['msg']} at {'.'.join(map(str, first['loc']))}"
        return JSONResponse(_body("validation", message, details=details), status_code=422)

    @app.exception_handler(StarletteHTTPException)
    async def _http(request: Request, e: StarletteHTTPException) -> JSONResponse:
        kind = {404: "not_found", 405: "method_not_allowed"}.get(e.status_code, "http")
        return JSONResponse(_body(kind, str(e.detail)), status_code=e.status_code)
